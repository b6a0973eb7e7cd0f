#pragma once
/// \file Placement.hpp
/// Random placement of a 50:50 bidisperse packing (MODEL.md §1–2), before the quench.

#include "core/State.hpp"

#include <cstdint>

namespace granshear {

/// Mean disk area ā = (π/4)(1 + r²)/2 of the 50:50 mixture with diameters 1 and r.
double meanDiskArea(double sizeRatio);

/// Side L of the square box holding n disks at packing fraction phi: L = √(n ā/φ).
double squareSideFor(std::size_t n, double phi, double sizeRatio);

/// n disks at rest with uniform random positions in `box`; the first n/2 drawn are small
/// (σ = 1), the rest large (σ = sizeRatio); all of mass 1 and role Bulk. They are stored in row
/// order (bands of width 2 in y, by x within a band) so that memory order follows space. The
/// seed fixes every bit.
State randomPlacement(std::size_t n, const Box& box, std::uint64_t seed, double sizeRatio = 1.4);

/// Sets every disk's velocity components to independent normal deviates of r.m.s. `rms`
/// (drawn v_x then v_y, disk by disk, from the seed).
void randomVelocities(State& state, double rms, std::uint64_t seed);

/// Packing fraction Σ π σ_i²/4 / (Lx Ly).
double packingFraction(const State& state);

} // namespace granshear
