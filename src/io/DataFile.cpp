#include "io/DataFile.hpp"
#include "core/Version.hpp"

#include "io/AtomicFile.hpp"
#include "io/Sha256.hpp"
#include "io/TextFields.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace granshear {

namespace {
double sphereVolume(double d) {
    return 4.0 / 3.0 * std::numbers::pi * std::pow(0.5 * d, 3);
}

/// Data files up to this size are read (a million disks take about 250 MB).
constexpr std::size_t kMaxDataFileBytes = std::size_t{4} << 30;
/// The shortest Atoms line ("1 1 1 1 0 0 0" and its newline): bounds the atom count by the
/// file's size before anything is allocated.
constexpr std::size_t kShortestAtomLine = 14;
/// More atom types than this is no packing of disks (and would overflow PairIJ's count).
constexpr std::int64_t kMaxTypes = 1000000;

bool sameLength(double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
}

std::string num(double v) {
    std::string text;
    appendField(text, v); // "%.17g", as the Atoms lines
    return text;
}

/// A recorded mass may differ from the density formula's by the rounding of m/V, of its 17
/// digits and of ρ·V: about an ulp each way. Further apart, the file contradicts itself.
constexpr double kMassUlps = 4.0;

/// granshear's comment line: "... granshear <version> N0 n Lx a Ly b h c phi d seed e walls w
/// mass1 m1 mass2 m2 ..." (a mass for each type whose disks share one; older files have none).
struct Header {
    long N0 = 0;
    double Lx = 0, Ly = 0, h = 0, phi = 0;
    std::optional<std::uint64_t> seed;
    bool walled = false;
    std::map<std::int64_t, double> mass; ///< by atom type
};

std::optional<Header> parseHeader(const std::string& line, const FieldSource& at) {
    const auto w = splitFields(line);
    if (std::find(w.begin(), w.end(), "granshear") == w.end()) return std::nullopt;
    std::map<std::string_view, std::string_view> kv;
    for (std::size_t k = 0; k + 1 < w.size(); ++k) kv[w[k]] = w[k + 1];
    for (const char* key : {"N0", "Lx", "Ly", "h", "phi", "seed", "walls"})
        if (!kv.count(key)) at.fail(std::string("granshear's comment line lacks '") + key + "'");
    Header h;
    h.N0 = parseInteger(kv["N0"], at, "N0");
    h.Lx = parseReal(kv["Lx"], at, "Lx");
    h.Ly = parseReal(kv["Ly"], at, "Ly");
    h.h = parseReal(kv["h"], at, "h");
    h.phi = parseReal(kv["phi"], at, "phi");
    if (kv["seed"] != "none") {
        const std::int64_t s = parseInteger(kv["seed"], at, "seed");
        if (s < 0) at.fail("seed must be >= 0");
        h.seed = static_cast<std::uint64_t>(s);
    }
    const std::int64_t walls = parseInteger(kv["walls"], at, "walls");
    if (walls != 0 && walls != 1) at.fail("walls must be 0 or 1");
    h.walled = walls == 1;
    for (const auto& [key, value] : kv) {
        if (!key.starts_with("mass") || key.size() == 4) continue;
        const std::string field(key);
        const std::int64_t type = parseInteger(key.substr(4), at, field + "'s type");
        const double m = parseReal(value, at, field);
        if (!(std::isnormal(m) && m > 0.0)) at.fail(field + " must be a positive normal number");
        h.mass[type] = m;
    }
    return h;
}

struct Atom {
    std::int64_t id = 0;
    std::int64_t type = 0;
    double diameter = 0, density = 0, mass = 0, x = 0, y = 0;
    int ix = 0, iy = 0;
    double vx = 0, vy = 0;
    long line = 0, velocityLine = 0;
};

/// The first word of a line's comment: the atom-style hint of "Atoms # sphere".
std::string commentWord(const std::string& line) {
    const std::size_t hash = line.find('#');
    if (hash == std::string::npos) return "";
    const auto w = splitFields(std::string_view(line).substr(hash + 1));
    return w.empty() ? "" : std::string(w[0]);
}

int imageFlag(std::string_view t, const FieldSource& at, const char* field) {
    const std::int64_t v = parseInteger(t, at, field);
    if (!imageWithinReach(static_cast<double>(v)))
        at.fail(std::string(field) + " is out of range ±2^20");
    return static_cast<int>(v);
}
} // namespace

