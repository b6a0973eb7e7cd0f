#include "cells/CellEngine.hpp"

#include "cells/Lanes.hpp"

#include "cells/SpatialOrder.hpp"
#include "core/MinimumImage.hpp"
#include "core/Threads.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace granshear::cells {

void CellEngine::prepare(const State& state, const Interaction& interaction) {
    if (!(std::isfinite(options_.skin) && options_.skin > 0.0))
        throw std::invalid_argument("engine 'cells': skin = " + std::to_string(options_.skin) +
                                    " must be finite and > 0");
    validateForEngine(state, interaction, minimumPeriod(largestContactDistance(state)), name());
    using Asked = EngineOptions::Instructions;
    set_ = options_.instructions == Asked::Auto   ? bestInstructionSet()
           : options_.instructions == Asked::Avx2 ? InstructionSet::Avx2
                                                  : InstructionSet::Baseline;
    if (!supports(set_))
        throw std::invalid_argument(
            std::string("engine 'cells': instructions = \"") + instructionSetName(set_) +
            "\" is not available on this CPU (allowed here: auto, baseline)");
    law_ = SpringDashpot{interaction.epsilon, interaction.damping};
    damped_ = interaction.damping > 0.0;
    walled_ = !state.box.periodicY;
    box_ = state.box;
    within_ = withinCellOrder(state, largestContactDistance(state) + kOrderMargin);
    list_ = NeighborList{};
    fasterLoop_.fill(FasterOfTwo{});
    rebuild(state);
    list_.resetBuildCount();
}

std::vector<double> CellEngine::internalState() const {
    return within_ == WithinCell::ById ? std::vector<double>{} : std::vector<double>{1.0};
}

void CellEngine::restoreInternalState(const State& state, const std::vector<double>& saved) {
    // The list decides no bit (kOrderMargin); the order within a cell does, from the next sort.
    // Checkpoints written before held nothing or the list's anchor, 4 values per disk: by id.
    if (saved.size() == 1 && (saved[0] == 0.0 || saved[0] == 1.0)) {
        within_ = saved[0] == 1.0 ? WithinCell::ByPosition : WithinCell::ById;
        return;
    }
    if (!saved.empty() && saved.size() != 4 * state.size())
        throw std::invalid_argument(
            "engine 'cells': " + std::to_string(saved.size()) +
            " saved values; it keeps 0 or 1 (the order within a cell: 1 by position), or 4 N = " +
            std::to_string(4 * state.size()) +
            " (the neighbour-list anchor of an older checkpoint)");
    within_ = WithinCell::ById;
}

void CellEngine::rebuild(const State& state) {
    list_.build(state, options_.skin, options_.disksPerBlock, set_);
    perDisk(state);
}

void CellEngine::perDisk(const State& state) {
    const std::size_t n = state.size();
    radius_.resize(n);
    top_.clear();
    bottom_.clear();
    for (std::size_t i = 0; i < n; ++i) {
        radius_[i] = 0.5 * state.diameter[i];
        if (state.role[i] == Role::Top) top_.push_back(static_cast<std::uint32_t>(i));
        if (state.role[i] == Role::Bottom) bottom_.push_back(static_cast<std::uint32_t>(i));
    }
}

Permutation CellEngine::preferredOrder(const State& state) const {
    return cellOrder(state, largestContactDistance(state) + kOrderMargin, within_);
}

std::string CellEngine::memoryOrder() const {
    return within_ == WithinCell::ById ? "cells, by id within a cell"
                                       : "cells, by position within a cell";
}

void CellEngine::reordered(const State& state) {
    rebuild(state);
}

