#pragma once
/// \file DataFile.hpp
/// Packings as LAMMPS data files (MODEL.md §2b), readable by LAMMPS read_data and OVITO.
///
/// atom_style sphere: `Atoms # sphere` lines `id type diameter density x y z ix iy iz`,
/// `Velocities` lines `id vx vy vz wx wy wz`; 17 significant digits so a file round-trips bit
/// for bit. Types: 1/2 small/large bulk, 3/4 small/large bottom, 5/6 small/large top.
/// density = m/((4π/3) r³) so that LAMMPS assigns mass m. Walled scenes store the quench box
/// y ∈ [−h, L_y + h); the comment line carries granshear's geometry and each type's mass
/// (17 digits), since ρ (4π/3) r³ need not give back m to the last bit.
///
/// Reading follows LAMMPS's read_data: the box comes from `xlo xhi` / `ylo yhi` (granshear's
/// comment line, when present, must agree with it), atoms may come in any id order with gaps
/// (the state is stored in id order and keeps the ids), `Velocities` is optional but complete,
/// `Pair Coeffs` / `PairIJ Coeffs` are skipped, periodic coordinates outside the box are wrapped
/// with image flags. A file without granshear's comment is walled when it holds boundary types,
/// with h = −ylo and L_y = yhi − h. A disk's mass is its type's mass from the comment line, which
/// must lie within 4 ulp of ρ (4π/3) r³, else (files of other codes) ρ (4π/3) r³ itself. Every
/// number must parse whole; anything else is refused with the file, line and field.

#include "core/Reach.hpp"
#include "core/State.hpp"
#include "io/AtomicFile.hpp"
#include "io/TypeRoles.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace granshear {

/// Geometry recorded in the data file's first line, and where a file read came from.
struct PackingInfo {
    long N0 = 0;                       ///< bulk disks
    double h = 0.0;                    ///< boundary thickness (0 for periodic scenes)
    double phi = 0.0;                  ///< packing fraction of the quench box as prepared
    std::optional<std::uint64_t> seed; ///< placement seed; absent when granshear did not place it
};

/// A data file as read: the state (in id order), its geometry and where it came from.
struct PackingFile {
    State state;
    PackingInfo info;
    std::string sha256;           ///< of the file's bytes
    bool granshearHeader = false; ///< the first line carried granshear's geometry
    bool hasVelocities = false;   ///< the file has a Velocities section (else all are 0)
};

/// MODEL.md §2b's reading of a LAMMPS box: x periodic over [xlo, xhi); a periodic y over
/// [ylo, yhi); a walled y has its bulk over [0, L_y) with h = −ylo (ylo < 0 required) and
/// L_y = yhi − h. Positions are stored relative to (xlo, ylo) in periodic directions.
struct BoxBounds {
    Box box;
    double h = 0.0;
    double xlo = 0.0, ylo = 0.0;
    /// A file position in the state's frame (walled y is kept as it is).
    double x(double fileX) const { return fileX - xlo; }
    double y(double fileY) const { return box.periodicY ? fileY - ylo : fileY; }
    /// True when a state position lies within the reach of the box (core/Reach.hpp).
    bool withinImages(double stateX, double stateY) const {
        return withinReach(stateX, stateY, box);
    }
};
/// Throws std::invalid_argument naming `where` when the bounds are empty or a walled box has
/// ylo >= 0 or yhi <= −ylo.
BoxBounds boxFromBounds(double xlo, double xhi, double ylo, double yhi, bool walled,
                        const std::string& where);

/// Why a disk of `diameter` cannot be in `box`, or empty: the minimum image needs every
/// periodic length >= 2 (largest sigma_ij + skin) (engine/Engine.hpp), so no engine takes a
/// diameter over half of one, whatever the skin.
std::string tooWideForBox(double diameter, const Box& box);

/// The y bounds granshear writes for a box, data files and dumps alike (boxFromBounds reads
/// them back): [−h, L_y + h) walled, [0, L_y) periodic.
std::pair<double, double> writtenYBounds(const Box& box, double h);

/// The data file's text in disk id order, handed to `put` in pieces of about 1 MiB.
void formatDataFile(const State& state, const PackingInfo& info, const TextSink& put);
std::string formatDataFile(const State& state, const PackingInfo& info);
/// Written piece by piece (writeFileAtomically): the whole text is never held in memory.
void writeDataFile(const std::string& path, const State& state, const PackingInfo& info);
/// Throws std::invalid_argument naming the file and line when it is malformed or contradicts
/// itself. `roles` maps the file's atom types to bulk / bottom / top.
PackingFile loadDataFile(const std::string& path, const TypeRoles& roles = TypeRoles::standard());
/// loadDataFile of bytes already in memory; `source` names them in messages.
PackingFile parseDataFile(std::string bytes, const std::string& source,
                          const TypeRoles& roles = TypeRoles::standard());
/// The state of loadDataFile, and its geometry in `info` when given.
State readDataFile(const std::string& path, PackingInfo* info = nullptr,
                   const TypeRoles& roles = TypeRoles::standard());

} // namespace granshear
