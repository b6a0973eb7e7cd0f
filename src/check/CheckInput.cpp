#include "check/CheckInput.hpp"

#include "io/DataFile.hpp"
#include "io/LammpsDump.hpp"
#include "io/TextFields.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <stdexcept>

namespace granshear {

namespace {
/// Fewer significant digits than this cannot carry a double to round-off (%.17g writes 17,
/// LAMMPS's default %g writes 6).
constexpr int kRoundOffDigits = 15;
constexpr std::size_t kMaxTableBytes = std::size_t{4} << 30;

/// A CSV or whitespace table with named columns.
struct Table {
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;
    std::vector<long> lines;
    std::vector<int> digits;
    int column(const std::string& name) const {
        const auto it = std::find(columns.begin(), columns.end(), name);
        return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
    }
};

std::vector<std::string_view> splitRow(const std::string& line) {
    std::string_view body(line);
    std::vector<std::string_view> out;
    if (body.find(',') == std::string_view::npos) return splitFields(body);
    std::size_t k = 0;
    while (true) {
        const std::size_t c = body.find(',', k);
        std::string_view f = body.substr(k, c == std::string_view::npos ? body.npos : c - k);
        while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
        while (!f.empty() && (f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
        out.push_back(f);
        if (c == std::string_view::npos) break;
        k = c + 1;
    }
    return out;
}

/// The header is the first line when it is not numeric, else the last '#' comment before the
/// first row (fix ave/time's "# TimeStep c_a c_b").
Table readTable(const std::string& path) {
    TextFile file(path, kMaxTableBytes);
    FieldSource at{path, 0};
    Table t;
    std::string lastComment;
    for (std::string_view ln; file.next(ln);) {
        at.line = file.line();
        const std::size_t first = ln.find_first_not_of(" \t");
        if (first == std::string_view::npos) continue;
        if (ln[first] == '#') {
            if (t.columns.empty()) lastComment = std::string(ln.substr(first + 1));
            continue;
        }
        const std::string line(ln);
        const auto f = splitRow(line);
        if (t.columns.empty()) {
            const bool numeric = !f.empty() && !f[0].empty() &&
                                 (std::isdigit(static_cast<unsigned char>(f[0][0])) ||
                                  f[0][0] == '-' || f[0][0] == '+' || f[0][0] == '.');
            for (std::string_view c : numeric ? splitFields(lastComment) : f)
                t.columns.emplace_back(c);
            if (t.columns.empty()) at.fail("no header naming the columns");
            t.digits.assign(t.columns.size(), 0);
            if (!numeric) continue;
        }
        if (f.size() != t.columns.size())
            at.fail("a row has " + std::to_string(f.size()) + " fields; the header names " +
                    std::to_string(t.columns.size()));
        std::vector<double> row;
        for (std::size_t c = 0; c < f.size(); ++c) {
            row.push_back(parseReal(f[c], at, t.columns[c]));
            if (row.back() != 0.0) t.digits[c] = std::max(t.digits[c], significantDigits(f[c]));
        }
        t.rows.push_back(std::move(row));
        t.lines.push_back(at.line);
    }
    if (t.rows.empty()) throw std::invalid_argument(path + ": no rows");
    return t;
}

/// A table value that must be an integer (an id, a step), exactly.
std::int64_t integerValue(double v, const FieldSource& at, const std::string& what) {
    if (!(v == std::floor(v) && std::abs(v) < 9007199254740992.0))
        at.fail(what + " = " + std::to_string(v) + " is not an integer below 2^53");
    return static_cast<std::int64_t>(v);
}

void notePrecision(CheckInputs& in, const std::string& what, int digits) {
    if (digits <= 0 || digits >= kRoundOffDigits) return;
    for (const std::string& l : in.lowPrecision)
        if (l.rfind(what + ":", 0) == 0) return;
    in.lowPrecision.push_back(what + ": at most " + std::to_string(digits) + " significant digits");
}

void rebuildHalfStep(CheckFrame& f, double dt) {
    State& s = f.state;
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.vx[i] -= 0.5 * dt * f.fx[i] / s.mass[i];
        s.vy[i] -= 0.5 * dt * f.fy[i] / s.mass[i];
    }
}

CheckFrame frameFromDump(const DumpFrame& d, const CheckInputSpec& spec, CheckInputs& in) {
    auto fail = [&](const std::string& what, long line) {
        throw std::invalid_argument(spec.state + ":" + std::to_string(line) + ": frame at step " +
                                    std::to_string(d.step) + ": " + what);
    };
    auto col = [&](std::initializer_list<const char*> names) -> std::pair<int, std::string> {
        for (const char* n : names)
            if (d.column(n) >= 0) return {d.column(n), n};
        return {-1, ""};
    };
    const auto id = col({"id"}), type = col({"type"}), x = col({"x", "xu", "xs"}),
               y = col({"y", "yu", "ys"}), r = col({"radius", "diameter"}), vx = col({"vx"}),
               vy = col({"vy"}), fx = col({"fx"}), fy = col({"fy"}), m = col({"mass"}),
               z = col({"z", "zu", "zs"});
    if (id.first < 0 || type.first < 0 || x.first < 0 || y.first < 0 || r.first < 0)
        fail("the dump needs columns id, type, x y (or xu yu / xs ys) and radius (or diameter)",
             d.line);
    if ((vx.first < 0) != (vy.first < 0)) fail("give both vx and vy", d.line);
    if ((fx.first < 0) != (fy.first < 0)) fail("give both fx and fy", d.line);
    if (vx.first < 0 && spec.needVelocities)
        fail("the scene is damped, so forces depend on velocities: the dump needs vx vy", d.line);
    const bool walled = d.boundary[1] != "pp";
    const BoxBounds bb = boxFromBounds(d.lo[0], d.hi[0], d.lo[1], d.hi[1], walled,
                                       spec.state + ":" + std::to_string(d.line));
    CheckFrame f;
    f.step = d.step;
    State& s = f.state;
    s.box = bb.box;
    auto at = [&](const std::pair<int, std::string>& c, std::size_t k) {
        return d.values[static_cast<std::size_t>(c.first)][k];
    };
    const auto& ids = d.integers[static_cast<std::size_t>(id.first)];
    const auto& types = d.integers[static_cast<std::size_t>(type.first)];
    // The state in id order, the order every output keeps.
    std::vector<std::size_t> order(d.atoms());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    for (std::size_t k : order) {
        const long line = d.firstAtomLine + static_cast<long>(k);
        const std::string atom = "atom id " + std::to_string(ids[k]);
        if (ids[k] < 1) fail(atom + ": ids must be >= 1", line);
        const auto role = spec.roles.roleOf(types[k]);
        if (!role)
            fail(atom + ": type " + std::to_string(types[k]) +
                     " has no role (roles: " + spec.roles.describe() + "; map types with --role)",
                 line);
        if (*role != Role::Bulk && !walled)
            fail(atom + " is a boundary disk but the box is periodic in y (pp)", line);
        double px = at(x, k), py = at(y, k);
        if (x.second == "xs") px = d.lo[0] + px * (d.hi[0] - d.lo[0]);
        if (y.second == "ys") py = d.lo[1] + py * (d.hi[1] - d.lo[1]);
        if (walled && !(py >= d.lo[1] && py <= d.hi[1]))
            fail(atom + ": y lies outside the walled box", line);
        if (!bb.withinImages(bb.x(px), bb.y(py)))
            fail(atom + " lies more than 2^20 box lengths away", line);
        if (z.first >= 0 && at(z, k) != 0.0 && z.second != "zs")
            fail(atom + ": z must be 0 (granshear is 2D)", line);
        const double diameter = (r.second == "radius" ? 2.0 : 1.0) * at(r, k);
        if (!(diameter > 0.0)) fail(atom + ": the diameter must be > 0", line);
        const double mass = m.first >= 0 ? at(m, k) : spec.mass;
        if (!(mass > 0.0)) fail(atom + ": the mass must be > 0", line);
        s.addDisk(bb.x(px), bb.y(py), diameter, mass, *role);
        s.id.back() = ids[k];
        if (vx.first >= 0) s.vx.back() = at(vx, k), s.vy.back() = at(vy, k);
        if (fx.first >= 0) f.fx.push_back(at(fx, k)), f.fy.push_back(at(fy, k));
    }
    wrapIntoBox(s);
    for (std::size_t k = 1; k < s.size(); ++k)
        if (s.id[k] == s.id[k - 1])
            fail("atom id " + std::to_string(s.id[k]) + " appears twice", d.line);
    for (const auto& c : {x, y, vx, vy, fx, fy})
        if (c.first >= 0)
            notePrecision(in, spec.state + " column " + c.second,
                          d.digits[static_cast<std::size_t>(c.first)]);
    return f;
}

void attachForces(CheckFrame& f, const std::string& path, CheckInputs& in) {
    const Table t = readTable(path);
    const int id = t.column("id"), fx = t.column("fx"), fy = t.column("fy");
    if (id < 0 || fx < 0 || fy < 0)
        throw std::invalid_argument(path + ": the forces file needs columns id, fx, fy");
    std::map<std::int64_t, std::size_t> index;
    for (std::size_t i = 0; i < f.state.size(); ++i) index[f.state.id[i]] = i;
    f.fx.assign(f.state.size(), NAN);
    f.fy.assign(f.state.size(), NAN);
    std::vector<bool> seen(f.state.size(), false);
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
        FieldSource at{path, t.lines[k]};
        const std::int64_t idv = integerValue(t.rows[k][static_cast<std::size_t>(id)], at, "id");
        const auto it = index.find(idv);
        if (it == index.end())
            at.fail("id " + std::to_string(idv) + " is not an atom of the state");
        if (seen[it->second]) at.fail("atom id " + std::to_string(it->first) + " appears twice");
        seen[it->second] = true;
        f.fx[it->second] = t.rows[k][static_cast<std::size_t>(fx)];
        f.fy[it->second] = t.rows[k][static_cast<std::size_t>(fy)];
    }
    for (std::size_t i = 0; i < f.state.size(); ++i)
        if (!seen[i] && (f.state.box.periodicY || f.state.role[i] == Role::Bulk))
            throw std::invalid_argument(path + ": no force for atom id " +
                                        std::to_string(f.state.id[i]));
    notePrecision(in, path + " column fx", t.digits[static_cast<std::size_t>(fx)]);
    notePrecision(in, path + " column fy", t.digits[static_cast<std::size_t>(fy)]);
}

void attachValues(std::vector<CheckFrame>& frames, const CheckInputSpec& spec, CheckInputs& in) {
    const Table t = readTable(spec.values);
    // quantity -> (column, sign)
    std::map<std::string, std::pair<int, double>> use;
    for (const std::string& q : scalarQuantities())
        if (t.column(q) >= 0) use[q] = {t.column(q), 1.0};
    for (const std::string& m : spec.valueMap) {
        const auto eq = m.find('=');
        const std::string q = m.substr(0, eq);
        if (eq == std::string::npos || quantityClass(q).empty() || q == "force") {
            std::string known;
            for (const std::string& k : scalarQuantities()) known += " " + k;
            throw std::invalid_argument(
                "--value '" + m + "': expected QUANTITY=[-]COLUMN with QUANTITY one of" + known);
        }
        std::string c = m.substr(eq + 1);
        const double sign = !c.empty() && c[0] == '-' ? -1.0 : 1.0;
        if (sign < 0) c.erase(0, 1);
        if (t.column(c) < 0)
            throw std::invalid_argument("--value '" + m + "': " + spec.values + " has no column '" +
                                        c + "'");
        use[q] = {t.column(c), sign};
    }
    if (use.empty())
        throw std::invalid_argument(spec.values + ": no column names a quantity (map columns "
                                                  "with --value QUANTITY=COLUMN)");
    int stepCol = -1;
    for (const char* name : {"step", "Step", "TimeStep", "timestep"})
        if (t.column(name) >= 0) stepCol = t.column(name);
    if (stepCol < 0 && (frames.size() != 1 || t.rows.size() != 1))
        throw std::invalid_argument(spec.values + ": " + std::to_string(t.rows.size()) +
                                    " rows for " + std::to_string(frames.size()) +
                                    " frames: give a step column to match them");
    std::map<std::int64_t, CheckFrame*> byStep;
    for (CheckFrame& f : frames) {
        if (stepCol >= 0 && byStep.count(f.step))
            throw std::invalid_argument(spec.state + ": two frames at step " +
                                        std::to_string(f.step) +
                                        ": a values table cannot tell them apart");
        byStep[f.step] = &f;
    }
    std::map<std::int64_t, long> rowOfStep;
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
        CheckFrame* f = frames.data();
        if (stepCol >= 0) {
            const FieldSource at{spec.values, t.lines[k]};
            const std::int64_t st =
                integerValue(t.rows[k][static_cast<std::size_t>(stepCol)], at, "step");
            if (!rowOfStep.emplace(st, t.lines[k]).second)
                at.fail("step " + std::to_string(st) + " appears twice (line " +
                        std::to_string(rowOfStep[st]) + ")");
            const auto it = byStep.find(st);
            if (it == byStep.end())
                at.fail("step " + std::to_string(st) + " matches no frame of " + spec.state);
            f = it->second;
        }
        for (const auto& [q, cs] : use)
            f->values[q] = cs.second * t.rows[k][static_cast<std::size_t>(cs.first)];
    }
    // Every frame is judged on the same quantities: a frame without its row is refused.
    for (const CheckFrame& f : frames)
        if (stepCol >= 0 && !rowOfStep.count(f.step))
            throw std::invalid_argument(spec.values + ": no row for step " +
                                        std::to_string(f.step) + " of " + spec.state);
    for (const auto& [q, cs] : use)
        notePrecision(in, spec.values + " column " + t.columns[static_cast<std::size_t>(cs.first)],
                      t.digits[static_cast<std::size_t>(cs.first)]);
}

/// A dump's first non-blank line is an ITEM; a data file's is its title.
bool looksLikeDump(const std::string& path) {
    requireRegularFile(path, std::size_t{16} << 30); // a FIFO or device is never opened
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);)
        if (!splitFields(l).empty()) return l.rfind("ITEM:", 0) == 0;
    return false;
}
} // namespace

CheckInputs loadCheckInputs(const CheckInputSpec& spec) {
    CheckInputs in;
    if (looksLikeDump(spec.state)) {
        in.kind = "dump";
        for (const DumpFrame& d : readLammpsDump(spec.state))
            in.frames.push_back(frameFromDump(d, spec, in));
        if (!spec.forces.empty())
            throw std::invalid_argument("--forces is for data files; a dump gives its forces as "
                                        "fx fy columns");
    } else {
        in.kind = "data file";
        CheckFrame f;
        f.state = loadDataFile(spec.state, spec.roles).state;
        if (!spec.forces.empty()) attachForces(f, spec.forces, in);
        in.frames.push_back(std::move(f));
    }
    if (spec.halfStepDt > 0.0)
        for (CheckFrame& f : in.frames) {
            if (f.fx.empty())
                throw std::invalid_argument("--half-step-dt rebuilds velocities from the forces: "
                                            "the input gives none");
            if (in.kind == "data file" || f.step != 0) rebuildHalfStep(f, spec.halfStepDt);
        }
    if (!spec.values.empty()) attachValues(in.frames, spec, in);
    return in;
}

} // namespace granshear
