#include "check/CheckInput.hpp"

#include "io/DataFile.hpp"
#include "io/LammpsDump.hpp"
#include "io/TextFields.hpp"
#include "scene/SceneSchema.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace granshear {

namespace {
constexpr std::size_t kMaxTableBytes = std::size_t{4} << 30;

/// A CSV or whitespace table with named columns.
struct Table {
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;
    std::vector<long> lines;
    std::vector<PrintedPrecision> printed;     ///< per column
    std::vector<std::vector<double>> halfUnit; ///< per row and column
    double rounding(std::size_t row, std::size_t c) const {
        return printed[c].bound(rows[row][c], halfUnit[row][c]);
    }
    int column(const std::string& name) const {
        const auto it = std::find(columns.begin(), columns.end(), name);
        return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
    }
    /// The column of the step a row belongs to (LAMMPS names it TimeStep), or −1.
    int stepColumn() const {
        int c = -1;
        for (const char* name : {"step", "Step", "TimeStep", "timestep"})
            if (column(name) >= 0) c = column(name);
        return c;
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
            for (const std::string& c : t.columns) // which one would count is no one's guess
                if (std::count(t.columns.begin(), t.columns.end(), c) > 1)
                    at.fail("column '" + c + "' appears twice");
            t.printed.assign(t.columns.size(), {});
            if (!numeric) continue;
        }
        if (f.size() != t.columns.size())
            at.fail("a row has " + std::to_string(f.size()) + " fields; the header names " +
                    std::to_string(t.columns.size()));
        std::vector<double> row, half;
        for (std::size_t c = 0; c < f.size(); ++c) {
            row.push_back(parseReal(f[c], at, t.columns[c]));
            t.printed[c].add(f[c], row.back());
            half.push_back(PrintedPrecision::halfUnitOf(f[c]));
        }
        t.rows.push_back(std::move(row));
        t.halfUnit.push_back(std::move(half));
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

CheckFrame frameFromDump(const DumpFrame& d, const CheckInputSpec& spec) {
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
    f.afterStep = d.step != 0;
    State& s = f.state;
    s.box = bb.box;
    auto roundOf = [&](const std::pair<int, std::string>& c, std::size_t k) {
        return d.rounding(static_cast<std::size_t>(c.first), k);
    };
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
        if (const std::string why = tooWideForBox(diameter, s.box); !why.empty())
            fail(atom + ": " + r.second + " " + shortestReal(at(r, k)) + ": " + why, line);
        if (m.first >= 0) {
            if (!(at(m, k) > 0.0)) fail(atom + ": the mass must be > 0", line);
            f.givenMass.push_back(at(m, k));
        }
        s.addDisk(bb.x(px), bb.y(py), diameter, spec.mass, *role);
        s.id.back() = ids[k];
        f.type.push_back(types[k]);
        if (vx.first >= 0) s.vx.back() = at(vx, k), s.vy.back() = at(vy, k);
        if (fx.first >= 0) f.fx.push_back(at(fx, k)), f.fy.push_back(at(fy, k));
        // Scaled coordinates round in units of the box, and lo + xs·L rounds once more (an ulp
        // of x); x − xlo rounds where xlo ≠ 0, and folding a disk outside the box by an ulp.
        const double eps = std::numeric_limits<double>::epsilon();
        auto arithmetic = [&](double p, double lo, double hi, bool scaled) {
            return eps * ((scaled ? 2.0 * (std::abs(p) + std::abs(lo)) : std::abs(lo)) +
                          (p < lo || p >= hi ? std::abs(p) : 0.0));
        };
        const double ux = roundOf(x, k) * (x.second == "xs" ? d.hi[0] - d.lo[0] : 1.0) +
                          arithmetic(px, d.lo[0], d.hi[0], x.second == "xs");
        const double uy = roundOf(y, k) * (y.second == "ys" ? d.hi[1] - d.lo[1] : 1.0) +
                          arithmetic(py, d.lo[1], d.hi[1], y.second == "ys");
        f.roundPosition.push_back(std::hypot(ux, uy));
        f.roundDiameter.push_back((r.second == "radius" ? 2.0 : 1.0) * roundOf(r, k));
        if (m.first >= 0) f.roundMass.push_back(roundOf(m, k));
        if (vx.first >= 0) f.roundVelocity.push_back(std::hypot(roundOf(vx, k), roundOf(vy, k)));
        if (fx.first >= 0) f.roundForce.push_back(std::hypot(roundOf(fx, k), roundOf(fy, k)));
    }
    wrapIntoBox(s);
    for (std::size_t k = 1; k < s.size(); ++k)
        if (s.id[k] == s.id[k - 1])
            fail("atom id " + std::to_string(s.id[k]) + " appears twice", d.line);
    return f;
}

/// The forces file: `id,fx,fy`, or multi-frame `step,id,fx,fy` matched to the frames by step
/// (every frame gets exactly its rows; a data file's one frame takes the file's one step).
void attachForces(std::vector<CheckFrame>& frames, const std::string& path, bool dump) {
    const Table t = readTable(path);
    const int id = t.column("id"), fx = t.column("fx"), fy = t.column("fy");
    const int stepCol = t.stepColumn();
    if (id < 0 || fx < 0 || fy < 0)
        throw std::invalid_argument(path + ": the forces file needs columns id, fx, fy (and step "
                                           "for several frames)");
    if (dump && stepCol < 0)
        throw std::invalid_argument(path + ": forces for a dump's frames need a step column "
                                           "(step,id,fx,fy) to match them");
    std::map<std::int64_t, CheckFrame*> byStep;
    if (!dump && stepCol >= 0) { // a data file is one state, at the file's one step
        const auto st = integerValue(t.rows[0][static_cast<std::size_t>(stepCol)],
                                     FieldSource{path, t.lines[0]}, "step");
        frames[0].step = st;
    }
    for (CheckFrame& f : frames) {
        if (!f.fx.empty())
            throw std::invalid_argument(path + ": the frame at step " + std::to_string(f.step) +
                                        " already has fx fy columns: give forces once");
        if (!byStep.emplace(f.step, &f).second)
            throw std::invalid_argument(path + ": two frames at step " + std::to_string(f.step) +
                                        ": a forces file cannot tell them apart");
        f.fx.assign(f.state.size(), NAN);
        f.fy.assign(f.state.size(), NAN);
        f.roundForce.assign(f.state.size(), 0.0);
    }
    std::map<CheckFrame*, std::map<std::int64_t, std::size_t>> index;
    std::map<CheckFrame*, std::vector<bool>> seen;
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
        FieldSource at{path, t.lines[k]};
        CheckFrame* f = frames.data();
        if (stepCol >= 0) {
            const auto st = integerValue(t.rows[k][static_cast<std::size_t>(stepCol)], at, "step");
            const auto it = byStep.find(st);
            if (it == byStep.end())
                at.fail("step " + std::to_string(st) + " matches no frame of the state file");
            f = it->second;
        }
        auto& ix = index[f];
        if (ix.empty())
            for (std::size_t i = 0; i < f->state.size(); ++i) ix[f->state.id[i]] = i;
        auto& got = seen[f];
        got.resize(f->state.size(), false);
        const std::int64_t idv = integerValue(t.rows[k][static_cast<std::size_t>(id)], at, "id");
        const auto it = ix.find(idv);
        if (it == ix.end())
            at.fail("id " + std::to_string(idv) + " is not an atom of the frame at step " +
                    std::to_string(f->step));
        if (got[it->second])
            at.fail("atom id " + std::to_string(it->first) + " appears twice at step " +
                    std::to_string(f->step));
        got[it->second] = true;
        f->fx[it->second] = t.rows[k][static_cast<std::size_t>(fx)];
        f->fy[it->second] = t.rows[k][static_cast<std::size_t>(fy)];
        f->roundForce[it->second] = std::hypot(t.rounding(k, static_cast<std::size_t>(fx)),
                                               t.rounding(k, static_cast<std::size_t>(fy)));
    }
    for (CheckFrame& f : frames) {
        auto& got = seen[&f];
        got.resize(f.state.size(), false);
        for (std::size_t i = 0; i < f.state.size(); ++i)
            if (!got[i] && (f.state.box.periodicY || f.state.role[i] == Role::Bulk))
                throw std::invalid_argument(path + ": no force for atom id " +
                                            std::to_string(f.state.id[i]) + " at step " +
                                            std::to_string(f.step));
    }
}

