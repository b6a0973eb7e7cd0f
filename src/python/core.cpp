/// \file core.cpp
/// granshear's compiled core for Python (`granshear._core`): the engines and `check` over numpy
/// arrays, in process. The pure-Python package beside it (src/python/granshear/) is the API;
/// this module only converts arrays, checks them as the data-file reader checks a file, and
/// calls the same C++ the command line calls.

#include "app/Commands.hpp"
#include "check/Check.hpp"
#include "check/CheckInput.hpp"
#include "engine/Engine.hpp"
#include "io/AtomicFile.hpp"
#include "io/DataFile.hpp"
#include "io/OutputSchema.hpp"
#include "io/TypeRoles.hpp"
#include "protocols/RunPlan.hpp"
#include "protocols/TestState.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/Scene.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <set>
#include <stdexcept>

namespace py = pybind11;
using namespace granshear;

namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Integers = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

/// A (n,) or (n, 2) array's values, checked finite; `name` names it in every message.
std::vector<double> column(const Doubles& a, std::size_t n, int width, const std::string& name,
                           int component = 0) {
    const bool shapeOk = width == 1 ? a.ndim() == 1 && static_cast<std::size_t>(a.shape(0)) == n
                                    : a.ndim() == 2 && static_cast<std::size_t>(a.shape(0)) == n &&
                                          a.shape(1) == width;
    if (!shapeOk) {
        std::string got = "(";
        for (py::ssize_t d = 0; d < a.ndim(); ++d)
            got += (d ? ", " : "") + std::to_string(a.shape(d));
        throw std::invalid_argument(name + ": expected shape (" + std::to_string(n) +
                                    (width == 1 ? "," : ", " + std::to_string(width)) + "), got " +
                                    got + (a.ndim() == 1 ? ",)" : ")"));
    }
    std::vector<double> out(n);
    const double* p = a.data();
    for (std::size_t i = 0; i < n; ++i) {
        out[i] = p[i * static_cast<std::size_t>(width) + static_cast<std::size_t>(component)];
        if (!std::isfinite(out[i]))
            throw std::invalid_argument(name + "[" + std::to_string(i) +
                                        "] = " + std::to_string(out[i]) + " is not finite");
    }
    return out;
}

/// A State from arrays, checked as the data-file reader checks a file: shapes, finite numbers,
/// diameters > 0, ids >= 1 and unique, roles 0 bulk / 1 bottom / 2 top, boundary disks only in
/// a walled box, box lengths finite and > 0.
State stateFrom(const Doubles& positions, const Doubles& diameters,
                const std::optional<Doubles>& velocities, const std::optional<Integers>& roles,
                const std::optional<Integers>& ids, double Lx, double Ly, bool walled,
                double mass) {
    if (positions.ndim() != 2 || positions.shape(1) != 2)
        throw std::invalid_argument("positions: expected shape (N, 2)");
    const auto n = static_cast<std::size_t>(positions.shape(0));
    if (n < 2) throw std::invalid_argument("positions: at least 2 disks, got " + std::to_string(n));
    for (const auto& [v, name] : {std::pair{Lx, "box Lx"}, std::pair{Ly, "box Ly"}})
        if (!(std::isfinite(v) && v > 0.0))
            throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) +
                                        ": allowed a finite length > 0");
    const auto x = column(positions, n, 2, "positions", 0),
               y = column(positions, n, 2, "positions", 1);
    const auto d = column(diameters, n, 1, "diameters");
    std::vector<double> vx(n, 0.0), vy(n, 0.0);
    if (velocities) {
        vx = column(*velocities, n, 2, "velocities", 0);
        vy = column(*velocities, n, 2, "velocities", 1);
    }
    State s;
    s.box = Box{Lx, Ly, !walled};
    s.reserve(n);
    for (const auto& [a, name] : {std::pair{&ids, "ids"}, std::pair{&roles, "roles"}})
        if (*a && ((*a)->ndim() != 1 || static_cast<std::size_t>((*a)->shape(0)) != n))
            throw std::invalid_argument(std::string(name) + ": expected shape (" +
                                        std::to_string(n) + ",)");
    std::set<std::int64_t> seen;
    for (std::size_t i = 0; i < n; ++i) {
        if (!(d[i] > 0.0))
            throw std::invalid_argument("diameters[" + std::to_string(i) + "]: must be > 0");
        std::int64_t id = static_cast<std::int64_t>(i) + 1;
        if (ids) {
            id = ids->data()[i];
            if (id < 1)
                throw std::invalid_argument("ids[" + std::to_string(i) +
                                            "] = " + std::to_string(id) + ": ids must be >= 1");
            if (!seen.insert(id).second)
                throw std::invalid_argument("ids[" + std::to_string(i) + "]: atom id " +
                                            std::to_string(id) + " appears twice");
        }
        Role role = Role::Bulk;
        if (roles) {
            const std::int64_t r = roles->data()[i];
            if (r < 0 || r > 2)
                throw std::invalid_argument("roles[" + std::to_string(i) +
                                            "] = " + std::to_string(r) +
                                            ": allowed 0 (bulk), 1 (bottom), 2 (top)");
            role = static_cast<Role>(r);
            if (role != Role::Bulk && !walled)
                throw std::invalid_argument(
                    "roles[" + std::to_string(i) + "]: atom id " + std::to_string(id) +
                    " is a boundary disk but the box is periodic in y (walled=False)");
        }
        s.addDisk(x[i], y[i], d[i], mass, role);
        s.id.back() = id;
        s.vx.back() = vx[i];
        s.vy.back() = vy[i];
    }
    wrapIntoBox(s);
    return s;
}