BoxBounds boxFromBounds(double xlo, double xhi, double ylo, double yhi, bool walled,
                        const std::string& where) {
    auto fail = [&](const std::string& what) { throw std::invalid_argument(where + ": " + what); };
    if (!(xhi > xlo)) fail("xhi must be > xlo");
    if (!(yhi > ylo)) fail("yhi must be > ylo");
    // Finite bounds can still be an infinite box (1e308 - -1e308), which no file can hold.
    if (!std::isfinite(xhi - xlo)) fail("the box length xhi - xlo must be finite");
    if (!std::isfinite(yhi - ylo)) fail("the box length yhi - ylo must be finite");
    BoxBounds b;
    b.xlo = xlo;
    b.ylo = ylo;
    b.box = Box{xhi - xlo, yhi - ylo, !walled};
    if (walled) {
        if (!(ylo < 0.0))
            fail("a walled box needs ylo < 0 (the bottom boundary lies in [ylo, 0)); ylo = " +
                 num(ylo));
        b.h = -ylo;
        b.box.Ly = yhi - b.h;
        if (!(b.box.Ly > 0.0)) fail("a walled box needs yhi > -ylo (L_y = yhi - h > 0)");
        // L_y + h, the yhi written back (writtenYBounds), must not round below this yhi, or a
        // disk at the top edge would lie outside the file written from this one.
        while (b.box.Ly + b.h < yhi) b.box.Ly = std::nextafter(b.box.Ly, yhi);
    }
    return b;
}

std::string tooWideForBox(double diameter, const Box& box) {
    const bool byX = !box.periodicY || box.Lx <= box.Ly;
    const double L = byX ? box.Lx : box.Ly;
    if (diameter <= 0.5 * L) return {};
    char bound[32];
    std::snprintf(bound, sizeof bound, "%.6g", 0.5 * L);
    const std::string side = byX ? "L_x" : "L_y";
    return "its diameter " + shortestReal(diameter) + " is wider than the box allows: at most " +
           side + "/2 = " + bound + " (" + side + " = " + shortestReal(L) +
           "; periodic lengths must be >= 2 x (largest sigma_ij + skin) for a unique minimum "
           "image)";
}

std::pair<double, double> writtenYBounds(const Box& box, double h) {
    return box.periodicY ? std::pair{0.0, box.Ly} : std::pair{-h, box.Ly + h};
}

