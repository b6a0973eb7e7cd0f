#include "observe/RunSummary.hpp"

#include <cmath>

namespace granshear {

nlohmann::json meanJson(const MeanError& m) {
    if (m.samples == 0) return {{"mean", nullptr}, {"error", nullptr}, {"samples", 0}};
    return {{"mean", m.mean}, {"error", m.error}, {"samples", m.samples}};
}

nlohmann::json momentumBalance(const MeanError& sigma, const MeanError& top,
                               const MeanError& bottom) {
    if (top.samples < 2 || bottom.samples < 2) return nullptr; // no error to judge either by
    const double walls = 2.0 * std::hypot(top.error, bottom.error);
    const double bulk = 2.0 * std::hypot(sigma.error, 0.5 * std::hypot(top.error, bottom.error));
    const bool wallsAgree = std::abs(top.mean - bottom.mean) <= walls;
    const bool bulkAgrees = std::abs(sigma.mean - 0.5 * (top.mean + bottom.mean)) <= bulk;
    return {{"steady", wallsAgree && bulkAgrees},
            {"walls_differ_by", top.mean - bottom.mean},
            {"walls_allowed", walls},
            {"bulk_minus_walls", sigma.mean - 0.5 * (top.mean + bottom.mean)},
            {"bulk_allowed", bulk},
            {"verdict", wallsAgree && bulkAgrees
                            ? "steady: wall stresses agree with each other and the bulk"
                            : "NOT steady: wall stresses disagree beyond two standard errors"}};
}

} // namespace granshear
