#pragma once
/// \file FasterOfTwo.hpp
/// Chooses, by timing, the faster of two ways of doing the same work: the cell engine's two pair
/// loops, which give the same bits (CellEngine.hpp, PairTest). Which one runs changes the time a
/// call takes and nothing else, so the choice may follow the clock and still leave every run
/// reproducible.
///
/// In cycles of 2·trial + keep calls (the first is shorter, see place()): `trial` calls of the
/// first way, `trial` of the second, then `keep` of whichever took less over the second half of
/// its trial, its slowest call left out (the first half warms the caches and the branch
/// predictor for the way that has not run lately). Without its slowest call, so that one call an
/// interrupt slowed does not decide (on the default scene a whole sum kept the slower loop for
/// about one cycle in ten); a sum, not the fastest call, so that a way that is faster by a little
/// at every call is the one kept. The cycles repeat, as the system, and with it which way is
/// faster, changes during a run.

#include <algorithm>
#include <array>

namespace granshear::cells {

class FasterOfTwo {
public:
    /// The engine's: trials of 8 calls each way, the first of 4 (see place()).
    FasterOfTwo() : FasterOfTwo(8, 1000, 4) {}
    FasterOfTwo(long trial, long keep) : FasterOfTwo(trial, keep, trial) {}
    FasterOfTwo(long trial, long keep, long firstTrial)
        : trial_(trial), keep_(keep), firstTrial_(firstTrial) {}

    /// The way to run now: 0 or 1.
    int which() const {
        const auto [p, trial] = place();
        return p < trial ? 0 : p < 2 * trial ? 1 : chosen_;
    }
    /// The call which() named took `seconds`.
    void took(double seconds) {
        const auto [p, trial] = place();
        if (p < 2 * trial && p % trial >= trial / 2) {
            Timed& t = timed_[static_cast<std::size_t>(p / trial)];
            t.sum += seconds;
            t.slowest = std::max(t.slowest, seconds);
            ++t.calls;
        }
        if (p == 2 * trial - 1) {
            const double a = timed_[0].judged(), b = timed_[1].judged();
            chosen_ = b < a ? 1 : 0;
            if (call_ == p && !(std::max(a, b) > 1.1 * std::min(a, b))) firstKeep_ = 2 * trial_;
            timed_ = {};
        }
        ++call_;
    }
    /// The way the last trial chose (0 before any trial has ended).
    int chosen() const { return chosen_; }

private:
    /// Where the current call is in its cycle, and that cycle's trial length. The first cycle's
    /// trial is `firstTrial` calls each way: a short run pays less for the slower way (200 steps
    /// of 65,536 sheared disks: 4 calls fewer of the branching loop, 0.5 ms each more than the
    /// weighed one, and 4 fewer of the branching sample, 0.25 ms more: 1% of the run). A first
    /// trial that was a close call (the two within 10%) keeps its choice for 2·trial calls only,
    /// and a whole trial follows: at the start of a run the loops may time alike and part soon
    /// after (at 65,536 and 262,144 cold disks they took 0.93 and 3.7 ms alike at first, and a
    /// dozen steps on the branching one 25% longer than the weighed).
    struct Place {
        long p, trial;
    };
    Place place() const {
        const long first = 2 * firstTrial_ + firstKeep_;
        return call_ < first ? Place{call_, firstTrial_}
                             : Place{(call_ - first) % (2 * trial_ + keep_), trial_};
    }

    long trial_, keep_, firstTrial_;
    long firstKeep_ = keep_; ///< the first cycle's keep
    long call_ = 0;
    /// A way's timed calls of the trial: judged by their sum without the slowest (if there is
    /// another).
    struct Timed {
        double sum = 0.0, slowest = 0.0;
        long calls = 0;
        double judged() const { return calls > 1 ? sum - slowest : sum; }
    };
    std::array<Timed, 2> timed_{};
    int chosen_ = 0;
};

} // namespace granshear::cells