void attachValues(std::vector<CheckFrame>& frames, const CheckInputSpec& spec) {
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
    const int stepCol = t.stepColumn();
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
        for (const auto& [q, cs] : use) {
            const double v = t.rows[k][static_cast<std::size_t>(cs.first)];
            f->values[q] = cs.second * v;
            f->roundValue[q] = t.rounding(k, static_cast<std::size_t>(cs.first));
        }
    }
    // Every frame is judged on the same quantities: a frame without its row is refused.
    for (const CheckFrame& f : frames)
        if (stepCol >= 0 && !rowOfStep.count(f.step))
            throw std::invalid_argument(spec.values + ": no row for step " +
                                        std::to_string(f.step) + " of " + spec.state);
}

/// Roles against geometry (CheckInput.hpp), with roles by height first where asked for.
void checkRoles(CheckFrame& f, const CheckInputSpec& spec) {
    State& s = f.state;
    if (s.box.periodicY) return;
    const std::string where = spec.state + ": frame at step " + std::to_string(f.step) + ": ";
    // By type where the input names them (dumps), else by role.
    auto typeOf = [&](std::size_t i) {
        return f.type.empty() ? std::string(s.role[i] == Role::Top ? "top" : "bottom") + " disks"
                              : "type " + std::to_string(f.type[i]);
    };
    std::map<std::string, std::pair<bool, bool>> sides; // boundary type -> (below, above)
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        // Walls sit at the ends of the box: a disk's side is its half.
        const bool above = s.y[i] >= 0.5 * s.box.Ly, below = !above;
        if (spec.rolesByY) {
            s.role[i] = above ? Role::Top : Role::Bottom;
            continue;
        }
        auto& side = sides[typeOf(i)];
        side.first = side.first || below;
        side.second = side.second || above;
    }
    // Each wall's disks in its own half: a role made of types from both halves is refused too.
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] != Role::Bulk && !sides[typeOf(i)].first != !sides[typeOf(i)].second) {
            const bool top = s.role[i] == Role::Top, above = s.y[i] >= 0.5 * s.box.Ly;
            if (top != above)
                throw std::invalid_argument(
                    where + "roles against geometry: " + typeOf(i) + " (atom id " +
                    std::to_string(s.id[i]) + ") is a " + (top ? "top" : "bottom") +
                    " boundary disk but lies in the " + (above ? "upper" : "lower") +
                    " half of the box: are --role top and --role bottom swapped, or given a "
                    "type of the other wall? (roles: " +
                    spec.roles.describe() + ")");
        }
    for (const auto& [type, side] : sides)
        if (side.first && side.second)
            throw std::invalid_argument(
                where + type +
                ": disks lie both below and above the bulk: one type for both walls. LAMMPS "
                "needs one type per wall (and per size, for its fixes and pair_coeff): give each "
                "wall its own types and map them with --role bottom=... --role top=..., or pass "
                "--roles-by-y to take each boundary disk's wall from its height");
    double mean[3] = {0, 0, 0};
    long count[3] = {0, 0, 0};
    for (std::size_t i = 0; i < s.size(); ++i) {
        const int r = static_cast<int>(s.role[i]);
        mean[r] += s.y[i];
        ++count[r];
    }
    const int bulk = static_cast<int>(Role::Bulk), bottom = static_cast<int>(Role::Bottom),
              top = static_cast<int>(Role::Top);
    for (int r : {bottom, top})
        if (count[r] == 0)
            throw std::invalid_argument(
                where + "the box is walled (ff in y) but no disk is a " +
                (r == top ? "top" : "bottom") + " boundary disk (roles: " + spec.roles.describe() +
                "): a walled scene needs both walls; map types with --role");
    for (int r = 0; r < 3; ++r)
        if (count[r]) mean[r] /= static_cast<double>(count[r]);
    char b[256];
    if (!(mean[top] > mean[bottom]) ||
        (count[bulk] && !(mean[top] > mean[bulk] && mean[bulk] > mean[bottom]))) {
        std::snprintf(b, sizeof b, "mean heights: top disks %.6g, bulk %.6g, bottom disks %.6g",
                      mean[top], count[bulk] ? mean[bulk] : NAN, mean[bottom]);
        throw std::invalid_argument(where + "roles against geometry: " + b +
                                    ": the top must lie above the bulk and the bulk above the "
                                    "bottom; are --role top and --role bottom swapped? (roles: " +
                                    spec.roles.describe() + ")");
    }
}

