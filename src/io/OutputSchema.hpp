#pragma once
/// \file OutputSchema.hpp
/// Every column of a run's streamed and tabular outputs, and every key of summary.json, with
/// its unit and meaning — declared once here. The writers take their headers from it,
/// `granshear outputs` prints it as JSON, and the output tables of src/scene/README.md are
/// generated from that (a ctest holds the document to it).

#include <string>
#include <vector>

namespace granshear {

struct OutputField {
    const char* file; ///< "timeseries.csv", "profiles.csv", "dump.lammpstrj", "summary.json"
    const char* name; ///< column, or summary key path ("means.sigma")
    const char* unit; ///< in MODEL.md §1's units (σ, ε, m, τ); "—" for pure numbers and labels
    const char* meaning;
};

const std::vector<OutputField>& outputSchema();

/// The comma-separated header line of a CSV file's columns, in declaration order, with "\n".
std::string csvHeader(const std::string& file);
/// The space-separated column names of a file, in declaration order.
std::string columnNames(const std::string& file);

} // namespace granshear
