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
        // summary.json
        {"summary.json", "status", "—", "complete, interrupted or failed"},
        {"summary.json", "failure", "—", "the diagnostic of a failed run (else empty)"},
        {"summary.json", "program", "—", "name, version, git commit and results version"},
        {"summary.json", "scene", "—", "the scene as run, every default filled in"},
        {"summary.json", "seed", "—", "the packing's placement seed (null when unknown)"},
        {"summary.json", "provenance", "—", "from (packing file or null), its sha256, seed"},
        {"summary.json", "geometry", "σ",
         "N0_target, N_bulk, N_top, N_bottom, Lx, Ly, h, phi_quench_box, phi_bulk"},
        {"summary.json", "quench", "ε, ε/σ, ε/σ²",
         "method, converged, iterations, force_evaluations, seconds (wall clock), energy, "
         "max_force, "
         "pressure, contact_number, rattlers, unjammed"},
        {"summary.json", "window", "—", "from_strain and the number of samples averaged"},
        {"summary.json", "means", "ε/σ²",
         "sigma, sigma_yx, pressure, top_wall_stress, bottom_wall_stress: each mean, "
         "block-averaged standard error and samples (mean and error null without samples)"},
        {"summary.json", "momentum_balance", "ε/σ²",
         "steady, walls_differ_by, walls_allowed, bulk_minus_walls, bulk_allowed, verdict "
         "(within two combined standard errors); null when not sheared"},
        {"summary.json", "outcome", "—, τ",
         "mode force: verdict (stopped, flowing, undecided), strain and time of the decision, "
         "the criterion's thresholds"},
        {"summary.json", "energy_budget", "ε",
         "work_by_top, work_by_constraint, dissipated, delta_kinetic, delta_potential, residual"},
        {"summary.json", "performance", "s, 1/s",
         "steps, seconds, steps_per_second, atom_steps_per_second, list_builds, threads, engine"},
        {"summary.json", "streamed", "bytes",
         "per streamed file (timeseries.csv, dump.lammpstrj): bytes, and complete (the run "
         "finished, so the file holds every row it will)"},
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
