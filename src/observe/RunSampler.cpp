#include "observe/RunSampler.hpp"

#include "io/OutputSchema.hpp"
#include "observe/RunSummary.hpp"

#include <cstdio>

namespace granshear {

RunSampler::RunSampler(double Ly, double binWidth, double averageFrom, double direction)
    : bins_(Ly, binWidth), averageFrom_(averageFrom), direction_(direction), profiles_(bins_) {}

void RunSampler::create(const std::string& path) {
    series_.create(path);
    series_.append(csvHeader("timeseries.csv"));
}

void RunSampler::resumeAt(const std::string& path, std::uint64_t bytes, std::uint64_t checksum) {
    series_.resumeAt(path, bytes, checksum);
}

void RunSampler::record(const StressSample& m, const Moment& at, const State& s, const Result& r) {
    char row[512]; // the columns of OutputSchema's timeseries.csv, in its order
    std::snprintf(row, sizeof row,
                  "%ld,%.10g,%.10g,%.12g,%.10g,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%ld\n",
                  at.step, at.time, at.strain, at.topX, at.topVx, m.sigma, m.sigmaYX, m.pressure,
                  m.topWall, m.bottomWall, m.kinetic, m.potential, m.contacts);
    series_.append(row);
    if (direction_ * at.strain < averageFrom_) return;
    sigma_.add(m.sigma);
    sigmaYX_.add(m.sigmaYX);
    pressure_.add(m.pressure);
    top_.add(m.topWall);
    bottom_.add(m.bottomWall);
    profiles_.add(s, r);
}

nlohmann::json RunSampler::means() const {
    return {{"sigma", meanJson(sigma_.result())},
            {"sigma_yx", meanJson(sigmaYX_.result())},
            {"pressure", meanJson(pressure_.result())},
            {"top_wall_stress", meanJson(top_.result())},
            {"bottom_wall_stress", meanJson(bottom_.result())}};
}

} // namespace granshear