void CellEngine::evaluate(const State& s, const Request& request, Result& out) {
    if (list_.refresh(s, options_.skin, options_.disksPerBlock, set_, request.movedAtMost))
        perDisk(s);
    const std::size_t n = s.size();
    // The list is in the caller's order: forces accumulate straight into the result (each block
    // of the kernel clears its own disks).
    out.fx.resize(n);
    out.fy.resize(n);
    const bool full = request.virial || request.contacts || request.contactList;
    const Tally tally = !request.any()              ? Tally::None
                        : request.onlyDissipation() ? Tally::Power
                        : request.onlyEnergy()      ? Tally::Energy
                        : full                      ? Tally::All
                                                    : Tally::Sample;
    if (tally == Tally::All) out.contacts.resize(n);
    if (tally == Tally::All || tally == Tally::Sample) out.diskVirialXY.resize(n);
    out.contactList.clear();
    ContactList* list = request.contactList ? &out.contactList : nullptr;
    // Chosen per scene (damped, walled) and per step (tally).
    if (damped_)
        walled_ ? dispatchTally<true, true>(tally, s, out, list)
                : dispatchTally<true, false>(tally, s, out, list);
    else
        walled_ ? dispatchTally<false, true>(tally, s, out, list)
                : dispatchTally<false, false>(tally, s, out, list);
    // The kernels tally all or nothing; what was not asked for reads zero, as Result states.
    if (!request.energy) out.potentialEnergy = 0.0;
    out.topForceX = out.topForceY = out.bottomForceX = out.bottomForceY = 0.0;
    if (!request.virial) {
        out.virialAll = Tensor2{};
        out.maxPairForce = 0.0;
    }
    if (!request.bulkVirial) {
        out.virialBulk = Tensor2{};
    } else {
        // Boundary disks touch bulk disks only: the force on a wall is the sum of its disks'.
        for (std::uint32_t i : top_) out.topForceX += out.fx[i], out.topForceY += out.fy[i];
        for (std::uint32_t i : bottom_)
            out.bottomForceX += out.fx[i], out.bottomForceY += out.fy[i];
    }
    if (!request.dissipation) out.dampingPower = 0.0;
    if (!request.contacts) out.contacts.clear();
    if (!request.contactCount) out.contactPairs = 0;
    if (!request.diskVirial) out.diskVirialXY.clear();
}

template <bool Damped, bool Walled>
void CellEngine::dispatchTally(Tally tally, const State& s, Result& out, ContactList* list) {
    switch (tally) {
    case Tally::None:
        return tested<Damped, Walled, Tally::None>(s, out);
    case Tally::Power:
        return tested<Damped, Walled, Tally::Power>(s, out);
    case Tally::Energy:
        return tested<Damped, Walled, Tally::Energy>(s, out);
    case Tally::Sample:
        return tested<Damped, Walled, Tally::Sample>(s, out);
    case Tally::All:
        return kernel<Damped, Walled, Tally::All, false>(s, out, list);
    }
}

