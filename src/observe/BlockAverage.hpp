#pragma once
/// \file BlockAverage.hpp
/// Mean and standard error of a correlated time series by block averaging
/// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)): the series is halved into blocks
/// repeatedly and the error taken as the largest estimate while at least 8 blocks remain.
///
/// Accumulated as the samples arrive, in memory that grows with log₂ of their number: level ℓ
/// holds the running sums of its blocks (pairs of level ℓ − 1 blocks, averaged as they
/// complete; a trailing odd block waits, as the batch algorithm drops it), shifted by the first
/// sample so that Σ(v − mean)² = Σd² − 2 d̄ Σd + n d̄² loses no digits to cancellation.

#include <vector>

namespace granshear {

struct MeanError {
    double mean = 0.0;
    double error = 0.0; ///< standard error of the mean (0 with fewer than 2 samples)
    long samples = 0;
};

class BlockAccumulator {
public:
    void add(double value);
    MeanError result() const;
    long samples() const { return n_; }
    /// Its whole state as numbers (exact), for checkpoints; restore() takes them back.
    std::vector<double> save() const;
    /// Throws std::invalid_argument when the numbers are not a saved accumulator.
    void restore(const std::vector<double>& saved);

private:
    struct Level {
        double count = 0, sum = 0, sumSquares = 0; ///< of blocks, shifted by the first sample
        bool pending = false;
        double waiting = 0; ///< a block waiting for its partner (unshifted)
    };
    void addAt(std::size_t level, double value);
    long n_ = 0;
    double total_ = 0.0, shift_ = 0.0;
    std::vector<Level> levels_;
};

/// The accumulator over a whole series.
MeanError blockAverage(const std::vector<double>& series);

} // namespace granshear