/// A dump's first non-blank line is an ITEM; a data file's is its title.
bool looksLikeDump(const std::string& path) {
    requireRegularFile(path, std::size_t{16} << 30); // a FIFO or device is never opened
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);)
        if (!splitFields(l).empty()) return l.rfind("ITEM:", 0) == 0;
    return false;
}

/// --tol CLASS=FACTOR items as tolerance factors.
std::map<std::string, double> parseTolerances(const std::vector<std::string>& items) {
    std::map<std::string, double> out;
    const auto classes = defaultCheckFactors();
    for (const std::string& t : items) {
        const auto eq = t.find('=');
        std::string names;
        for (const auto& [k, v] : classes) names += " " + k;
        const std::string cls = t.substr(0, eq);
        double v = 0.0;
        const char* b = t.c_str() + (eq == std::string::npos ? t.size() : eq + 1);
        const auto [p, ec] = std::from_chars(b, t.c_str() + t.size(), v);
        if (eq == std::string::npos || !classes.count(cls) || ec != std::errc{} ||
            p != t.c_str() + t.size() || !(v > 0.0 && v < 1.0))
            throw std::invalid_argument("--tol '" + t +
                                        "': expected CLASS=FACTOR with CLASS one "
                                        "of" +
                                        names + " and FACTOR in (0, 1)");
        out[cls] = v;
    }
    return out;
}
} // namespace

