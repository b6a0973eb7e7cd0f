#include "observe/RunSampler.hpp"

#include "io/OutputSchema.hpp"
#include "observe/RunSummary.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace granshear {

using Moment = RunSampler::Moment;

/// Where a timeseries.csv column's value comes from, and how it is printed: std::to_chars with a
/// precision, which prints as printf does with that format ("%.10e": scientific, 10; integers as
/// "%.0f" of a double: exact below 2^53), without parsing a format at every sample. The row takes
/// its columns in OutputSchema's order.
struct SeriesColumn {
    struct Print {
        std::chars_format format;
        int precision;
    };
    const char* name;
    Print print;
    double (*value)(const StressSample&, const Moment&);
};

namespace {

constexpr SeriesColumn::Print kWhole{std::chars_format::fixed, 0}, // "%.0f"
    kTen{std::chars_format::general, 10},                          // "%.10g"
    kTwelve{std::chars_format::general, 12},                       // "%.12g"
    kTenE{std::chars_format::scientific, 10};                      // "%.10e"

const SeriesColumn kSeriesColumns[] = {
    {"step", kWhole, [](const StressSample&, const Moment& t) { return double(t.step); }},
    {"time", kTen, [](const StressSample&, const Moment& t) { return t.time; }},
    {"strain", kTen, [](const StressSample&, const Moment& t) { return t.strain; }},
    {"top_x", kTwelve, [](const StressSample&, const Moment& t) { return t.topX; }},
    {"top_vx", kTen, [](const StressSample&, const Moment& t) { return t.topVx; }},
    {"sigma", kTenE, [](const StressSample& m, const Moment&) { return m.sigma; }},
    {"sigma_yx", kTenE, [](const StressSample& m, const Moment&) { return m.sigmaYX; }},
    {"pressure", kTenE, [](const StressSample& m, const Moment&) { return m.pressure; }},
    {"top_wall_stress", kTenE, [](const StressSample& m, const Moment&) { return m.topWall; }},
    {"bottom_wall_stress", kTenE,
     [](const StressSample& m, const Moment&) { return m.bottomWall; }},
    {"kinetic", kTenE, [](const StressSample& m, const Moment&) { return m.kinetic; }},
    {"potential", kTenE, [](const StressSample& m, const Moment&) { return m.potential; }},
    {"contacts", kWhole, [](const StressSample& m, const Moment&) { return double(m.contacts); }},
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
        const auto printed = std::to_chars(cell, cell + sizeof cell, c->value(m, at),
                                           c->print.format, c->print.precision);
        if (!row.empty()) row.push_back(',');
        row.append(cell, printed.ptr);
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
