#pragma once
/// \file LinearProfile.hpp
/// The overshoot study's constraint (MODEL.md §3): after the final half kick of every step, shift
/// the bulk disks of each stress bin so that the bin's mean v_x equals u ⟨y⟩_b / L_y, the linear
/// profile at the bin's mean height; v_y is left alone. u is the top's current velocity.

#include "core/StressBins.hpp"

namespace granshear {

void enforceLinearProfile(State& state, const StressBins& bins, double topVelocity);

} // namespace granshear
