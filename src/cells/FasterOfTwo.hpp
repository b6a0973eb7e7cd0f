#pragma once
/// \file FasterOfTwo.hpp
/// Chooses, by timing, the faster of two ways of doing the same work: the cell engine's two pair
/// loops, which give the same bits (CellEngine.hpp, PairTest). Which one runs changes the time a
/// call takes and nothing else, so the choice may follow the clock and still leave every run
/// reproducible.
///
/// In cycles of 2·trial + keep calls: `trial` calls of the first way, `trial` of the second, then
/// `keep` of whichever way's fastest call in the second half of its trial was the faster (the
/// first half warms the caches and the branch predictor for the way that has not run lately; the
/// fastest call, not the sum, so that one call an interrupt slowed does not decide: on the default
/// scene a sum kept the slower loop for about one cycle in ten). The cycles repeat, as the
/// system, and with it which way is faster, changes during a run.

#include <algorithm>
#include <array>

namespace granshear::cells {

class FasterOfTwo {
public:
    explicit FasterOfTwo(long trial = 8, long keep = 1000) : trial_(trial), keep_(keep) {}

    /// The way to run now: 0 or 1.
    int which() const {
        const long p = call_ % (2 * trial_ + keep_);
        return p < trial_ ? 0 : p < 2 * trial_ ? 1 : chosen_;
    }
    /// The call which() named took `seconds`.
    void took(double seconds) {
        const long p = call_ % (2 * trial_ + keep_);
        if (p < 2 * trial_ && p % trial_ >= trial_ / 2)
            timed_[p / trial_] = std::min(timed_[p / trial_], seconds);
        if (p == 2 * trial_ - 1) {
            chosen_ = timed_[1] < timed_[0] ? 1 : 0;
            timed_ = {kNever, kNever};
        }
        ++call_;
    }
    /// The way the last trial chose (0 before any trial has ended).
    int chosen() const { return chosen_; }

private:
    long trial_, keep_;
    long call_ = 0;
    static constexpr double kNever = 1e300;
    std::array<double, 2> timed_{kNever, kNever};
    int chosen_ = 0;
};

} // namespace granshear::cells