void formatDataFile(const State& s, const PackingInfo& info, const TextSink& put) {
    const bool walled = !s.box.periodicY;
    const double dSmall = *std::min_element(s.diameter.begin(), s.diameter.end());
    std::vector<int> type(s.size());
    // Each type's mass, unless its disks differ (possible only in states read from other codes).
    std::map<int, std::optional<double>> mass;
    for (std::size_t i = 0; i < s.size(); ++i) {
        type[i] = standardType(s.role[i], s.diameter[i] != dSmall);
        const auto [it, first] = mass.emplace(type[i], s.mass[i]);
        if (!first && it->second != s.mass[i]) it->second.reset();
    }
    // Lines gather in a buffer handed on at about 1 MiB, so a million disks never sit in memory
    // as text.
    std::string out;
    constexpr std::size_t kPiece = std::size_t{1} << 20;
    out.reserve(kPiece + 1024);
    const auto flush = [&](bool always) {
        if (out.size() < kPiece && !always) return;
        put(out);
        out.clear();
    };
    char buf[512];
    const std::string seed = info.seed ? std::to_string(*info.seed) : "none";
    std::snprintf(buf, sizeof buf,
                  "LAMMPS data file: granshear %s N0 %ld Lx %.17g Ly %.17g h %.17g phi %.17g "
                  "seed %s walls %d",
                  GRANSHEAR_VERSION, info.N0, s.box.Lx, s.box.Ly, walled ? info.h : 0.0, info.phi,
                  seed.c_str(), walled ? 1 : 0);
    out += buf;
    // The masses themselves: m/V and back through the density column can be an ulp off.
    for (const auto& [t, m] : mass)
        if (m) out += " mass" + std::to_string(t) + " " + num(*m);
    out +=
        "\n\n" + std::to_string(s.size()) + " atoms\n" + (walled ? "6" : "2") + " atom types\n\n";
    const auto [ylo, yhi] = writtenYBounds(s.box, info.h);
    std::snprintf(buf, sizeof buf, "0 %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\n",
                  s.box.Lx, ylo, yhi);
    out += buf;
    out += "Atoms # sphere\n\n";
    const Permutation byId = idOrder(s); // whatever order memory keeps them in
    for (std::size_t i : byId) {
        appendLine(out, s.id[i], type[i], s.diameter[i], s.mass[i] / sphereVolume(s.diameter[i]),
                   s.x[i], s.y[i], 0, s.imageX[i], walled ? 0 : s.imageY[i], 0);
        flush(false);
    }
    out += "\nVelocities\n\n";
    for (std::size_t i : byId) {
        appendLine(out, s.id[i], s.vx[i], s.vy[i], 0, 0, 0, 0);
        flush(false);
    }
    flush(true);
}

std::string formatDataFile(const State& s, const PackingInfo& info) {
    std::string text;
    formatDataFile(s, info, [&](std::string_view piece) { text += piece; });
    return text;
}

void writeDataFile(const std::string& path, const State& s, const PackingInfo& info) {
    writeFileAtomically(path, [&](const TextSink& put) { formatDataFile(s, info, put); });
}

