#pragma once
/// \file DataFile.hpp
/// Packings as LAMMPS data files (SPEC §2b), readable by LAMMPS read_data and OVITO.
///
/// atom_style sphere: `Atoms # sphere` lines `id type diameter density x y z ix iy iz`,
/// `Velocities` lines `id vx vy vz wx wy wz`; 17 significant digits so a file round-trips bit
/// for bit. Types: 1/2 small/large bulk, 3/4 small/large bottom, 5/6 small/large top.
/// density = m/((4π/3) r³) so that LAMMPS assigns mass m. Walled scenes store the quench box
/// y ∈ [−h, L_y + h); the comment line carries granshear's geometry.

#include "core/State.hpp"

#include <cstdint>
#include <string>

namespace granshear {

/// Geometry recorded in the data file's first line.
struct PackingInfo {
    long N0 = 0;      ///< bulk disks
    double h = 0.0;   ///< boundary thickness (0 for periodic scenes)
    double phi = 0.0; ///< packing fraction of the quench box as prepared
    std::uint64_t seed = 0;
};

std::string formatDataFile(const State& state, const PackingInfo& info);
void writeDataFile(const std::string& path, const State& state, const PackingInfo& info);
/// Throws std::invalid_argument naming the file and line when it is malformed.
State readDataFile(const std::string& path, PackingInfo* info = nullptr);

} // namespace granshear
