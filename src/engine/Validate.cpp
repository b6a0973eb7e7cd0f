#include "engine/Engine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace granshear {

namespace {
[[noreturn]] void fail(const std::string& engine, const std::string& what) {
    throw std::invalid_argument("engine '" + engine + "': " + what);
}
std::string num(double v) {
    std::ostringstream o;
    o.precision(10);
    o << v;
    return o.str();
}
} // namespace

void validateForEngine(const State& s, const Interaction& in, double minPeriod,
                       const std::string& engine) {
    const std::size_t n = s.size();
    if (s.y.size() != n || s.vx.size() != n || s.vy.size() != n || s.diameter.size() != n ||
        s.mass.size() != n || s.role.size() != n || s.imageX.size() != n || s.imageY.size() != n ||
        s.id.size() != n)
        fail(engine, "state arrays x, y, imageX, imageY, vx, vy, diameter, mass, role, id must "
                     "all have length N");
    if (!(std::isfinite(in.epsilon) && in.epsilon > 0.0))
        fail(engine, "interaction.epsilon = " + num(in.epsilon) + " must be finite and > 0");
    if (!(std::isfinite(in.damping) && in.damping >= 0.0))
        fail(engine, "interaction.damping = " + num(in.damping) + " must be finite and >= 0");
    for (std::size_t i = 0; i < n; ++i) {
        if (!(std::isfinite(s.diameter[i]) && s.diameter[i] > 0.0))
            fail(engine, "diameter of disk " + std::to_string(i) + " = " + num(s.diameter[i]) +
                             " must be finite and > 0");
        if (!(std::isfinite(s.mass[i]) && s.mass[i] > 0.0))
            fail(engine, "mass of disk " + std::to_string(i) + " = " + num(s.mass[i]) +
                             " must be finite and > 0");
    }
    if (s.box.periodicY)
        for (std::size_t i = 0; i < n; ++i)
            if (s.role[i] != Role::Bulk)
                fail(engine, "disk " + std::to_string(i) +
                                 " is a boundary disk, but boundary disks need a walled box "
                                 "(box.periodicY = false)");
    const auto checkLength = [&](const char* field, double L, bool periodic) {
        if (!(std::isfinite(L) && L > 0.0))
            fail(engine, std::string("box.") + field + " = " + num(L) + " must be finite and > 0");
        if (periodic && L < minPeriod) {
            // The disk that sets the bound, by its id: a file's one huge disk is the cause.
            const auto widest = std::max_element(s.diameter.begin(), s.diameter.end());
            const std::string disk =
                widest == s.diameter.end()
                    ? ""
                    : "; the widest disk is atom id " +
                          std::to_string(
                              s.id[static_cast<std::size_t>(widest - s.diameter.begin())]) +
                          ", diameter " + num(*widest);
            fail(engine,
                 std::string("box.") + field + " = " + num(L) +
                     " is too small: periodic lengths must be >= " +
                     // A diameter near DBL_MAX makes the bound overflow: no "inf" bound.
                     (std::isfinite(minPeriod) ? num(minPeriod) : "a length beyond any double") +
                     " (2 x (largest sigma_ij + skin)) for a unique minimum image" + disk);
        }
    };
    checkLength("Lx", s.box.Lx, true);
    checkLength("Ly", s.box.Ly, s.box.periodicY);
}

} // namespace granshear