template <bool Damped, bool Walled, CellEngine::Tally T>
void CellEngine::tested(const State& s, Result& out) {
    using Test = EngineOptions::PairTest;
    if (options_.pairTest != Test::Auto)
        return options_.pairTest == Test::Weigh ? kernel<Damped, Walled, T, true>(s, out, nullptr)
                                                : kernel<Damped, Walled, T, false>(s, out, nullptr);
    FasterOfTwo& faster = fasterLoop_[static_cast<std::size_t>(T)];
    const auto t0 = std::chrono::steady_clock::now();
    faster.which() == 1 ? kernel<Damped, Walled, T, true>(s, out, nullptr)
                        : kernel<Damped, Walled, T, false>(s, out, nullptr);
    faster.took(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

template <bool Damped, bool Walled, CellEngine::Tally T, bool Weigh>
GRANSHEAR_INLINE inline CellEngine::Tallies
CellEngine::block(std::size_t b, const State& s, Result& out, ContactList* pairsOut) const {
    constexpr bool all = T == Tally::All, sampled = all || T == Tally::Sample;
    static_assert(!(Weigh && all), "the contacts per disk and their list: it branches");
    const Separation sep(box_);
    const SpringDashpot law = law_; // a local: the compiler need not reload it after each store
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict vx = Damped ? s.vx.data() : nullptr; // undamped: never loaded
    const double* __restrict vy = Damped ? s.vy.data() : nullptr;
    const double* __restrict rad = radius_.data();
    const Role* __restrict role = s.role.data();
    double* __restrict fx = out.fx.data();
    double* __restrict fy = out.fy.data();
    int* __restrict contacts = all ? out.contacts.data() : nullptr;
    double* __restrict diskVirial = sampled ? out.diskVirialXY.data() : nullptr;
    const std::uint32_t* __restrict partners = list_.partners(b);
    const std::uint32_t lo = list_.blockBegin(b), hi = list_.blockBegin(b + 1);

    // The block writes only its own disks [lo, hi): it clears them first.
    std::fill(fx + lo, fx + hi, 0.0);
    std::fill(fy + lo, fy + hi, 0.0);
    if constexpr (all) std::fill(contacts + lo, contacts + hi, 0);
    if constexpr (sampled) std::fill(diskVirial + lo, diskVirial + hi, 0.0);
    Tallies t;
    for (std::uint32_t i = lo; i < hi; ++i) {
        const double xi = x[i], yi = y[i], ri = rad[i];
        const double vxi = Damped ? vx[i] : 0.0, vyi = Damped ? vy[i] : 0.0;
        double fxi = 0.0, fyi = 0.0;
        // Partners before cross(i) are pairs of this block: computed once, added to i and j.
        // The rest are pairs across blocks, computed from each side and added to its own disk,
        // so they count half (share) in every sum over pairs.
        // j: one partner (V = double) or two (TwoIndices, V = TwoDoubles: weighed loops only).
        // images: whether the row may need a periodic image (NeighborList::plain: else the plain
        // difference is the nearest image's, to the bit, and its rounding is skipped).
        const auto pair = [&](auto j, auto both, auto images) GRANSHEAR_INLINE {
            constexpr bool Both = decltype(both)::value, Images = decltype(images)::value;
            using V = decltype(gather(x, j));
            const V dx = Images ? sep.dx(xi - gather(x, j)) : xi - gather(x, j);
            const V dy = Images ? sep.dyFor<Walled>(yi - gather(y, j)) : yi - gather(y, j);
            const V sigma = ri + gather(rad, j);
            const V r2 = dx * dx + dy * dy;
            // Weigh: every listed pair is computed and its terms weighed by `touching` (1 or 0).
            // A weight of 1 leaves each term's bits as they are, 0 adds exact zeros (+0 or −0,
            // which leave any sum as it was): the same bits as the branch. Listed pairs of a
            // finite state are finite, so 0 never meets an infinity.
            if constexpr (!Weigh)
                if (r2 >= sigma * sigma) return;
            const V touching = Weigh ? weightBelow(r2, sigma * sigma) : V{} + 1.0;

            const V r = squareRoot(r2);
            const V invR = inverseIfPositive(r); // r = 0: no direction, no force
            const V nx = dx * invR, ny = dy * invR;
            const V invSigma = 1.0 / sigma;
            V f = law.spring(r, invSigma);
            if constexpr (Weigh) f *= touching;
            V damp{}, vn{};
            if constexpr (Damped) {
                vn = (vxi - gather(vx, j)) * nx + (vyi - gather(vy, j)) * ny;
                damp = law.dashpot(vn);
                if constexpr (Weigh) damp *= touching;
                f += damp;
            }
            const V Fx = f * nx, Fy = f * ny;
            addInOrder(fxi, Fx);
            addInOrder(fyi, Fy);
            if constexpr (Both) {
                subtractAt(fx, j, Fx);
                subtractAt(fy, j, Fy);
            }
            constexpr double share = Both ? 1.0 : 0.5;
            if constexpr (T != Tally::None) addInOrder(t.power, share * damp * vn);
            if constexpr (T == Tally::Energy || sampled)
                addInOrder(t.energy, share * (Weigh ? touching * law.energy(r, invSigma)
                                                    : law.energy(r, invSigma)));
            if constexpr (sampled) {
                const V virial = 0.5 * dx * Fy;
                addInOrder(diskVirial[i], virial);
                if constexpr (Both) addAt(diskVirial, j, virial);
                // A pair across blocks is counted by the row of its lower index.
                t.pairs += countWhere(
                    touching, [i](std::uint32_t k) { return Both || i < k; }, j);
                V w = V{} + share;
                if constexpr (Walled) // MODEL.md §4: bulk–boundary pairs count half
                    w = perPartner(
                        [&](std::uint32_t k) {
                            return role[i] == Role::Bulk && role[k] == Role::Bulk ? share
                                                                                  : 0.5 * share;
                        },
                        j);
                addInOrder(t.wBulk.xx, w * dx * Fx);
                addInOrder(t.wBulk.xy, w * dx * Fy);
                addInOrder(t.wBulk.yx, w * dy * Fx);
                addInOrder(t.wBulk.yy, w * dy * Fy);
            }
            if constexpr (all) {
                ++contacts[i];
                if constexpr (Both) ++contacts[j];
                if ((Both || i < j) && pairsOut)
                    pairsOut->emplace_back(static_cast<std::uint32_t>(i),
                                           static_cast<std::uint32_t>(j));
                t.maxF = std::max(t.maxF, r > 0.0 ? std::abs(f) : 0.0); // r = 0: no force
                t.wAll.xx += share * dx * Fx;
                t.wAll.xy += share * dx * Fy;
                t.wAll.yx += share * dy * Fx;
                t.wAll.yy += share * dy * Fy;
            }
        };
        // A weighed loop takes a row's partners two at a time, and the last one alone.
        const auto partnersOf = [&](std::uint32_t from, std::uint32_t to, auto both,
                                    auto images) GRANSHEAR_INLINE {
            std::uint32_t e = from;
            if constexpr (Weigh)
                for (; e + 1 < to; e += 2)
                    pair(TwoIndices{partners[e], partners[e + 1]}, both, images);
            for (; e < to; ++e) pair(partners[e], both, images);
        };
        const auto row = [&](auto images) GRANSHEAR_INLINE {
            partnersOf(list_.own(i), list_.cross(i), std::true_type{}, images);
            partnersOf(list_.cross(i), list_.end(i), std::false_type{}, images);
        };
        list_.plain(i) ? row(std::false_type{}) : row(std::true_type{});
        fx[i] += fxi;
        fy[i] += fyi;
    }
    return t;
}

template <bool Damped, bool Walled, CellEngine::Tally T, bool Weigh>
void CellEngine::kernel(const State& s, Result& out, ContactList* list) {
    const std::size_t nBlocks = list_.blocks();
    tallies_.resize(nBlocks);
    blockContacts_.resize(list ? nBlocks : 0);
    forBlocks(nBlocks, [&](std::size_t b) {
        ContactList* pairsOut = list ? &blockContacts_[b] : nullptr;
        if (pairsOut) pairsOut->clear();
        callOn(set_, [&](auto) GRANSHEAR_INLINE {
            tallies_[b] = block<Damped, Walled, T, Weigh>(b, s, out, pairsOut);
        });
        // A block lists the pairs whose lower index is its own: sorted block by block, the
        // blocks in order are sorted whole.
        if (pairsOut) std::sort(pairsOut->begin(), pairsOut->end());
    });
    if constexpr (T != Tally::None) {
        // In block order: the sums do not depend on the thread count.
        Tallies sum;
        for (const Tallies& t : tallies_) {
            sum.power += t.power;
            sum.energy += t.energy;
            sum.maxF = std::max(sum.maxF, t.maxF);
            sum.pairs += t.pairs;
            for (auto [to, from] : {std::pair{&sum.wAll, &t.wAll}, {&sum.wBulk, &t.wBulk}}) {
                to->xx += from->xx;
                to->xy += from->xy;
                to->yx += from->yx;
                to->yy += from->yy;
            }
        }
        out.dampingPower = sum.power;
        out.potentialEnergy = sum.energy;
        out.virialAll = sum.wAll;
        out.virialBulk = sum.wBulk;
        out.contactPairs = sum.pairs;
        out.maxPairForce = sum.maxF;
    }
    if (list) {
        std::size_t total = 0;
        for (const ContactList& c : blockContacts_) total += c.size();
        list->reserve(total);
        for (ContactList& c : blockContacts_) {
            list->insert(list->end(), c.begin(), c.end());
            ContactList().swap(c); // freed as it is copied: a diagnosis is rare, memory is not
        }
    }
}

} // namespace granshear::cells