py::array_t<double> array(const std::vector<double>& v) {
    py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

py::dict tensor(const Tensor2& w) {
    py::dict d;
    d["xx"] = w.xx, d["xy"] = w.xy, d["yx"] = w.yx, d["yy"] = w.yy;
    return d;
}

py::dict forces(const Doubles& positions, const Doubles& diameters, double Lx, double Ly,
                bool walled, const std::optional<Doubles>& velocities,
                const std::optional<Integers>& roles, const std::optional<Integers>& ids,
                double epsilon, double damping, const std::string& engineName, double skin) {
    State s = stateFrom(positions, diameters, velocities, roles, ids, Lx, Ly, walled, 1.0);
    EngineOptions eo;
    eo.skin = skin;
    auto engine = makeEngine(engineName, eo);
    engine->prepare(s, Interaction{epsilon, damping});
    Result r;
    engine->evaluate(s, Request::all(), r);
    py::dict out;
    out["engine"] = engineName;
    out["fx"] = array(r.fx);
    out["fy"] = array(r.fy);
    out["energy"] = r.potentialEnergy;
    out["virial_all"] = tensor(r.virialAll);
    out["virial_bulk"] = tensor(r.virialBulk);
    out["top_force_x"] = r.topForceX, out["top_force_y"] = r.topForceY;
    out["bottom_force_x"] = r.bottomForceX, out["bottom_force_y"] = r.bottomForceY;
    out["max_pair_force"] = r.maxPairForce;
    out["contacts"] =
        py::array_t<int>(static_cast<py::ssize_t>(r.contacts.size()), r.contacts.data());
    out["contact_pairs"] = r.contactPairs;
    return out;
}

py::dict outcome(const CheckOutcome& o) {
    py::dict d;
    d["exit_code"] = o.exitCode;
    d["table"] = o.table;
    d["json"] = o.json.dump(1) + "\n"; // as the command writes --json
    d["junit"] = o.junit;
    d["error"] = o.error;
    return d;
}

py::dict checkFiles(const std::string& state, const std::string& scene,
                    const std::string& forcesFile, const std::string& values,
                    const std::vector<std::string>& valueMap, const std::vector<std::string>& roles,
                    bool rolesByY, double halfStepDt, const std::vector<std::string>& tolerances,
                    long referenceMax) {
    CheckCommand c;
    c.state = state, c.scene = scene, c.forces = forcesFile, c.values = values;
    c.valueMap = valueMap, c.roles = roles, c.rolesByY = rolesByY, c.halfStepDt = halfStepDt;
    c.tolerances = tolerances, c.referenceMaxDisks = referenceMax;
    return outcome(judgeCheck(c));
}

/// A check of frames given as dicts of arrays: each {positions, diameters, box (Lx, Ly),
/// walled, velocities (those the other code's damping saw), roles, ids, step, fx, fy, values}.
py::dict checkFrames(const py::list& frames, const std::string& scenePath,
                     const std::vector<std::string>& tolerances, long referenceMax,
                     double halfStepDt) {
    try {
        const Scene sc = sceneFrom(scenePath);
        std::vector<CheckFrame> in;
        std::size_t k = 0;
        for (const py::handle& h : frames) {
            const py::dict f = py::cast<py::dict>(h);
            const std::string at = "frames[" + std::to_string(k++) + "]";
            auto get = [&](const char* key) -> py::object {
                return f.contains(key) ? py::reinterpret_borrow<py::object>(f[key]) : py::none();
            };
            auto opt = [&](const char* key) -> std::optional<Doubles> {
                const py::object o2 = get(key);
                return o2.is_none() ? std::nullopt : std::optional<Doubles>(py::cast<Doubles>(o2));
            };
            auto optI = [&](const char* key) -> std::optional<Integers> {
                const py::object o2 = get(key);
                return o2.is_none() ? std::nullopt
                                    : std::optional<Integers>(py::cast<Integers>(o2));
            };
            if (get("positions").is_none() || get("diameters").is_none() || get("box").is_none())
                throw std::invalid_argument(at + ": needs positions, diameters and box");
            const auto box = py::cast<std::pair<double, double>>(get("box"));
            CheckFrame cf;
            try {
                cf.state = stateFrom(
                    py::cast<Doubles>(get("positions")), py::cast<Doubles>(get("diameters")),
                    opt("velocities"), optI("roles"), optI("ids"), box.first, box.second,
                    !get("walled").is_none() && py::cast<bool>(get("walled")), sc.mass);
                cf.step = get("step").is_none() ? 0 : py::cast<std::int64_t>(get("step"));
                cf.afterStep = cf.step != 0;
                const std::size_t n = cf.state.size();
                if (!get("fx").is_none() || !get("fy").is_none()) {
                    cf.fx = column(py::cast<Doubles>(get("fx")), n, 1, "fx");
                    cf.fy = column(py::cast<Doubles>(get("fy")), n, 1, "fy");
                }
                // What storage or printing moved the numbers (per disk or one for all).
                auto rounding = [&](const char* key, std::vector<double>& to) {
                    const py::object r = get(key);
                    if (r.is_none()) return;
                    const Doubles a = py::cast<Doubles>(r);
                    to = a.ndim() == 0 ? std::vector<double>(n, *a.data()) : column(a, n, 1, key);
                    for (double u : to)
                        if (!(u >= 0.0))
                            throw std::invalid_argument(std::string(key) + ": must be >= 0");
                };
                rounding("round_position", cf.roundPosition);
                rounding("round_velocity", cf.roundVelocity);
                rounding("round_force", cf.roundForce);
                rounding("round_diameter", cf.roundDiameter);
                if (!get("values").is_none())
                    for (const auto& [key, v] : py::cast<py::dict>(get("values"))) {
                        const std::string q = py::cast<std::string>(key);
                        if (quantityClass(q).empty() || q == "force")
                            throw std::invalid_argument("values: '" + q + "' is not a quantity");
                        cf.values[q] = py::cast<double>(v);
                    }
            } catch (const std::invalid_argument& e) {
                throw std::invalid_argument(at + ": " + e.what());
            }
            if (halfStepDt > 0.0) rebuildHalfStep(cf, halfStepDt, at);
            in.push_back(std::move(cf));
        }
        CheckSettings settings = checkSettings(sc, tolerances, referenceMax);
        settings.printed = {"frames", "", "", false};
        settings.roles = "as given";
        return outcome(judgedOutcome(
            runCheck(in, settings),
            {{"frames", in.size()}, {"scene", scenePath.empty() ? "<default scene>" : scenePath}}));
    } catch (const std::exception& e) {
        return outcome(badInputOutcome(e.what(), std::string("verdict: bad input (not judged): ") +
                                                     e.what() + "\n"));
    }
}

/// protocols/TestState.hpp's state as a frame dict (positions, diameters, velocities, roles,
/// ids, box, walled, step) with `power`: the verdict JSON of its own per-disk forces.
py::dict testState(const std::string& scenePath, double jitter, double speed, std::uint64_t seed,
                   int nearContact) {
    const Scene sc = sceneFrom(scenePath);
    const TestState t = discriminatingState(sc, {jitter, speed, seed, nearContact});
    const State& s = t.packing.state;
    const auto n = static_cast<py::ssize_t>(s.size());
    py::array_t<double> pos({n, py::ssize_t{2}}), vel({n, py::ssize_t{2}});
    py::array_t<std::int64_t> roles(n), ids(n);
    for (py::ssize_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        pos.mutable_at(i, 0) = s.x[k], pos.mutable_at(i, 1) = s.y[k];
        vel.mutable_at(i, 0) = s.vx[k], vel.mutable_at(i, 1) = s.vy[k];
        roles.mutable_at(i) = static_cast<std::int64_t>(s.role[k]);
        ids.mutable_at(i) = s.id[k];
    }
    py::dict d;
    d["positions"] = pos, d["velocities"] = vel, d["diameters"] = array(s.diameter);
    d["roles"] = roles, d["ids"] = ids;
    d["box"] = py::make_tuple(s.box.Lx, s.box.Ly);
    d["walled"] = !s.box.periodicY;
    d["step"] = 0;
    d["power"] = t.power.json().dump();
    return d;
}
/// The scene in `text` with every default filled in, as `granshear scene FILE` prints it.
std::string fullScene(const std::string& text, const std::string& source) {
    return checkedSceneText(parseScene(text, source));
}

/// planRun of the scene in `text`, from the packing file `packing` when given (else the packing
/// the scene prepares): what the run command checks and prints before any work.
py::dict plan(const std::string& text, const std::string& source,
              const std::optional<std::string>& packing) {
    const Scene sc = parseScene(text, source);
    std::optional<PackingFile> file;
    if (packing) file = loadDataFile(*packing);
    const RunPlan p = planRun(sc, file ? &file->state : nullptr);
    py::dict d;
    d["disks"] = p.disks, d["Lx"] = p.Lx, d["Ly"] = p.Ly, d["dt_bound"] = p.dtBound;
    d["unstable_dt"] = p.unstableDt, d["steps"] = p.steps, d["memory"] = p.memory;
    d["quench_seconds"] = p.quench, d["stepping_seconds"] = p.stepping;
    return d;
}

/// The LAMMPS atom types granshear writes for each role (MODEL.md §2b): {"bulk": [small, large],
/// ...}.
py::dict typeRoles() {
    py::dict d;
    for (const auto& [role, name] :
         {std::pair{Role::Bulk, "bulk"}, {Role::Bottom, "bottom"}, {Role::Top, "top"}})
        d[name] = py::make_tuple(standardType(role, false), standardType(role, true));
    return d;
}

/// Every output column and summary key (`granshear outputs`).
py::list outputs() {
    py::list l;
    for (const OutputField& f : outputSchema()) {
        py::dict d;
        d["file"] = f.file, d["name"] = f.name, d["unit"] = f.unit, d["meaning"] = f.meaning;
        l.append(d);
    }
    return l;
}
} // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "granshear's compiled core: the engines and check over numpy arrays";
    m.attr("version") = GRANSHEAR_VERSION;
    py::register_exception<std::invalid_argument>(m, "BadInput", PyExc_ValueError);
    m.def("forces", &forces, py::arg("positions"), py::arg("diameters"), py::arg("Lx"),
          py::arg("Ly"), py::arg("walled"), py::arg("velocities"), py::arg("roles"), py::arg("ids"),
          py::arg("epsilon"), py::arg("damping"), py::arg("engine"), py::arg("skin"));
    m.def("check_files", &checkFiles, py::arg("state"), py::arg("scene"), py::arg("forces"),
          py::arg("values"), py::arg("value_map"), py::arg("roles"), py::arg("roles_by_y"),
          py::arg("half_step_dt"), py::arg("tolerances"), py::arg("reference_max"));
    m.def(
        "check_output_path",
        [](const std::string& path, const std::vector<std::string>& inputs) {
            checkOutputPath(path, inputs);
        },
        py::arg("path"), py::arg("inputs"),
        "Refuses (ValueError) an output naming an input, a directory, a device or a symlink");
    m.def("write_output", &writeOutput, py::arg("path"), py::arg("contents"),
          "Writes a whole file as the command does: a temporary, fsync, rename ('-': stdout)");
    m.def("test_state", &testState, py::arg("scene"), py::arg("jitter"), py::arg("speed"),
          py::arg("seed"), py::arg("near_contact"));
    m.def("check_frames", &checkFrames, py::arg("frames"), py::arg("scene"), py::arg("tolerances"),
          py::arg("reference_max"), py::arg("half_step_dt"));
    m.def("full_scene", &fullScene, py::arg("text"), py::arg("source"),
          "The scene with every default filled in (TOML), or BadInput naming the key");
    m.def("scene_schema", &sceneSchemaJson, "`granshear scene --schema` (JSON text)");
    m.def("plan", &plan, py::arg("text"), py::arg("source"), py::arg("packing"),
          "The run plan: disks, box, dt bound, steps, estimates; BadInput as `run` refuses");
    m.def("type_roles", &typeRoles, "LAMMPS types granshear writes per role");
    m.def("outputs", &outputs, "`granshear outputs`: every column and summary key");
}
