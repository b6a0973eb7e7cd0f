#pragma once
/// \file LammpsDump.hpp
/// Frames of a LAMMPS custom dump (`dump ... custom N file id type x y ...`): box bounds,
/// boundary flags and named per-atom columns, read strictly (every number parses whole).

#include "core/State.hpp"

#include "io/TextFields.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace granshear {

/// Columns of the frames granshear writes: `id type x y z vx vy radius ix iy` (types as in data
/// files, MODEL.md §2b; positions wrapped into the box with image flags, so sheared positions
/// unwrap as x + ix·L_x, in OVITO too), at full precision. Walled frames have y bounds
/// [−h, L_y + h) and flags `pp ff pp`.
std::string formatDumpFrame(const State& state, long step, double h);

struct DumpFrame {
    std::int64_t step = 0;
    long line = 0; ///< line of its ITEM: TIMESTEP
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    std::string boundary[3]; ///< per axis, as written: "pp", "ff", "fs", ...
    std::vector<std::string> columns;
    /// values[c][k]: column c of the frame's k-th atom line (file order); integer columns
    /// (id, type, ix, iy, iz) hold 0 here and their values in `integers`.
    std::vector<std::vector<double>> values;
    std::vector<std::vector<std::int64_t>> integers;
    long firstAtomLine = 0; ///< line of the frame's first atom (atom k is on firstAtomLine + k)
    /// How the frame's float columns were printed (LAMMPS prints them all with one format,
    /// `dump_modify format float`, so they are judged together), and per number the half unit
    /// of its own last digit (TextFields.hpp): rounding(c, k) bounds what printing moved it.
    PrintedPrecision printed;
    std::vector<std::vector<double>> halfUnit;
    double rounding(std::size_t c, std::size_t k) const {
        return printed.bound(values[c][k], halfUnit[c][k]);
    }

    /// Index of a column, or −1.
    int column(const std::string& name) const;
    static bool isInteger(const std::string& column);
    std::size_t atoms() const { return values.empty() ? 0 : values[0].size(); }
};

/// Throws std::invalid_argument naming the file and line when it is not a custom dump, a frame
/// is truncated, a box is triclinic, its boundary flags are not LAMMPS's (p, or two of f, s, m
/// per axis), a number does not parse, or an integer column (id, type, ix, iy, iz) holds
/// anything but integers.
std::vector<DumpFrame> readLammpsDump(const std::string& path);

} // namespace granshear
