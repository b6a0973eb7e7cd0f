// The kernel below is compiled once per Highway target (foreach_target re-includes this file);
// the list build and the dispatch are compiled once (HWY_ONCE).

// Every attainable target, the baseline scalar one among them: the fallback, and its tests.
#define HWY_COMPILE_ALL_ATTAINABLE
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "clusters/ClusterPairs.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep
#include <hwy/highway.h>

#include "clusters/ClusterPairs.hpp"

#include "core/MinimumImage.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

HWY_BEFORE_NAMESPACE();
namespace granshear::clusters::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Up to a cluster's width of doubles: 4 on AVX2 and AVX3, 2 on SSE4, 1 on SCALAR.
using D = hn::CappedTag<double, kClusterSize>;
using V = hn::Vec<D>;

/// Where a vector holds two clusters' width of doubles (AVX3: 8), two i-disks share it: lanes
/// 0–3 pair disk k of the i-cluster with the j-cluster, lanes 4–7 disk k + 1 (GROMACS's 2xMM
/// layout), so a vector operation covers 8 pair slots rather than 4.
using D2 = hn::CappedTag<double, 2 * kClusterSize>;
constexpr bool kPaired = hn::MaxLanes(D2()) == 2 * kClusterSize;

/// SpringDashpot's law (cells/PairLaw.hpp, MODEL.md §1) on vectors of pairs, arranged for one
/// division per pair where the scalar law takes two (1/σ and 1/r): the force on i is q·r_ij with
///   q = ε(σ − r)/(σ² r) − b (v_ij·r_ij)/r²,   from w = 1/(σ² r) (so 1/r = σ² w).
/// The same force to round-off (not to the bit).
template <class Tag>
struct VectorLaw {
    using W = hn::Vec<Tag>;
    W epsilon, negDamping;
    explicit VectorLaw(const SpringDashpot& law)
        : epsilon(hn::Set(Tag(), law.epsilon)), negDamping(hn::Set(Tag(), -law.damping)) {}
    /// The spring's q: its force along r̂ over r (> 0 pushes the disks apart).
    W spring(W sigma, W r, W w) const { return hn::Mul(hn::Mul(epsilon, hn::Sub(sigma, r)), w); }
    /// The dashpot's q, for vr = v_ij·r_ij.
    W dashpot(W vr, W invR) const { return hn::Mul(hn::Mul(negDamping, vr), hn::Mul(invR, invR)); }
};

/// core/MinimumImage.hpp's nearestImage on vectors (the same 1.5·2^52 rounding, same bits).
template <class W>
HWY_INLINE W nearestImage(W d, W L, W invL) {
    const W magic = hn::Set(hn::DFromV<W>(), 6755399441055744.0);
    const W k = hn::Sub(hn::Add(hn::Mul(d, invL), magic), magic);
    return hn::Sub(d, hn::Mul(L, k));
}

/// One vector of pair slots: the i-disks in (xi, yi, ri, vxi, vyi) against the j-disks in
/// (xj, ...), lanes masked by `pushing` besides r ≥ σ and r = 0; adds the force on each i-lane
/// to fxi, fyi and its opposite to fxj, fyj.
template <bool Damped, bool Walled, class Tag, class M>
HWY_INLINE void pairSlots(const VectorLaw<Tag>& law, const hn::Vec<Tag> (&box)[4], M pushing,
                          hn::Vec<Tag> xi, hn::Vec<Tag> yi, hn::Vec<Tag> ri, hn::Vec<Tag> vxi,
                          hn::Vec<Tag> vyi, hn::Vec<Tag> xj, hn::Vec<Tag> yj, hn::Vec<Tag> rj,
                          hn::Vec<Tag> vxj, hn::Vec<Tag> vyj, hn::Vec<Tag>& fxi, hn::Vec<Tag>& fyi,
                          hn::Vec<Tag>& fxj, hn::Vec<Tag>& fyj) {
    using W = hn::Vec<Tag>;
    const Tag d;
    const W zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const W dx = nearestImage(hn::Sub(xi, xj), box[0], box[1]);
    const W dyRaw = hn::Sub(yi, yj);
    const W dy = Walled ? dyRaw : nearestImage(dyRaw, box[2], box[3]);
    const W sigma = hn::Add(ri, rj);
    const W r2 = hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy));
    const W sigma2 = hn::Mul(sigma, sigma);
    // r = 0: no direction, no force (Engine.hpp's pair rules).
    pushing = hn::And(pushing, hn::And(hn::Lt(r2, sigma2), hn::Gt(r2, zero)));
    const W r = hn::Sqrt(r2);
    const W w = hn::Div(one, hn::Mul(sigma2, r));
    W q = law.spring(sigma, r, w);
    if constexpr (Damped) {
        const W vr = hn::Add(hn::Mul(hn::Sub(vxi, vxj), dx), hn::Mul(hn::Sub(vyi, vyj), dy));
        q = hn::Add(q, law.dashpot(vr, hn::Mul(sigma2, w)));
    }
    // Masked lanes (padding, r ≥ σ, r = 0) may hold inf or NaN: selected away.
    q = hn::IfThenElseZero(pushing, q);
    const W Fx = hn::Mul(q, dx), Fy = hn::Mul(q, dy);
    fxi = hn::Add(fxi, Fx);
    fyi = hn::Add(fyi, Fy);
    fxj = hn::Sub(fxj, Fx);
    fyj = hn::Sub(fyj, Fy);
}

