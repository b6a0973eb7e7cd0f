#include "observe/BlockAverage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granshear {

void BlockAccumulator::add(double value) {
    if (n_ == 0) shift_ = value;
    ++n_;
    total_ += value;
    addAt(0, value);
}

void BlockAccumulator::addAt(std::size_t level, double value) {
    if (levels_.size() <= level) levels_.resize(level + 1);
    Level& l = levels_[level];
    const double d = value - shift_;
    l.count += 1.0;
    l.sum += d;
    l.sumSquares += d * d;
    if (!l.pending) {
        l.pending = true;
        l.waiting = value;
        return;
    }
    l.pending = false;
    addAt(level + 1, 0.5 * (l.waiting + value));
}

MeanError BlockAccumulator::result() const {
    MeanError out;
    out.samples = n_;
    if (n_ == 0) return out;
    out.mean = total_ / static_cast<double>(n_);
    const double dm = out.mean - shift_;
    auto varianceOfMean = [&](const Level& l) {
        const double ss = std::max(0.0, l.sumSquares - 2.0 * dm * l.sum + l.count * dm * dm);
        return ss / (l.count - 1.0) / l.count;
    };
    for (const Level& l : levels_)
        if (l.count >= 8) out.error = std::max(out.error, std::sqrt(varianceOfMean(l)));
    if (n_ >= 2 && n_ < 8) out.error = std::sqrt(varianceOfMean(levels_[0])); // too short to block
    return out;
}

std::vector<double> BlockAccumulator::save() const {
    std::vector<double> v{static_cast<double>(n_), total_, shift_};
    for (const Level& l : levels_)
        v.insert(v.end(), {l.count, l.sum, l.sumSquares, l.pending ? 1.0 : 0.0, l.waiting});
    return v;
}

void BlockAccumulator::restore(const std::vector<double>& v) {
    // The count is a whole number a long holds exactly (a double beyond 2^53 is no count).
    if (v.size() < 3 || (v.size() - 3) % 5 != 0 ||
        !(v[0] >= 0 && v[0] <= 0x1p53 && v[0] == std::floor(v[0])))
        throw std::invalid_argument("not a saved block accumulator");
    n_ = static_cast<long>(v[0]);
    total_ = v[1];
    shift_ = v[2];
    levels_.clear();
    for (std::size_t k = 3; k < v.size(); k += 5)
        levels_.push_back({v[k], v[k + 1], v[k + 2], v[k + 3] != 0.0, v[k + 4]});
    // Every value enters level 0 (add()): its count is n. A count of 3 with no levels made
    // result() read levels_[0] of an empty vector.
    if (n_ > 0 && (levels_.empty() || levels_[0].count != v[0]))
        throw std::invalid_argument("not a saved block accumulator (level 0 does not count its " +
                                    std::to_string(n_) + " values)");
}

MeanError blockAverage(const std::vector<double>& series) {
    BlockAccumulator a;
    for (double v : series) a.add(v);
    return a.result();
}

} // namespace granshear
