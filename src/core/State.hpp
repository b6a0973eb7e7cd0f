#pragma once
/// \file State.hpp
/// The simulated system: a 2D box and the disks in it, stored as structure-of-arrays.
///
/// Units (MODEL.md §1): small diameter σ = 1, energy ε = 1, mass m = 1, time σ√(m/ε).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace granshear {

/// What a disk does in a scene. Bulk disks obey Newton's equations; boundary disks form the
/// rough walls of a sheared scene and never interact with each other (MODEL.md §2).
enum class Role : std::uint8_t { Bulk = 0, Bottom = 1, Top = 2 };

/// Rectangular box [0, Lx) × [0, Ly). x is always periodic; y is periodic or open
/// ("walled": the walls are made of boundary disks, there is no y image).
struct Box {
    double Lx = 0.0;
    double Ly = 0.0;
    bool periodicY = true;
};

/// Interaction parameters of the pair law (MODEL.md §1):
/// F_ij = [(ε/σ_ij)(1 − r/σ_ij) − b (v_i − v_j)·r̂_ij] r̂_ij for r < σ_ij.
struct Interaction {
    double epsilon = 1.0;    ///< energy scale ε
    double damping = 0.0375; ///< normal damping coefficient b (force per unit normal velocity)
};

/// Positions are kept inside the box along periodic axes (as LAMMPS does), with integer image
/// counts recording how often each disk crossed: the unwrapped position is
/// x + imageX·Lx (likewise y). Engines apply the minimum image themselves and accept any
/// positions, but separations of in-box positions are free of folding round-off.
struct State {
    Box box;
    std::vector<double> x, y;        ///< position, in [0, Lx) × [0, Ly) along periodic axes
    std::vector<int> imageX, imageY; ///< periodic images crossed
    std::vector<double> vx, vy;      ///< velocity
    std::vector<double> diameter;
    std::vector<double> mass;
    std::vector<Role> role;
    /// Atom ids (LAMMPS tags), kept from the file a state was read from and written back to
    /// every output; 1..N in creation order for generated states.
    std::vector<std::int64_t> id;

    std::size_t size() const { return x.size(); }
    double unwrappedX(std::size_t i) const { return x[i] + imageX[i] * box.Lx; }
    double unwrappedY(std::size_t i) const { return y[i] + imageY[i] * box.Ly; }

    void reserve(std::size_t n) {
        for (auto* v : {&x, &y, &vx, &vy, &diameter, &mass}) v->reserve(n);
        imageX.reserve(n);
        imageY.reserve(n);
        role.reserve(n);
        id.reserve(n);
    }
    /// Appends one disk at rest, at the given position (call wrapIntoBox to fold it).
    void addDisk(double px, double py, double d, double m = 1.0, Role r = Role::Bulk) {
        x.push_back(px);
        y.push_back(py);
        imageX.push_back(0);
        imageY.push_back(0);
        vx.push_back(0.0);
        vy.push_back(0.0);
        diameter.push_back(d);
        mass.push_back(m);
        role.push_back(r);
        id.push_back(static_cast<std::int64_t>(id.size()) + 1);
    }
};

/// Folds every position into the box along periodic axes, counting the crossings in the image
/// counts. A disk already inside is untouched, so calling it every step costs no precision.
void wrapIntoBox(State& s);

/// Whether `pos` lies in [0, L) (NaN does not): a coordinate wrapAxis leaves as it is. Both
/// tests always made (`&`, not `&&`), so that a loop over disks using it vectorises.
inline bool insideAxis(double pos, double L) {
    return (pos >= 0.0) & (pos < L);
}

/// wrapIntoBox for one coordinate: folds `pos` into [0, L), counting the periods in `image`.
/// Inline, so that an integrator's drift folds the disks it moved in the same pass.
inline void wrapAxis(double& pos, int& image, double L) {
    if (insideAxis(pos, L)) return;
    const double k = std::floor(pos / L);
    pos -= k * L;
    // A disk flung beyond 2^30 periods (or to NaN) must not overflow the int: its image count
    // saturates there, past the ±2^20 the run's stability check and the readers refuse.
    image += k >= -0x1p30 && k <= 0x1p30 ? static_cast<int>(k) : (k > 0.0 ? 1 << 30 : -(1 << 30));
    // Round-off can land exactly on L (or just below 0): fold once more.
    if (pos >= L) pos -= L, image += 1;
    if (pos < 0.0) pos += L, image -= 1;
}

/// Largest nearest-image displacement |Δx|, |Δy| of any disk between two states of the same
/// disks in the same box.
double maxDisplacement(const State& a, const State& b);

/// A reordering of the disks: order[k] is the index of the disk that goes to position k.
using Permutation = std::vector<std::uint32_t>;

/// out[k] = v[order[k]]: one per-disk array in a new order (order must be a permutation of
/// v's indices).
template <class T>
std::vector<T> permuted(const std::vector<T>& v, const Permutation& order) {
    std::vector<T> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
    return out;
}

/// The state with disk order[k] of `s` at position k, every per-disk array alike (ids travel
/// with their disks). Refuses (std::invalid_argument) an `order` that is not a permutation of
/// 0..N-1.
State permuted(const State& s, const Permutation& order);
/// s = permuted(s, order), an array at a time (it holds one array's copy, not the state's).
void permute(State& s, const Permutation& order);

/// The positions of the disks in ascending id: files and checkpoints are written in this order,
/// whatever order the disks are kept in memory.
Permutation idOrder(const State& s);

/// inverse(p)[p[k]] = k.
Permutation inverse(const Permutation& p);

/// Largest contact distance σ_ij = (σ_i + σ_j)/2 over all pairs: the largest diameter.
double largestContactDistance(const State& s);

} // namespace granshear
