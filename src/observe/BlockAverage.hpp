#pragma once
/// \file BlockAverage.hpp
/// Mean and standard error of a correlated time series by block averaging
/// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)): the series is halved into blocks
/// repeatedly and the error taken as the largest estimate while at least 8 blocks remain.

#include <vector>

namespace granshear {

struct MeanError {
    double mean = 0.0;
    double error = 0.0; ///< standard error of the mean (0 with fewer than 2 samples)
    long samples = 0;
};

MeanError blockAverage(const std::vector<double>& series);

} // namespace granshear
