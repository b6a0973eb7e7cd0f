#include "protocols/StopCriterion.hpp"

#include "io/TextFields.hpp"

#include <cmath>
#include <stdexcept>

namespace granshear {

std::string StopCriterion::judge(double time, double strain) {
    // A time that is no time dates nothing: undecided, and not kept as a reference.
    if (!std::isfinite(time)) return "";
    samples_.emplace_back(time, strain);
    if (std::abs(strain) >= flowStrain_) return "flowing";
    // Keep one sample at or before time − window (the reference) and every later one.
    const double cut = time - window_;
    while (samples_.size() > 2 && samples_[1].first <= cut) samples_.pop_front();
    if (samples_.front().first > cut) return "";
    return std::abs(strain - samples_.front().second) < stopStrain_ ? "stopped" : "";
}

std::vector<double> StopCriterion::save() const {
    std::vector<double> v;
    for (const auto& [t, g] : samples_) v.insert(v.end(), {t, g});
    return v;
}

void StopCriterion::restore(const std::vector<double>& v) {
    if (v.size() % 2 != 0) throw std::invalid_argument("stop criterion: odd number of values");
    // Saved samples are finite times in order (judge keeps no other), with a strain each.
    for (std::size_t k = 0; k < v.size(); k += 2)
        if (!std::isfinite(v[k]) || (k > 0 && v[k] < v[k - 2]))
            // shortestReal: std::to_string printed a time of -1e308 as 310 characters.
            throw std::invalid_argument("stop criterion: saved time " + shortestReal(v[k]) +
                                        " is not a finite time after the one before");
    samples_.clear();
    for (std::size_t k = 0; k < v.size(); k += 2) samples_.emplace_back(v[k], v[k + 1]);
}

} // namespace granshear
