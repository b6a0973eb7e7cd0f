#include "io/LammpsDump.hpp"

#include "io/DataFile.hpp"
#include "io/OutputSchema.hpp"
#include "io/TextFields.hpp"
#include "io/TypeRoles.hpp"

#include <cstdio>

#include <algorithm>
#include <stdexcept>

namespace granshear {

namespace {
constexpr std::size_t kMaxDumpBytes = std::size_t{16} << 30;

bool validBoundary(std::string_view b) {
    if (b == "pp") return true;
    auto fixedKind = [](char c) { return c == 'f' || c == 's' || c == 'm'; };
    return b.size() == 2 && fixedKind(b[0]) && fixedKind(b[1]);
}
} // namespace

bool DumpFrame::isInteger(const std::string& c) {
    return c == "id" || c == "type" || c == "ix" || c == "iy" || c == "iz" || c == "mol" ||
           c == "proc";
}

std::string formatDumpFrame(const State& s, long step, double h) {
    const bool walled = !s.box.periodicY;
    const double dSmall = *std::min_element(s.diameter.begin(), s.diameter.end());
    std::string o = "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n" +
                    std::to_string(s.size()) + "\nITEM: BOX BOUNDS pp " + (walled ? "ff" : "pp") +
                    " pp\n";
    char buf[320];
    const auto [ylo, yhi] = writtenYBounds(s.box, h);
    std::snprintf(buf, sizeof buf, "0 %.17g\n%.17g %.17g\n-0.5 0.5\n", s.box.Lx, ylo, yhi);
    o += buf;
    o += "ITEM: ATOMS " + columnNames("dump.lammpstrj") + "\n";
    for (std::size_t i : idOrder(s)) // whatever order memory keeps them in
        appendLine(o, s.id[i], standardType(s.role[i], s.diameter[i] != dSmall), s.x[i], s.y[i], 0,
                   s.vx[i], s.vy[i], 0.5 * s.diameter[i], s.imageX[i], walled ? 0 : s.imageY[i]);
    return o;
}

int DumpFrame::column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

std::vector<DumpFrame> readLammpsDump(const std::string& path) {
    TextFile file(path, kMaxDumpBytes);
    const std::size_t bytes = file.bytes();
    FieldSource at{path, 0};
    std::vector<DumpFrame> frames;
    std::string_view ln;
    auto next = [&](const char* what) -> std::string_view {
        if (!file.next(ln)) at.fail(std::string("the file ends before ") + what);
        at.line = file.line();
        return ln;
    };
    while (file.next(ln)) {
        at.line = file.line();
        if (splitFields(ln).empty()) continue;
        DumpFrame f;
        std::int64_t n = -1;
        bool haveStep = false, haveBox = false;
        // Items up to ITEM: ATOMS, in any order (LAMMPS may add TIME and UNITS).
        for (std::string_view item = ln;; item = next("ITEM: ATOMS")) {
            const std::string itemText(item);
            if (itemText.rfind("ITEM: ", 0) != 0)
                at.fail("expected an 'ITEM:' line of a LAMMPS dump, found " + quoted(item));
            if (itemText == "ITEM: TIMESTEP") {
                f.line = at.line;
                const auto w = splitFields(next("the timestep"));
                if (w.size() != 1) at.fail("the timestep must be one integer");
                f.step = parseInteger(w[0], at, "timestep");
                haveStep = true;
            } else if (itemText == "ITEM: NUMBER OF ATOMS") {
                const auto w = splitFields(next("the number of atoms"));
                if (w.size() != 1) at.fail("the number of atoms must be one integer");
                n = parseInteger(w[0], at, "number of atoms");
                if (n < 2 || static_cast<std::size_t>(n) > bytes / 4)
                    at.fail("number of atoms = " + std::to_string(n) +
                            ": allowed 2 up to what a file of " + std::to_string(bytes) +
                            " bytes can hold");
            } else if (itemText.rfind("ITEM: BOX BOUNDS", 0) == 0) {
                const auto w = splitFields(item);
                if (std::find(w.begin(), w.end(), "xy") != w.end())
                    at.fail("a triclinic box (xy xz yz) is not supported");
                if (w.size() != 6)
                    at.fail("ITEM: BOX BOUNDS needs three boundary flags (e.g. pp ff pp)");
                for (int a = 0; a < 3; ++a) {
                    f.boundary[a] = std::string(w[3 + static_cast<std::size_t>(a)]);
                    if (!validBoundary(f.boundary[a]))
                        at.fail("boundary flags " + quoted(f.boundary[a]) +
                                " are not LAMMPS's (pp, or two of f, s, m)");
                    const auto b = splitFields(next("the box bounds"));
                    if (b.size() != 2) at.fail("a box-bounds line needs lo and hi");
                    f.lo[a] = parseReal(b[0], at, "lo");
                    f.hi[a] = parseReal(b[1], at, "hi");
                }
                if (f.boundary[0] != "pp")
                    at.fail("x must be periodic (pp): granshear shears along a periodic x");
                haveBox = true;
            } else if (itemText.rfind("ITEM: ATOMS", 0) == 0) {
                const auto w = splitFields(item);
                for (std::size_t c = 2; c < w.size(); ++c) f.columns.emplace_back(w[c]);
                if (f.columns.empty()) at.fail("ITEM: ATOMS names no columns");
                for (std::size_t c = 0; c < f.columns.size(); ++c)
                    if (std::count(f.columns.begin(), f.columns.end(), f.columns[c]) > 1)
                        at.fail("column " + quoted(f.columns[c]) + " appears twice");
                break;
            } else if (itemText == "ITEM: TIME" || itemText.rfind("ITEM: UNITS", 0) == 0) {
                next("its value");
            } else {
                at.fail(quoted(item) + " is not an item granshear reads");
            }
        }
        if (!haveStep || n < 0 || !haveBox)
            at.fail("a frame needs ITEM: TIMESTEP, NUMBER OF ATOMS and BOX BOUNDS before ATOMS");
        const std::size_t nc = f.columns.size();
        // Every value takes at least 2 bytes ("0 "): bound the allocation by the file's size.
        if (static_cast<std::size_t>(n) * nc > bytes / 2)
            at.fail(std::to_string(n) + " atoms of " + std::to_string(nc) +
                    " columns cannot fit in a file of " + std::to_string(bytes) + " bytes");
        f.values.assign(nc, {});
        f.integers.assign(nc, {});
        f.halfUnit.assign(nc, {});
        // As data files: the count is a claim until the lines are read (a sparse file costs
        // nothing on disk), so reserve no more than kMaxReservedLines up front.
        const auto reserve = static_cast<std::size_t>(std::min<std::int64_t>(n, kMaxReservedLines));
        for (std::size_t c = 0; c < nc; ++c) {
            f.values[c].reserve(reserve);
            if (!DumpFrame::isInteger(f.columns[c])) f.halfUnit[c].reserve(reserve);
            if (DumpFrame::isInteger(f.columns[c])) f.integers[c].reserve(reserve);
        }
        for (std::int64_t a = 0; a < n; ++a) {
            const auto w = splitFields(next("the frame's last atom"));
            if (a == 0) f.firstAtomLine = at.line;
            if (w.size() != nc)
                at.fail("an atom line has " + std::to_string(w.size()) +
                        " fields; ITEM: ATOMS names " + std::to_string(nc));
            for (std::size_t c = 0; c < nc; ++c) {
                if (DumpFrame::isInteger(f.columns[c])) {
                    f.integers[c].push_back(parseInteger(w[c], at, f.columns[c]));
                    f.values[c].push_back(0.0);
                    continue;
                }
                const double v = parseReal(w[c], at, f.columns[c]);
                f.values[c].push_back(v);
                f.printed.add(w[c], v);
                f.halfUnit[c].push_back(PrintedPrecision::halfUnitOf(w[c]));
            }
        }
        frames.push_back(std::move(f));
    }
    if (frames.empty()) throw std::invalid_argument(path + ": no frames (not a LAMMPS dump?)");
    return frames;
}

} // namespace granshear