#if HWY_TARGET != HWY_SCALAR
// The paired layout's loads and sums (R = 2 below), on targets that have halves of vectors. The
// kernel calls them unqualified on its template's tag, so one lane's target, which has no halves
// and never pairs, does not need them.
/// Disk p[0] in the lower half, p[1] in the upper.
template <class DW>
hn::Vec<DW> twoDisks(DW d, const double* p) {
    const hn::Half<DW> dh;
    return hn::Combine(d, hn::Set(dh, p[1]), hn::Set(dh, p[0]));
}
/// The cluster at p in both halves.
template <class DW>
hn::Vec<DW> clusterTwice(DW d, const double* p) {
    const hn::Half<DW> dh;
    const auto half = hn::LoadU(dh, p);
    return hn::Combine(d, half, half);
}
/// Adds both halves of v to the cluster at p.
template <class DW>
void addHalves(DW, hn::Vec<DW> v, double* p) {
    const hn::Half<DW> dh;
    hn::StoreU(hn::Add(hn::LoadU(dh, p), hn::Add(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v))), dh,
               p);
}
/// Adds the sum of v's lower half to p[0], of its upper half to p[1].
template <class DW>
void addHalfSums(DW, hn::Vec<DW> v, double* p) {
    const hn::Half<DW> dh;
    p[0] += hn::GetLane(hn::SumOfLanes(dh, hn::LowerHalf(dh, v)));
    p[1] += hn::GetLane(hn::SumOfLanes(dh, hn::UpperHalf(dh, v)));
}
#endif

