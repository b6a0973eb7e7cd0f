#pragma once
/// \file RunSampler.hpp
/// What a shear run measures at each sample (MODEL.md §4): the stresses of the current state, a row
/// of timeseries.csv (streamed to disk), and — from strain average_from on — the running means
/// of Σ, σ_yx, the pressure and both wall stresses, and the stress profiles. Nothing in it
/// grows with the run.

#include "io/StreamedFile.hpp"
#include "observe/BlockAverage.hpp"
#include "observe/Stress.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace granshear {

struct SeriesColumn; ///< where one timeseries.csv column comes from (RunSampler.cpp)

class RunSampler {
public:
    /// Samples enter the means and profiles once direction·strain >= averageFrom: direction is
    /// −1 under a negative applied stress (its strain runs negative), else +1.
    RunSampler(double Ly, double binWidth, double averageFrom, double direction);

    const StressBins& bins() const { return bins_; }
    /// timeseries.csv: created with its header, or reopened and cut to its checkpoint length.
    void create(const std::string& path);
    /// (`checksum`: the XXH3-64 of those bytes the checkpoint recorded, StreamedFile::resumeAt.)
    void resumeAt(const std::string& path, std::uint64_t bytes, std::uint64_t checksum);

    /// `r` must come from an evaluation of `s` with the energy, the bulk virial, the contact count
    /// and the disk virials (a shear run's sample);
    /// `means` is bulkBinMeans(s, bins()), which record() takes too.
    StressSample measure(const State& s, const Result& r, const BinMeans& means) const {
        return measureStress(s, r, means);
    }
    /// Where the run is when sampled.
    struct Moment {
        long step;
        double time, strain, topX, topVx;
    };
    /// Appends the row of `m` and, in the averaging window, adds it to the means and profiles.
    void record(const StressSample& m, const Moment& at, const State& s, const Result& r,
                const BinMeans& means);
    /// Writes out and fsyncs timeseries.csv; returns its length.
    std::uint64_t sync() { return series_.sync(); }
    /// XXH3-64 of timeseries.csv's bytes as of the last sync().
    std::uint64_t checksum() const { return series_.checksum(); }

    /// summary.json's "means" (each with error and samples; absent without samples).
    nlohmann::json means() const;
    MeanError sigma() const { return sigma_.result(); }
    MeanError topWall() const { return top_.result(); }
    MeanError bottomWall() const { return bottom_.result(); }
    std::string profilesCsv() const { return profiles_.csv(); }

    /// The means and profiles, for the run's checkpoint (see Checkpoint.hpp's archives).
    template <class Archive>
    void visit(Archive& a) {
        for (auto [name, acc] : {std::pair{"mean.sigma", &sigma_},
                                 {"mean.sigmaYX", &sigmaYX_},
                                 {"mean.pressure", &pressure_},
                                 {"mean.top", &top_},
                                 {"mean.bottom", &bottom_}})
            a.custom(
                name, [acc = acc] { return acc->save(); },
                [acc = acc](const std::vector<double>& v) { acc->restore(v); });
        a.custom(
            "profiles", [this] { return profiles_.save(); },
            [this](const std::vector<double>& v) { profiles_.restore(v); });
    }

private:
    StressBins bins_;
    double averageFrom_, direction_;
    StreamedFile series_;
    BlockAccumulator sigma_, sigmaYX_, pressure_, top_, bottom_;
    ProfileAccumulator profiles_;
    std::vector<const SeriesColumn*> row_; ///< timeseries.csv's columns, schema order
};

} // namespace granshear
