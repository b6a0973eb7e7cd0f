#include "io/OutputSchema.hpp"

namespace granshear {

const std::vector<OutputField>& outputSchema() {
    static const std::vector<OutputField> all = {
        // One row per sample (every sample_every steps, and the last step); the first row is
        // step sample_every: the state at step 0 is the packing (summary.json "quench").
        {"timeseries.csv", "step", "—", "time step number"},
        {"timeseries.csv", "time", "τ", "time since the run began"},
        {"timeseries.csv", "strain", "—", "displacement of the top boundary / L_y"},
        {"timeseries.csv", "top_x", "σ", "mean unwrapped x of the top boundary's disks"},
        {"timeseries.csv", "top_vx", "σ/τ", "x velocity of the top boundary"},
        {"timeseries.csv", "sigma", "ε/σ²",
         "bulk shear stress Σ = −(Σ_i m δv_x δv_y + W_xy)/(L_x L_y) (MODEL.md §4)"},
        {"timeseries.csv", "sigma_yx", "ε/σ²",
         "the same with W_yx: equal to sigma to round-off in every row, because central pair "
         "forces make W symmetric (a check, not a second measurement)"},
        {"timeseries.csv", "pressure", "ε/σ²",
         "(K_xx + K_yy + W_xx + W_yy)/(2 L_x L_y), K about the bins' mean velocities"},
        {"timeseries.csv", "top_wall_stress", "ε/σ²", "−(x force on the top from the bulk)/L_x"},
        {"timeseries.csv", "bottom_wall_stress", "ε/σ²",
         "+(x force on the bottom from the bulk)/L_x"},
        {"timeseries.csv", "kinetic", "ε", "Σ_bulk ½ m v² (not profile-subtracted)"},
        {"timeseries.csv", "potential", "ε", "Σ_pairs (ε/2)(1 − r/σ_ij)²"},
        {"timeseries.csv", "contacts", "—", "number of touching pairs"},
        // One row per stress bin, averaged over the samples from average_from on.
        {"profiles.csv", "bin", "—", "bin index from the bottom (0 … n − 1)"},
        {"profiles.csv", "y_lower", "σ", "lower edge of the bin (the bulk spans [0, L_y))"},
        {"profiles.csv", "y_center", "σ", "middle of the bin"},
        {"profiles.csv", "height", "σ", "bin height w (the last bin narrower)"},
        {"profiles.csv", "vx_mean", "σ/τ",
         "mean x velocity of the bin's bulk disks (the three means are empty cells when the "
         "averaging window holds no sample)"},
        {"profiles.csv", "phi", "—", "area fraction of the bin (disk areas counted by centre)"},
        {"profiles.csv", "sigma_xy", "ε/σ²",
         "−(Σ_{i∈bin} m δv_x δv_y + W_i,xy)/(L_x w): the bin's share of Σ"},
        // One frame every dump_every steps and at step 0; LAMMPS custom dump.
        {"dump.lammpstrj", "id", "—", "atom id (as in the packing file)"},
        {"dump.lammpstrj", "type", "—",
         "1/2 bulk, 3/4 bottom, 5/6 top (small/large; MODEL.md §2b)"},
        {"dump.lammpstrj", "x", "σ", "position, wrapped into [0, L_x)"},
        {"dump.lammpstrj", "y", "σ", "position (walled: in [−h, L_y + h))"},
        {"dump.lammpstrj", "z", "σ", "0 (2D)"},
        {"dump.lammpstrj", "vx", "σ/τ", "velocity after the step's last half kick"},
        {"dump.lammpstrj", "vy", "σ/τ", "velocity after the step's last half kick"},
        {"dump.lammpstrj", "radius", "σ", "disk radius"},
        {"dump.lammpstrj", "ix", "—", "x image flag: unwrapped x = x + ix L_x"},
        {"dump.lammpstrj", "iy", "—", "y image flag (0 when walled)"},
        // summary.json: every key path ("geometry.Lx"); a section that may be null (the run
        // has none) is declared beside its keys. Its keys are in the JSON's (sorted) order.
        {"summary.json", "status", "—", "complete, interrupted or failed"},
        {"summary.json", "failure", "—", "the diagnostic of a failed run (else empty)"},
        {"summary.json", "program.name", "—", "granshear"},
        {"summary.json", "program.version", "—", "the program's version"},
        {"summary.json", "program.git_commit", "—", "the commit it was built from"},
        {"summary.json", "program.results_version", "—",
         "the version of the numbers: bumped whenever a change alters any result"},
        {"summary.json", "scene", "—",
         "the scene as run, every default filled in (the scene schema's keys, by table)"},
        {"summary.json", "seed", "—", "the packing's placement seed (null when unknown)"},
        {"summary.json", "provenance.from", "—", "the packing file run from (null: prepared)"},
        {"summary.json", "provenance.sha256", "—", "that file's SHA-256 (null: prepared)"},
        {"summary.json", "provenance.seed", "—", "the packing's placement seed (null: unknown)"},
        {"summary.json", "geometry.N0_target", "—", "the scene's N0"},
        {"summary.json", "geometry.N_bulk", "—", "bulk disks"},
        {"summary.json", "geometry.N_top", "—", "top boundary disks"},
        {"summary.json", "geometry.N_bottom", "—", "bottom boundary disks"},
        {"summary.json", "geometry.Lx", "σ", "box length"},
        {"summary.json", "geometry.Ly", "σ", "sheared height (the periodic box's height)"},
        {"summary.json", "geometry.h", "σ", "boundary thickness (0 when periodic)"},
        {"summary.json", "geometry.phi_quench_box", "—", "packing fraction of the quench box"},
        {"summary.json", "geometry.phi_bulk", "—", "area of the bulk disks / (L_x L_y)"},
        {"summary.json", "quench.method", "—",
         "conjugate-gradient, l-bfgs or fire; none (placement only); empty: a packing file"},
        {"summary.json", "quench.converged", "—", "the minimizer met its force tolerance"},
        {"summary.json", "quench.iterations", "—", "minimizer iterations"},
        {"summary.json", "quench.force_evaluations", "—", "force evaluations of the quench"},
        {"summary.json", "quench.seconds", "s", "wall clock of the quench"},
        {"summary.json", "quench.energy", "ε", "potential energy after the quench"},
        {"summary.json", "quench.max_force", "ε/σ", "largest net force on a bulk disk after it"},
        {"summary.json", "quench.pressure", "ε/σ²",
         "static pressure of the bulk virial after it (MODEL.md §4)"},
        {"summary.json", "quench.contact_number", "—",
         "mean contacts per non-rattler bulk disk after it, with non-rattlers"},
        {"summary.json", "quench.rattlers", "—",
         "bulk disks with fewer than 3 contacts, removed repeatedly"},
        {"summary.json", "quench.unjammed", "—", "P <= 1e-12 ε/σ², or every disk a rattler"},
        {"summary.json", "window.from_strain", "—", "strain from which samples are averaged"},
        {"summary.json", "window.samples", "—", "the number of samples averaged"},
        {"summary.json", "means.bottom_wall_stress.error", "ε/σ²",
         "block-averaged standard error of the mean (null without samples)"},
        {"summary.json", "means.bottom_wall_stress.mean", "ε/σ²",
         "mean over the window (null without samples)"},
        {"summary.json", "means.bottom_wall_stress.samples", "—", "samples in the mean"},
        {"summary.json", "means.pressure.error", "ε/σ²", "as means.bottom_wall_stress.error"},
        {"summary.json", "means.pressure.mean", "ε/σ²", "as means.bottom_wall_stress.mean"},
        {"summary.json", "means.pressure.samples", "—", "samples in the mean"},
        {"summary.json", "means.sigma.error", "ε/σ²", "as means.bottom_wall_stress.error"},
        {"summary.json", "means.sigma.mean", "ε/σ²", "as means.bottom_wall_stress.mean"},
        {"summary.json", "means.sigma.samples", "—", "samples in the mean"},
        {"summary.json", "means.sigma_yx.error", "ε/σ²", "as means.bottom_wall_stress.error"},
        {"summary.json", "means.sigma_yx.mean", "ε/σ²", "as means.bottom_wall_stress.mean"},
        {"summary.json", "means.sigma_yx.samples", "—", "samples in the mean"},
        {"summary.json", "means.top_wall_stress.error", "ε/σ²",
         "as means.bottom_wall_stress.error"},
        {"summary.json", "means.top_wall_stress.mean", "ε/σ²", "as means.bottom_wall_stress.mean"},
        {"summary.json", "means.top_wall_stress.samples", "—", "samples in the mean"},
        {"summary.json", "momentum_balance", "—",
         "null when not sheared or with fewer than 2 samples of each wall stress"},
        {"summary.json", "momentum_balance.bulk_allowed", "ε/σ²",
         "two combined standard errors of Σ and the walls' mean"},
        {"summary.json", "momentum_balance.bulk_minus_walls", "ε/σ²", "Σ − (top + bottom)/2"},
        {"summary.json", "momentum_balance.steady", "—", "both differences within their allowed"},
        {"summary.json", "momentum_balance.verdict", "—", "steady, or NOT steady, in words"},
        {"summary.json", "momentum_balance.walls_allowed", "ε/σ²",
         "two combined standard errors of the wall stresses"},
        {"summary.json", "momentum_balance.walls_differ_by", "ε/σ²", "top − bottom wall stress"},
        {"summary.json", "outcome", "—", "null unless mode force"},
        {"summary.json", "outcome.flow_strain", "—", "the criterion's flow_strain"},
        {"summary.json", "outcome.stop_strain", "—", "the criterion's stop_strain"},
        {"summary.json", "outcome.stop_window", "τ", "the criterion's stop_window"},
        {"summary.json", "outcome.strain", "—", "strain at the decision"},
        {"summary.json", "outcome.time", "τ", "time of the decision"},
        {"summary.json", "outcome.verdict", "—", "stopped, flowing or undecided"},
        {"summary.json", "energy_budget.delta_kinetic", "ε", "bulk kinetic energy gained"},
        {"summary.json", "energy_budget.delta_potential", "ε", "potential energy gained"},
        {"summary.json", "energy_budget.dissipated", "ε", "energy the damping removed"},
        {"summary.json", "energy_budget.residual", "ε",
         "work − dissipated − (ΔK + ΔU): zero to the integrator's error"},
        {"summary.json", "energy_budget.work_by_constraint", "ε",
         "work of the linear-profile constraint"},
        {"summary.json", "energy_budget.work_by_top", "ε", "work the top boundary did"},
        {"summary.json", "performance.atom_steps_per_second", "1/s", "disks × steps / seconds"},
        {"summary.json", "performance.engine", "—", "the engine (cells or reference)"},
        {"summary.json", "performance.instructions", "—",
         "instruction set of the engine's hot loops (baseline or avx2; the same bits)"},
        {"summary.json", "performance.list_builds", "—", "neighbour-list builds"},
        {"summary.json", "performance.memory_order", "—",
         "the order the engine keeps the disks in (cells: by cell, within one by id where the ids "
         "follow space, else by position; it decides the summation order)"},
        {"summary.json", "performance.listed_pairs", "—",
         "pairs in the neighbour list at its last build, each once (null: the engine keeps none)"},
        {"summary.json", "performance.seconds", "s", "wall clock of the stepping"},
        {"summary.json", "performance.steps", "—", "steps done"},
        {"summary.json", "performance.steps_per_second", "1/s", "steps / seconds"},
        {"summary.json", "performance.threads", "—", "threads the engine ran on"},
        {"summary.json", "streamed.dump.lammpstrj", "—", "null without a dump"},
        {"summary.json", "streamed.dump.lammpstrj.bytes", "bytes",
         "the dump's length when the summary was written"},
        {"summary.json", "streamed.dump.lammpstrj.complete", "—",
         "the run finished: the file holds every frame it will"},
        {"summary.json", "streamed.timeseries.csv.bytes", "bytes",
         "timeseries.csv's length when the summary was written"},
        {"summary.json", "streamed.timeseries.csv.complete", "—",
         "the run finished: the file holds every row it will"},
    };
    return all;
}

std::string columnNames(const std::string& file) {
    std::string out;
    for (const OutputField& f : outputSchema())
        if (file == f.file) {
            if (!out.empty()) out.push_back(' ');
            out.append(f.name);
        }
    return out;
}

std::string csvHeader(const std::string& file) {
    std::string out = columnNames(file);
    for (char& c : out)
        if (c == ' ') c = ',';
    return out + "\n";
}

} // namespace granshear