/// The kernel over vectors of tag DW holding R i-disks side by side against a j-cluster (R = 2 in
/// D2's 8 lanes, else R = 1 and a j-cluster in kClusterSize / lanes vectors).
template <bool Damped, bool Walled, class DW>
void clusterForces(const detail::ClusterKernelArgs& a) {
    using W = hn::Vec<DW>;
    const DW d;
    const hn::RebindToUnsigned<DW> du;
    constexpr std::size_t C = kClusterSize, lanes = hn::MaxLanes(DW());
    constexpr std::size_t R = lanes > C ? lanes / C : 1; // i-disks per vector
    constexpr std::size_t groups = C / R;                // vectors per i-cluster
    constexpr std::size_t chunks = R * C / lanes;        // vectors per j-cluster
    const std::uint64_t laneMask = (std::uint64_t{1} << lanes) - 1;
    static constexpr std::uint64_t laneBitsOf[2 * C] = {1, 2, 4, 8, 16, 32, 64, 128};
    const auto laneBits = hn::LoadU(du, laneBitsOf);
    const VectorLaw<DW> law(a.law);
    const W box[4] = {hn::Set(d, a.Lx), hn::Set(d, a.invLx), hn::Set(d, a.Ly), hn::Set(d, a.invLy)};
    const W zero = hn::Zero(d);
    // Lane group r of an i-vector holds disk s + r; a j-load fills every group with the cluster.
    const auto iVector = [&](const double* p) {
        if constexpr (R == 2)
            return twoDisks(d, p);
        else
            return hn::Set(d, p[0]);
    };
    const auto jVector = [&](const double* p) {
        if constexpr (R == 2)
            return clusterTwice(d, p);
        else
            return hn::LoadU(d, p);
    };

    for (std::size_t ci = 0; ci < a.clusters; ++ci) {
        W xi[groups], yi[groups], ri[groups], vxi[groups], vyi[groups], fxi[groups], fyi[groups];
        for (std::size_t g = 0; g < groups; ++g) {
            const std::size_t s = C * ci + R * g;
            xi[g] = iVector(a.x + s);
            yi[g] = iVector(a.y + s);
            ri[g] = iVector(a.radius + s);
            vxi[g] = Damped ? iVector(a.vx + s) : zero;
            vyi[g] = Damped ? iVector(a.vy + s) : zero;
            fxi[g] = fyi[g] = zero;
        }
        // j-cluster cj against the i-cluster; Masked: only the pairs of `bits`.
        const auto withCluster = [&](std::size_t cj, std::uint64_t bits, auto masked) {
            constexpr bool Masked = decltype(masked)::value;
            for (std::size_t h = 0; h < chunks; ++h) {
                const std::size_t sj = C * cj + h * lanes;
                const W xj = jVector(a.x + sj), yj = jVector(a.y + sj);
                const W rj = jVector(a.radius + sj);
                const W vxj = Damped ? jVector(a.vx + sj) : zero;
                const W vyj = Damped ? jVector(a.vy + sj) : zero;
                W fxj = zero, fyj = zero;
                for (std::size_t g = 0; g < groups; ++g) {
                    auto pushing = hn::FirstN(d, lanes);
                    if constexpr (Masked) {
                        // Bits C k + l of disks k = R g ... R g + R − 1: consecutive.
                        const std::uint64_t row = (bits >> (C * R * g + h * lanes)) & laneMask;
                        pushing = hn::RebindMask(d, hn::TestBit(hn::Set(du, row), laneBits));
                    }
                    pairSlots<Damped, Walled>(law, box, pushing, xi[g], yi[g], ri[g], vxi[g],
                                              vyi[g], xj, yj, rj, vxj, vyj, fxi[g], fyi[g], fxj,
                                              fyj);
                }
                if constexpr (R == 2) { // the two groups' forces on the same j-disks
                    addHalves(d, fxj, a.fx + sj);
                    addHalves(d, fyj, a.fy + sj);
                } else {
                    hn::StoreU(hn::Add(hn::LoadU(d, a.fx + sj), fxj), d, a.fx + sj);
                    hn::StoreU(hn::Add(hn::LoadU(d, a.fy + sj), fyj), d, a.fy + sj);
                }
            }
        };
        // The masked pairs first (ci with itself among them), then the whole ones: two loops,
        // no branch on the mask.
        const std::uint32_t whole = a.whole[ci];
        for (std::uint32_t e = a.first[ci]; e < whole; ++e)
            withCluster(a.partner[e], a.mask[e], std::true_type{});
        for (std::uint32_t e = whole; e < a.first[ci + 1]; ++e)
            withCluster(a.partner[e], 0, std::false_type{});
        for (std::size_t g = 0; g < groups; ++g) {
            const std::size_t s = C * ci + R * g;
            if constexpr (R == 2) {
                addHalfSums(d, fxi[g], a.fx + s);
                addHalfSums(d, fyi[g], a.fy + s);
            } else {
                a.fx[s] += hn::GetLane(hn::SumOfLanes(d, fxi[g]));
                a.fy[s] += hn::GetLane(hn::SumOfLanes(d, fyi[g]));
            }
        }
    }
}

/// D2 where it holds two i-disks' slots (AVX3), else D.
using KernelTag = std::conditional_t<kPaired, D2, D>;

void ClusterForces(const detail::ClusterKernelArgs& a) {
    if (a.damped)
        a.walled ? clusterForces<true, true, KernelTag>(a)
                 : clusterForces<true, false, KernelTag>(a);
    else
        a.walled ? clusterForces<false, true, KernelTag>(a)
                 : clusterForces<false, false, KernelTag>(a);
}

const char* TargetName() {
    return hwy::TargetName(HWY_TARGET);
}

} // namespace granshear::clusters::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace granshear::clusters {

HWY_EXPORT(ClusterForces);
HWY_EXPORT(TargetName);

const char* ClusterPairs::target() {
    return HWY_DYNAMIC_DISPATCH(TargetName)();
}

namespace {

/// A cluster's bounding box and its largest radius.
struct Bounds {
    double xlo, xhi, ylo, yhi, rmax;
};

/// The gap between [alo, ahi] and [blo, bhi], the nearest of the images of [blo, bhi] up to two
/// periods L either way when periodic (boxes may reach past the box by their width); 0 when they
/// overlap.
double gap(double alo, double ahi, double blo, double bhi, double L, bool periodic) {
    double g = std::numeric_limits<double>::infinity();
    for (double shift : {-2.0 * L, -L, 0.0, L, 2.0 * L}) {
        if (!periodic && shift != 0.0) continue;
        g = std::min(g, std::max({0.0, blo + shift - ahi, alo - bhi - shift}));
    }
    return g;
}

} // namespace

