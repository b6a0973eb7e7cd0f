#include "observe/RunSummary.hpp"

#include "io/OutputSchema.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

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

namespace {

bool startsWith(const std::string& s, const std::string& prefix) {
    return s.size() > prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

/// The key paths of `j` at `path`: an object is descended into where the schema declares keys
/// inside it ("scene" is one key: the scene schema declares its keys); anything else is a leaf.
void keyPaths(const nlohmann::json& j, const std::string& path,
              const std::vector<std::string>& declared, std::vector<std::string>& out) {
    const bool section =
        path.empty() || std::any_of(declared.begin(), declared.end(), [&](const std::string& d) {
            return startsWith(d, path + ".");
        });
    if (!j.is_object() || !section) {
        out.push_back(path);
        return;
    }
    for (const auto& [key, value] : j.items())
        keyPaths(value, path.empty() ? key : path + "." + key, declared, out);
}

} // namespace

std::string summaryText(const nlohmann::json& summary) {
    std::vector<std::string> declared, have;
    for (const OutputField& f : outputSchema())
        if (std::string(f.file) == "summary.json") declared.emplace_back(f.name);
    keyPaths(summary, "", declared, have);
    for (const std::string& h : have)
        if (std::find(declared.begin(), declared.end(), h) == declared.end())
            throw std::logic_error("summary.json key '" + h + "' is not declared in OutputSchema");
    for (const std::string& d : declared) {
        // Present itself, as a section with keys, or inside a section that is null.
        const bool present = std::any_of(have.begin(), have.end(), [&](const std::string& h) {
            return h == d || startsWith(h, d + ".") || startsWith(d, h + ".");
        });
        if (!present)
            throw std::logic_error("summary.json lacks '" + d + "', which OutputSchema declares");
    }
    return summary.dump(2) + "\n";
}

} // namespace granshear