CheckSettings checkSettings(const Scene& sc, const std::vector<std::string>& tolerances,
                            long referenceMaxDisks) {
    CheckSettings settings;
    settings.interaction = sc.interaction;
    settings.skin = sc.run.skin;
    settings.factor = parseTolerances(tolerances);
    settings.referenceMaxDisks = static_cast<std::size_t>(referenceMaxDisks);
    settings.diameters = {1.0, sc.sizeRatio};
    settings.mass = sc.mass;
    settings.sceneDt = sc.run.dt;
    return settings;
}

void rebuildHalfStep(CheckFrame& f, double dt, const std::string& where) {
    if (f.fx.empty())
        throw std::invalid_argument(
            "--half-step-dt rebuilds velocities from the forces: the input gives none");
    State& s = f.state;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (!std::isfinite(f.fx[i] + f.fy[i]))
            throw std::invalid_argument(
                where + ": no force for atom id " + std::to_string(s.id[i]) +
                ": --half-step-dt rebuilds every disk's velocity from its force, boundary disks' "
                "too (the force the wall fix left them, often 0)");
    if (!f.afterStep) return; // set-up forces see the velocities as given
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.vx[i] -= 0.5 * dt * f.fx[i] / s.mass[i];
        s.vy[i] -= 0.5 * dt * f.fy[i] / s.mass[i];
    }
    f.rebuiltDt = dt;
}

CheckInputs loadCheckInputs(const CheckInputSpec& spec) {
    CheckInputs in;
    if (looksLikeDump(spec.state)) {
        in.kind = "dump";
        for (const DumpFrame& d : readLammpsDump(spec.state))
            in.frames.push_back(frameFromDump(d, spec));
        if (!spec.forces.empty()) attachForces(in.frames, spec.forces, true);
    } else {
        in.kind = "data file";
        CheckFrame f;
        f.state = loadDataFile(spec.state, spec.roles).state;
        f.afterStep = true; // a data file's velocities are taken as after a step
        f.givenMass = f.state.mass;
        f.state.mass.assign(f.state.size(), spec.mass);
        in.frames.push_back(std::move(f));
        if (!spec.forces.empty()) attachForces(in.frames, spec.forces, false);
    }
    for (CheckFrame& f : in.frames) {
        if (f.state.box.periodicY != in.frames.front().state.box.periodicY)
            throw std::invalid_argument(spec.state + ": frame at step " + std::to_string(f.step) +
                                        " is " + (f.state.box.periodicY ? "periodic" : "walled") +
                                        " in y and the first is not: one scene per check");
        checkRoles(f, spec);
    }
    if (spec.halfStepDt > 0.0)
        for (CheckFrame& f : in.frames)
            rebuildHalfStep(f, spec.halfStepDt, spec.forces.empty() ? spec.state : spec.forces);
    if (!spec.values.empty()) attachValues(in.frames, spec);
    return in;
}

} // namespace granshear
