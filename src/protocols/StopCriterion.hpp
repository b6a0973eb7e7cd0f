#pragma once
/// \file StopCriterion.hpp
/// MODEL.md §5's stop criterion of constant-force runs, judged at every sample: the run has
/// *stopped* when its strain advanced less than stopStrain since the latest sample at least
/// stopWindow earlier; it *flows* once |strain| reaches flowStrain; otherwise it is undecided.
/// Only the samples of the last window are kept, so memory does not grow with the run.

#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace granshear {

class StopCriterion {
public:
    StopCriterion(double stopWindow, double stopStrain, double flowStrain)
        : window_(stopWindow), stopStrain_(stopStrain), flowStrain_(flowStrain) {}
    /// Adds the sample (time in τ, strain) and returns "stopped", "flowing" or "" (undecided).
    std::string judge(double time, double strain);
    double lastTime() const { return samples_.empty() ? 0.0 : samples_.back().first; }
    double lastStrain() const { return samples_.empty() ? 0.0 : samples_.back().second; }
    /// The kept samples as (time, strain) pairs flattened, for checkpoints.
    std::vector<double> save() const;
    void restore(const std::vector<double>& saved);

private:
    double window_, stopStrain_, flowStrain_;
    std::deque<std::pair<double, double>> samples_;
};

} // namespace granshear