void ClusterPairs::build(const State& s, double skin) {
    constexpr std::size_t C = kClusterSize;
    const std::size_t n = s.size(), nc = (n + C - 1) / C;
    box_ = s.box;
    radius_.assign(C * nc, 0.0); // padding: radius 0 at the origin, never listed
    for (std::size_t i = 0; i < n; ++i) radius_[i] = 0.5 * s.diameter[i];
    // A cluster's box holds its disks at their nearest images to its first disk's (folded into the
    // box), so that a cluster across a periodic edge has a small box (the kernel takes the nearest
    // image of every pair whatever the positions).
    const auto fold = [](double p, double L, bool periodic) {
        return periodic ? p - L * std::floor(p / L) : p;
    };
    const bool py = s.box.periodicY;
    const Separation sep(s.box);
    std::vector<Bounds> bounds(nc);
    double widthX = 0.0, widthY = 0.0, rmax = 0.0, ylo = 0.0, yhi = 0.0;
    for (std::size_t c = 0; c < nc; ++c) {
        const double x0 = fold(s.x[C * c], s.box.Lx, true), y0 = fold(s.y[C * c], s.box.Ly, py);
        Bounds& b = bounds[c];
        b = {x0, x0, y0, y0, 0.0};
        for (std::size_t i = C * c; i < std::min(n, C * c + C); ++i) {
            const double x = x0 + sep.dx(s.x[i] - s.x[C * c]);
            const double y = y0 + sep.dy(s.y[i] - s.y[C * c]);
            b.xlo = std::min(b.xlo, x), b.xhi = std::max(b.xhi, x);
            b.ylo = std::min(b.ylo, y), b.yhi = std::max(b.yhi, y);
            b.rmax = std::max(b.rmax, radius_[i]);
        }
        widthX = std::max(widthX, b.xhi - b.xlo), widthY = std::max(widthY, b.yhi - b.ylo);
        rmax = std::max(rmax, b.rmax);
        ylo = c == 0 ? b.ylo : std::min(ylo, b.ylo), yhi = c == 0 ? b.yhi : std::max(yhi, b.yhi);
    }
    // Clusters binned by the centre of their box, in bins at least as wide as the farthest two
    // centres of listed clusters can be apart: partners are in the 3 × 3 bins around. Fewer than
    // 3 bins along a periodic axis would meet themselves: one bin then.
    const auto binsAlong = [](double length, double reach, bool periodic) {
        const auto k = static_cast<long>(std::floor(length / reach));
        return std::max(1L, periodic && k < 3 ? 1L : k);
    };
    const double spanY = py ? s.box.Ly : yhi - ylo, originY = py ? 0.0 : ylo;
    const long bx = binsAlong(s.box.Lx, widthX + 2.0 * rmax + skin, true);
    const long by = binsAlong(spanY, widthY + 2.0 * rmax + skin, py);
    const auto binOf = [&](const Bounds& b) {
        const auto along = [](double centre, double origin, double length, long bins) {
            if (bins == 1) return 0L; // (a walled span may be 0)
            const auto k = static_cast<long>(
                std::floor((centre - origin) / length * static_cast<double>(bins)));
            return std::clamp(k, 0L, bins - 1);
        };
        return along(fold(0.5 * (b.ylo + b.yhi), s.box.Ly, py), originY, spanY, by) * bx +
               along(fold(0.5 * (b.xlo + b.xhi), s.box.Lx, true), 0.0, s.box.Lx, bx);
    };
    std::vector<std::uint32_t> binStart(static_cast<std::size_t>(bx * by) + 1, 0), byBin(nc);
    std::vector<long> binOfCluster(nc);
    for (std::size_t c = 0; c < nc; ++c)
        ++binStart[static_cast<std::size_t>(binOfCluster[c] = binOf(bounds[c])) + 1];
    for (std::size_t k = 1; k < binStart.size(); ++k) binStart[k] += binStart[k - 1];
    {
        std::vector<std::uint32_t> fill(binStart.begin(), binStart.end() - 1);
        for (std::size_t c = 0; c < nc; ++c)
            byBin[fill[static_cast<std::size_t>(binOfCluster[c])]++] =
                static_cast<std::uint32_t>(c);
    }

    first_.assign(nc + 1, 0);
    whole_.assign(nc, 0);
    partner_.clear();
    mask_.clear();
    std::vector<std::uint32_t> candidates;
    std::vector<std::pair<std::uint32_t, std::uint16_t>> masked, whole; // of one i-cluster
    for (std::size_t ci = 0; ci < nc; ++ci) {
        const long cx = binOfCluster[ci] % bx, cy = binOfCluster[ci] / bx;
        candidates.clear();
        for (long oy = by == 1 ? 0 : -1; oy <= (by == 1 ? 0 : 1); ++oy)
            for (long ox = bx == 1 ? 0 : -1; ox <= (bx == 1 ? 0 : 1); ++ox) {
                long y = cy + oy;
                if (y < 0 || y >= by) {
                    if (!py) continue;
                    y = (y + by) % by;
                }
                const long bin = y * bx + (cx + ox + bx) % bx;
                for (std::uint32_t k = binStart[static_cast<std::size_t>(bin)];
                     k < binStart[static_cast<std::size_t>(bin) + 1]; ++k)
                    if (byBin[k] >= ci) candidates.push_back(byBin[k]);
            }
        std::sort(candidates.begin(), candidates.end()); // a fixed order: the same sums each time
        masked.clear();
        whole.clear();
        const Bounds& bi = bounds[ci];
        for (std::uint32_t cj : candidates) {
            const Bounds& bj = bounds[cj];
            const double gx = gap(bi.xlo, bi.xhi, bj.xlo, bj.xhi, s.box.Lx, true);
            const double gy = gap(bi.ylo, bi.yhi, bj.ylo, bj.yhi, s.box.Ly, py);
            const double reach = bi.rmax + bj.rmax + skin;
            if (gx * gx + gy * gy >= reach * reach) continue;
            // Listed when one of its disk pairs is within σ_ij + skin (as NeighborList lists
            // them): boxes near each other are not enough.
            std::uint16_t bits = 0;
            bool near = false;
            for (std::size_t k = 0; k < C; ++k)
                for (std::size_t l = 0; l < C; ++l) {
                    const std::size_t i = C * ci + k, j = C * cj + l;
                    if (!(i < n && j < n && i < j)) continue;
                    if (s.role[i] != Role::Bulk && s.role[j] != Role::Bulk) continue;
                    bits = static_cast<std::uint16_t>(bits | (1u << (C * k + l)));
                    const double dx = sep.dx(s.x[i] - s.x[j]), dy = sep.dy(s.y[i] - s.y[j]);
                    const double within = radius_[i] + radius_[j] + skin;
                    near = near || dx * dx + dy * dy < within * within;
                }
            if (near) (bits == kWhole ? whole : masked).emplace_back(cj, bits);
        }
        for (const auto* group : {&masked, &whole})
            for (auto [cj, bits] : *group) {
                partner_.push_back(cj);
                mask_.push_back(bits);
            }
        whole_[ci] = first_[ci] + static_cast<std::uint32_t>(masked.size());
        first_[ci + 1] = static_cast<std::uint32_t>(partner_.size());
    }
}

