#include "protocols/SummaryWriter.hpp"

#include "core/Threads.hpp"
#include "core/Version.hpp"
#include "io/AtomicFile.hpp"
#include "observe/RunSummary.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <sstream>

namespace granshear {

std::string writeSummary(const std::string& path, const SummaryInputs& in) {
    const Scene& sc = in.scene;
    const MeanError sigma = in.sampler.sigma();
    const nlohmann::json balance =
        in.walled && sc.shear.mode != ShearSpec::Mode::None
            ? momentumBalance(sigma, in.sampler.topWall(), in.sampler.bottomWall())
            : nlohmann::json();
    const std::string verdict = !in.outcome.empty()   ? in.outcome
                                : balance.is_object() ? balance["verdict"].get<std::string>()
                                : sigma.samples == 0  ? "no samples in the averaging window"
                                                      : "";
    const nlohmann::json packing = nlohmann::json::parse(in.record.packingJson);
    std::ostringstream sceneJson;
    sceneJson << toml::json_formatter{toml::parse(sceneToToml(sc))};
    const EnergyBudget& eb = in.budget;
    const double steps = static_cast<double>(in.steps), seconds = in.record.seconds;
    const bool whole = in.status == "complete";
    const nlohmann::json summary{
        {"status", in.status},
        {"failure", in.failure},
        {"program",
         {{"name", "granshear"},
          {"version", GRANSHEAR_VERSION},
          {"git_commit", gitCommit()},
          {"results_version", kResultsVersion}}},
        {"scene", nlohmann::json::parse(sceneJson.str())},
        {"seed", in.record.info.seed ? nlohmann::json(*in.record.info.seed) : nlohmann::json()},
        {"provenance", packing["provenance"]},
        {"geometry", packing["geometry"]},
        {"quench", packing["quench"]},
        {"window", {{"from_strain", sc.run.averageFrom}, {"samples", sigma.samples}}},
        {"means", in.sampler.means()},
        {"momentum_balance", balance},
        {"outcome", in.outcome.empty() ? nlohmann::json()
                                       : nlohmann::json{{"verdict", in.outcome},
                                                        {"strain", in.stop.lastStrain()},
                                                        {"time", in.stop.lastTime()},
                                                        {"stop_window", sc.shear.stopWindow},
                                                        {"stop_strain", sc.shear.stopStrain},
                                                        {"flow_strain", sc.shear.flowStrain}}},
        {"energy_budget",
         {{"work_by_top", eb.workByTop},
          {"work_by_constraint", eb.workByConstraint},
          {"dissipated", eb.dissipated},
          {"delta_kinetic", in.deltaKinetic},
          {"delta_potential", in.deltaPotential},
          {"residual", eb.workSupplied() - eb.dissipated - (in.deltaKinetic + in.deltaPotential)}}},
        {"performance",
         {{"steps", in.steps},
          {"seconds", seconds},
          {"steps_per_second", steps / seconds},
          {"atom_steps_per_second", steps * static_cast<double>(in.disks) / seconds},
          {"list_builds", in.listBuilds},
          {"listed_pairs", in.listedPairs ? nlohmann::json(*in.listedPairs) : nlohmann::json()},
          {"instructions", in.instructions},
          {"memory_order", in.memoryOrder},
          {"threads", threadCount()},
          {"engine", sc.run.engine}}},
        {"streamed",
         {{"timeseries.csv", {{"bytes", in.seriesBytes}, {"complete", whole}}},
          {"dump.lammpstrj", in.dumpBytes
                                 ? nlohmann::json{{"bytes", *in.dumpBytes}, {"complete", whole}}
                                 : nlohmann::json()}}}};
    writeFileAtomically(path, summaryText(summary));
    return verdict;
}

} // namespace granshear
