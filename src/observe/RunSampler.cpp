#include "observe/RunSampler.hpp"

#include "io/OutputSchema.hpp"
#include "observe/RunSummary.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace granshear {

using Moment = RunSampler::Moment;

/// Where a timeseries.csv column's value comes from, and how it is printed (integers as %.0f of
/// a double: exact below 2^53). The row takes its columns in OutputSchema's order.
struct SeriesColumn {
    const char* name;
    const char* format;
    double (*value)(const StressSample&, const Moment&);
};

namespace {

const SeriesColumn kSeriesColumns[] = {
    {"step", "%.0f", [](const StressSample&, const Moment& t) { return double(t.step); }},
    {"time", "%.10g", [](const StressSample&, const Moment& t) { return t.time; }},
    {"strain", "%.10g", [](const StressSample&, const Moment& t) { return t.strain; }},
    {"top_x", "%.12g", [](const StressSample&, const Moment& t) { return t.topX; }},
    {"top_vx", "%.10g", [](const StressSample&, const Moment& t) { return t.topVx; }},
    {"sigma", "%.10e", [](const StressSample& m, const Moment&) { return m.sigma; }},
    {"sigma_yx", "%.10e", [](const StressSample& m, const Moment&) { return m.sigmaYX; }},
    {"pressure", "%.10e", [](const StressSample& m, const Moment&) { return m.pressure; }},
    {"top_wall_stress", "%.10e", [](const StressSample& m, const Moment&) { return m.topWall; }},
    {"bottom_wall_stress", "%.10e",
     [](const StressSample& m, const Moment&) { return m.bottomWall; }},
    {"kinetic", "%.10e", [](const StressSample& m, const Moment&) { return m.kinetic; }},
    {"potential", "%.10e", [](const StressSample& m, const Moment&) { return m.potential; }},
    {"contacts", "%.0f", [](const StressSample& m, const Moment&) { return double(m.contacts); }},
};

/// The columns of timeseries.csv in OutputSchema's order: a schema column with no value here, or
/// a value the schema does not declare, is a std::logic_error.
std::vector<const SeriesColumn*> seriesRow() {
    std::vector<const SeriesColumn*> row;
    for (const OutputField& f : outputSchema()) {
        if (std::string(f.file) != "timeseries.csv") continue;
        const auto* c =
            std::find_if(std::begin(kSeriesColumns), std::end(kSeriesColumns),
                         [&](const SeriesColumn& k) { return k.name == std::string(f.name); });
        if (c == std::end(kSeriesColumns))
            throw std::logic_error(std::string("timeseries.csv column ") + f.name +
                                   " has no value in RunSampler");
        row.push_back(c);
    }
    if (row.size() != std::size(kSeriesColumns))
        throw std::logic_error("RunSampler writes a timeseries.csv column OutputSchema lacks");
    return row;
}

} // namespace

RunSampler::RunSampler(double Ly, double binWidth, double averageFrom, double direction)
    : bins_(Ly, binWidth), averageFrom_(averageFrom), direction_(direction), profiles_(bins_),
      row_(seriesRow()) {}

void RunSampler::create(const std::string& path) {
    series_.create(path);
    series_.append(csvHeader("timeseries.csv"));
}

void RunSampler::resumeAt(const std::string& path, std::uint64_t bytes, std::uint64_t checksum) {
    series_.resumeAt(path, bytes, checksum);
}

void RunSampler::record(const StressSample& m, const Moment& at, const State& s, const Result& r,
                        const BinMeans& means) {
    std::string row;
    char cell[64];
    for (const SeriesColumn* c : row_) {
        std::snprintf(cell, sizeof cell, c->format, c->value(m, at));
        if (!row.empty()) row.push_back(',');
        row += cell;
    }
    row.push_back('\n');
    series_.append(row);
    if (direction_ * at.strain < averageFrom_) return;
    sigma_.add(m.sigma);
    sigmaYX_.add(m.sigmaYX);
    pressure_.add(m.pressure);
    top_.add(m.topWall);
    bottom_.add(m.bottomWall);
    profiles_.add(s, r, means);
}

nlohmann::json RunSampler::means() const {
    return {{"sigma", meanJson(sigma_.result())},
            {"sigma_yx", meanJson(sigmaYX_.result())},
            {"pressure", meanJson(pressure_.result())},
            {"top_wall_stress", meanJson(top_.result())},
            {"bottom_wall_stress", meanJson(bottom_.result())}};
}

} // namespace granshear