std::size_t ClusterPairs::diskPairs() const {
    std::size_t pairs = 0;
    for (std::uint16_t m : mask_) pairs += static_cast<std::size_t>(std::popcount(m));
    return pairs;
}

void ClusterPairs::forces(const State& s, const SpringDashpot& law, std::vector<double>& fx,
                          std::vector<double>& fy) {
    const std::size_t n = s.size(), slots = kClusterSize * clusters();
    const bool damped = law.damping > 0.0;
    // Positions (and velocities) copied into the padded slots: whole vectors load from each. The
    // padding lanes are masked, whatever they hold.
    const auto pad = [&](std::vector<double>& to, const std::vector<double>& from) {
        to.resize(slots);
        std::copy(from.begin(), from.end(), to.begin());
    };
    pad(x_, s.x);
    pad(y_, s.y);
    if (damped) pad(vx_, s.vx), pad(vy_, s.vy);
    // The forces accumulate in the caller's vectors, padded while the kernel runs.
    fx.assign(slots, 0.0);
    fy.assign(slots, 0.0);
    const detail::ClusterKernelArgs args{x_.data(),
                                         y_.data(),
                                         damped ? vx_.data() : nullptr,
                                         damped ? vy_.data() : nullptr,
                                         radius_.data(),
                                         first_.data(),
                                         whole_.data(),
                                         partner_.data(),
                                         mask_.data(),
                                         clusters(),
                                         box_.Lx,
                                         box_.Ly,
                                         1.0 / box_.Lx,
                                         1.0 / box_.Ly,
                                         !box_.periodicY,
                                         damped,
                                         law,
                                         fx.data(),
                                         fy.data()};
    if (slots > 0) HWY_DYNAMIC_DISPATCH(ClusterForces)(args);
    fx.resize(n);
    fy.resize(n);
}

} // namespace granshear::clusters
#endif // HWY_ONCE