namespace {
PackingFile readPacking(TextFile& file, const TypeRoles& roles) {
    const std::string& path = file.path();
    const std::size_t bytes = file.bytes();
    FieldSource at{path, 1};
    std::string_view ln;
    if (!file.next(ln)) at.fail("an empty file");
    // Line 1 is LAMMPS's title line; granshear puts its geometry there.
    const std::optional<Header> header = parseHeader(std::string(ln), at);

    // Header section: counts and box bounds, up to the first section keyword.
    std::int64_t nAtoms = -1, nTypes = -1;
    long atomsLine = 0, typesLine = 0, yLine = 0, xLine = 0;
    std::optional<std::pair<double, double>> xb, yb, zb;
    auto isSection = [](const std::vector<std::string_view>& w) {
        if (w.empty()) return false;
        const std::string_view a = w[0];
        return a == "Atoms" || a == "Velocities" || a == "Masses" || a == "Pair" || a == "PairIJ" ||
               a == "Bonds" || a == "Angles" || a == "Dihedrals" || a == "Impropers" ||
               a == "Ellipsoids" || a == "Lines" || a == "Triangles" || a == "Bodies" ||
               a == "Bond" || a == "Angle" || a == "Dihedral" || a == "Improper";
    };
    bool more = false;
    std::vector<std::string_view> w;
    while ((more = file.next(ln))) {
        at.line = file.line();
        w = splitFields(ln);
        if (w.empty()) continue;
        if (isSection(w)) break;
        auto bound = [&](std::optional<std::pair<double, double>>& b, const char* lo,
                         const char* hi) {
            if (w.size() != 4) at.fail(std::string("'") + lo + " " + hi + "' needs two numbers");
            if (b) at.fail(std::string("a second '") + lo + " " + hi + "' line");
            b = {parseReal(w[0], at, lo), parseReal(w[1], at, hi)};
        };
        const std::string_view last = w.back();
        if (w.size() == 2 && last == "atoms") {
            if (atomsLine) at.fail("a second 'atoms' count");
            nAtoms = parseInteger(w[0], at, "atoms");
            atomsLine = at.line;
        } else if (w.size() == 3 && w[1] == "atom" && last == "types") {
            if (typesLine) at.fail("a second 'atom types' count");
            nTypes = parseInteger(w[0], at, "atom types");
            typesLine = at.line;
            if (nTypes < 1 || nTypes > kMaxTypes)
                at.fail("atom types = " + std::to_string(nTypes) + " is out of range 1.." +
                        std::to_string(kMaxTypes));
        } else if (w.size() >= 2 && w[w.size() - 2] == "xlo" && last == "xhi") {
            bound(xb, "xlo", "xhi");
            xLine = at.line;
        } else if (w.size() >= 2 && w[w.size() - 2] == "ylo" && last == "yhi") {
            bound(yb, "ylo", "yhi");
            yLine = at.line;
        } else if (w.size() >= 2 && w[w.size() - 2] == "zlo" && last == "zhi") {
            bound(zb, "zlo", "zhi");
        } else if (w.size() >= 3 && last == "yz") {
            at.fail("a triclinic box (xy xz yz) is not supported: granshear's box is rectangular");
        } else if (w.size() >= 2) {
            // Other counts ("0 bonds", "0 ellipsoids"): an empty count is harmless.
            const std::int64_t n = parseInteger(w[0], at, "count of " + quoted(w[1]));
            if (n != 0) at.fail(quoted(ln) + ": granshear reads disks only (atom_style sphere)");
        } else {
            at.fail(quoted(ln) + " is not a data-file header line");
        }
    }
    if (!atomsLine) at.fail("no 'atoms' count in the header");
    at.line = atomsLine;
    if (nAtoms < 2) at.fail("atoms = " + std::to_string(nAtoms) + ": at least 2 are needed");
    if (static_cast<std::size_t>(nAtoms) > bytes / kShortestAtomLine)
        at.fail("atoms = " + std::to_string(nAtoms) + " cannot fit in a file of " +
                std::to_string(bytes) + " bytes");
    at.line = file.line();
    if (!typesLine) at.fail("no 'atom types' count in the header");
    if (!xb || !yb) at.fail("the header needs 'xlo xhi' and 'ylo yhi'");
    if (zb && !(zb->first <= 0.0 && zb->second >= 0.0))
        at.fail("zlo zhi must contain z = 0 (granshear is 2D)");

    // The per-type masses of granshear's comment line (none in files of other codes).
    const std::map<std::int64_t, double> recorded =
        header ? header->mass : std::map<std::int64_t, double>{};
    for (const auto& m : recorded)
        if (m.first < 1 || m.first > nTypes)
            FieldSource{path, 1}.fail("mass" + std::to_string(m.first) + ": type " +
                                      std::to_string(m.first) + " is out of range 1.." +
                                      std::to_string(nTypes) + " (atom types)");

    std::vector<Atom> atoms;
    // The header's count is a claim until the lines are read: a sparse file of any apparent
    // size costs nothing on disk, so reserve no more than kMaxReservedLines up front.
    atoms.reserve(static_cast<std::size_t>(std::min<std::int64_t>(nAtoms, kMaxReservedLines)));
    // Atoms by id, built when the Atoms section ends: a sorted index, not a map (a node per
    // disk would be the largest allocation of a million-disk read).
    std::vector<std::size_t> order;
    auto indexAtoms = [&] {
        if (!order.empty()) return;
        order.resize(atoms.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return atoms[a].id < atoms[b].id; });
        // The repeat met first in the file is the one named, as a reader going line by line
        // would.
        std::size_t repeat = 0, first = 0;
        for (std::size_t k = 1; k < order.size(); ++k)
            if (atoms[order[k]].id == atoms[order[k - 1]].id &&
                (!repeat || atoms[order[k]].line < atoms[repeat].line)) {
                repeat = order[k];
                first = order[k - 1];
            }
        if (repeat) {
            at.line = atoms[repeat].line;
            at.fail("atom id " + std::to_string(atoms[repeat].id) +
                    " appears twice in Atoms (line " + std::to_string(atoms[first].line) + ")");
        }
    };
    auto atomWithId = [&](std::int64_t id) -> Atom* {
        const auto it =
            std::lower_bound(order.begin(), order.end(), id,
                             [&](std::size_t a, std::int64_t v) { return atoms[a].id < v; });
        return it != order.end() && atoms[*it].id == id ? &atoms[*it] : nullptr;
    };
    bool haveVelocities = false;
    // `ln`, `w` hold the section line that ended the header (when `more`).
    for (; more; more = file.next(ln)) {
        at.line = file.line();
        w = splitFields(ln);
        if (w.empty()) continue;
        const std::string_view name = w[0];
        std::int64_t count = 0;
        const std::string hint = commentWord(std::string(ln));
        if (name == "Atoms" && w.size() == 1) {
            if (!atoms.empty()) at.fail("a second Atoms section");
            if (!hint.empty() && hint != "sphere")
                at.fail("atom style " + quoted(hint) + ": granshear reads atom_style sphere files");
            count = nAtoms;
        } else if (name == "Velocities" && w.size() == 1) {
            if (atoms.empty()) at.fail("Velocities before Atoms");
            if (haveVelocities) at.fail("a second Velocities section");
            haveVelocities = true;
            indexAtoms();
            count = nAtoms;
        } else if (name == "Pair" && w.size() == 2 && w[1] == "Coeffs") {
            count = nTypes;
        } else if (name == "PairIJ" && w.size() == 2 && w[1] == "Coeffs") {
            count = nTypes * (nTypes + 1) / 2;
        } else if (name == "Masses") {
            at.fail("a Masses section: atom_style sphere takes each disk's mass from its density");
        } else {
            at.fail(quoted(ln) +
                    " is not a section granshear reads (Atoms, Velocities, Pair Coeffs, PairIJ "
                    "Coeffs)");
        }
        const std::string section(name);
        for (std::int64_t n = 0; n < count;) {
            if (!file.next(ln))
                at.fail(section + " ends after " + std::to_string(n) + " of " +
                        std::to_string(count) + " lines");
            at.line = file.line();
            const auto f = splitFields(ln);
            if (f.empty()) continue;
            ++n;
            if (section == "Pair" || section == "PairIJ") continue; // the model is in the scene
            if (isSection(f))
                at.fail(section + " ends after " + std::to_string(n - 1) + " of " +
                        std::to_string(count) + " lines");
            const std::int64_t id = parseInteger(f[0], at, "atom id");
            if (id < 1) at.fail("atom id " + std::to_string(id) + " must be >= 1");
            if (section == "Atoms") {
                if (f.size() != 7 && f.size() != 10)
                    at.fail("Atoms lines of atom_style sphere have 7 or 10 fields (id type "
                            "diameter density x y z [ix iy iz]); this one has " +
                            std::to_string(f.size()));
                Atom a;
                a.id = id;
                a.line = at.line;
                a.type = parseInteger(f[1], at, "type");
                if (a.type < 1 || a.type > nTypes)
                    at.fail("type " + std::to_string(a.type) + " is out of range 1.." +
                            std::to_string(nTypes) + " (atom types)");
                a.diameter = parseReal(f[2], at, "diameter");
                a.density = parseReal(f[3], at, "density");
                if (!(a.diameter > 0.0)) at.fail("diameter must be > 0");
                if (!(a.density > 0.0)) at.fail("density must be > 0");
                a.mass = a.density * sphereVolume(a.diameter);
                if (!(std::isnormal(a.mass)))
                    at.fail("the mass density x (4 pi/3) r^3 = " + num(a.mass) +
                            " is not a positive normal number");
                if (const auto m = recorded.find(a.type); m != recorded.end()) {
                    const double ulp =
                        std::nextafter(m->second, std::numeric_limits<double>::infinity()) -
                        m->second;
                    if (!(std::abs(a.mass - m->second) <= kMassUlps * ulp))
                        at.fail("density = " + num(a.density) + " gives mass " + num(a.mass) +
                                " (density x (4 pi/3) r^3), but the comment line records mass" +
                                std::to_string(a.type) + " " + num(m->second) + ": more than " +
                                num(kMassUlps) + " ulp apart");
                    a.mass = m->second; // exactly the mass granshear wrote
                }
                a.x = parseReal(f[4], at, "x");
                a.y = parseReal(f[5], at, "y");
                if (parseReal(f[6], at, "z") != 0.0) at.fail("z must be 0 (granshear is 2D)");
                if (f.size() == 10) {
                    a.ix = imageFlag(f[7], at, "ix");
                    a.iy = imageFlag(f[8], at, "iy");
                    imageFlag(f[9], at, "iz");
                }
                atoms.push_back(a);
            } else {
                if (f.size() != 7)
                    at.fail("Velocities lines of atom_style sphere have 7 fields (id vx vy vz wx "
                            "wy wz); this one has " +
                            std::to_string(f.size()));
                Atom* found = atomWithId(id);
                if (!found)
                    at.fail("Velocities names atom id " + std::to_string(id) + ", not in Atoms");
                Atom& a = *found;
                if (a.velocityLine)
                    at.fail("atom id " + std::to_string(id) +
                            " appears twice in Velocities (line " + std::to_string(a.velocityLine) +
                            ")");
                a.velocityLine = at.line;
                a.vx = parseReal(f[1], at, "vx");
                a.vy = parseReal(f[2], at, "vy");
                if (parseReal(f[3], at, "vz") != 0.0) at.fail("vz must be 0 (granshear is 2D)");
                for (int c = 4; c < 7; ++c) parseReal(f[static_cast<std::size_t>(c)], at, "w");
            }
        }
    }
    at.line = file.line();
    if (atoms.empty()) at.fail("no Atoms section");
    indexAtoms();

