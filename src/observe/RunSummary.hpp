#pragma once
/// \file RunSummary.hpp
/// What summary.json says of a run's averages: each mean with its block-averaged error and
/// sample count (absent, never 0 ± 0, without samples), and MODEL.md §5's momentum balance — in
/// steady shear the top and bottom wall stresses agree with each other and with the bulk Σ.

#include "observe/BlockAverage.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace granshear {

/// {"mean", "error", "samples"}; mean and error are null when there are no samples.
nlohmann::json meanJson(const MeanError& m);

/// The balance within two combined standard errors: {"steady", "walls_differ_by",
/// "walls_allowed", "bulk_minus_walls", "bulk_allowed", "verdict"}; null with fewer than 2
/// samples of the wall stresses.
nlohmann::json momentumBalance(const MeanError& sigma, const MeanError& top,
                               const MeanError& bottom);

/// summary.json's text (indented, ending in a newline), once every key path of `summary` is held
/// to io/OutputSchema's summary.json entries: a key path it does not declare, or a declared one
/// the summary lacks (outside a section that is null), is a std::logic_error naming it.
std::string summaryText(const nlohmann::json& summary);

} // namespace granshear