    // Roles, and whether the box is walled.
    State s;
    s.reserve(atoms.size());
    bool anyBoundary = false;
    std::vector<Role> role(atoms.size());
    for (std::size_t i = 0; i < atoms.size(); ++i) {
        const auto r = roles.roleOf(atoms[i].type);
        if (!r) {
            at.line = atoms[i].line;
            at.fail("type " + std::to_string(atoms[i].type) + " has no role (roles: " +
                    roles.describe() + "; map types with --role bulk=...,bottom=...,top=...)");
        }
        role[i] = *r;
        anyBoundary = anyBoundary || *r != Role::Bulk;
    }
    at.line = 1;
    bool walled = anyBoundary;
    if (header) {
        walled = header->walled;
        if (anyBoundary && !walled)
            at.fail("the comment line says walls 0 but the file has boundary disks");
    }
    if (!(xb->second > xb->first)) FieldSource{path, xLine}.fail("xhi must be > xlo");
    if (!std::isfinite(xb->second - xb->first))
        FieldSource{path, xLine}.fail("the box length xhi - xlo must be finite");
    const BoxBounds bb = boxFromBounds(xb->first, xb->second, yb->first, yb->second, walled,
                                       path + ":" + std::to_string(yLine));
    const double Lx = bb.box.Lx, Ly = bb.box.Ly, h = bb.h;
    Box box = bb.box;
    if (header) {
        auto agree = [&](const char* what, double said, double bounds) {
            if (!sameLength(said, bounds))
                at.fail(std::string("the comment line says ") + what + " " + num(said) +
                        " but the box bounds give " + num(bounds));
        };
        agree("Lx", header->Lx, Lx);
        agree("Ly", header->Ly, Ly);
        if (walled) agree("h", header->h, h);
        // The bounds were written as L_y + h and agree to round-off; the comment holds the
        // lengths themselves, so granshear reads its own files back bit for bit.
        box.Lx = header->Lx;
        box.Ly = header->Ly;
    }

    s.box = box;
    // Walled y must lie in the file's bounds and in those it is written back with (the
    // comment line's L_y may differ from the bounds' in the last digits).
    const double yTop = std::min(yb->second, writtenYBounds(box, h).second);
    for (std::size_t i : order) {
        const Atom& a = atoms[i];
        // Positions relative to the box's lower corner; a walled box keeps y as it is (its y
        // origin is the bulk's lower edge, ylo = −h).
        s.addDisk(bb.x(a.x), bb.y(a.y), a.diameter, a.mass, role[i]);
        const std::size_t j = s.size() - 1;
        s.id[j] = a.id;
        s.imageX[j] = a.ix;
        s.imageY[j] = walled ? 0 : a.iy;
        s.vx[j] = a.vx;
        s.vy[j] = a.vy;
        at.line = a.line;
        if (const std::string why = tooWideForBox(a.diameter, box); !why.empty())
            at.fail("atom id " + std::to_string(a.id) + ": " + why);
        if (!bb.withinImages(s.x[j], s.y[j]))
            at.fail("atom id " + std::to_string(a.id) + " lies more than 2^20 box lengths away");
        if (walled && a.iy != 0) at.fail("iy must be 0 in a walled file (y is not periodic)");
        if (walled && !(a.y >= yb->first && a.y <= yTop))
            at.fail("atom id " + std::to_string(a.id) + ": y = " + num(a.y) +
                    " lies outside the walled box [ylo, yhi] = [" + num(yb->first) + ", " +
                    num(yTop) + "]");
    }
    wrapIntoBox(s); // as LAMMPS's read_data: periodic coordinates folded, images counted
    // Folding adds the periods crossed to the image flags: they must stay in the range read.
    for (std::size_t j = 0; j < s.size(); ++j)
        if (!imageWithinReach(s.imageX[j]) || !imageWithinReach(s.imageY[j])) {
            at.line = atoms[order[j]].line;
            at.fail("atom id " + std::to_string(s.id[j]) +
                    ": its image flags with the periods its position lies away exceed ±2^20");
        }
    const long bulk = std::count(s.role.begin(), s.role.end(), Role::Bulk);
    if (header) {
        if (bulk != header->N0)
            FieldSource{path, 1}.fail("the comment line says N0 " + std::to_string(header->N0) +
                                      " but the file has " + std::to_string(bulk) + " bulk disks");
    }

    PackingFile out;
    {
        PackingInfo& info = out.info;
        double area = 0.0;
        for (double d : s.diameter) area += 0.25 * std::numbers::pi * d * d;
        info.N0 = header ? header->N0 : bulk;
        info.h = h;
        info.phi = header ? header->phi : area / (Lx * (yb->second - yb->first));
        info.seed = header ? header->seed : std::nullopt;
    }
    out.granshearHeader = header.has_value();
    out.hasVelocities = haveVelocities;
    out.sha256 = file.sha256(); // of the bytes just parsed: the file is read once
    out.state = std::move(s);
    return out;
}
} // namespace

PackingFile loadDataFile(const std::string& path, const TypeRoles& roles) {
    TextFile file(path, kMaxDataFileBytes);
    return readPacking(file, roles);
}

PackingFile parseDataFile(std::string bytes, const std::string& source, const TypeRoles& roles) {
    TextFile file = TextFile::fromBytes(source, std::move(bytes));
    return readPacking(file, roles);
}

State readDataFile(const std::string& path, PackingInfo* info, const TypeRoles& roles) {
    PackingFile f = loadDataFile(path, roles);
    if (info) *info = f.info;
    return std::move(f.state);
}

} // namespace granshear
