// What a run settles before any work (protocols/RunPlan): checks and estimates from the inputs
// alone, each refusal naming the key, the value and the bound.

#include "core/StressBins.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/RunPlan.hpp"
#include "protocols/ShearRun.hpp"
#include "scene/Scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace granshear {
namespace {

namespace fs = std::filesystem;

std::string refusalOf(const Scene& sc) {
    try {
        planRun(sc, nullptr);
    } catch (const SceneError& e) {
        return e.what();
    }
    return {};
}

/// The plan refuses `sc`, saying `says`.
void expectRefused(const Scene& sc, const std::string& says) {
    const std::string msg = refusalOf(sc);
    EXPECT_NE(msg.find(says), std::string::npos) << msg;
}

Scene small(long n0) {
    Scene sc;
    sc.packing.N0 = n0;
    sc.run.strain = 0.01;
    return sc;
}

TEST(RunPlan, TheSmallestN0ItAcceptsIsTheSmallestTheEngineAccepts) {
    // The bound the refusal states is exact: N0 at the bound prepares, one below is refused.
    std::string msg = refusalOf(small(2));
    const auto at = msg.find("N0 >= ");
    ASSERT_NE(at, std::string::npos) << msg;
    const long bound = std::stol(msg.substr(at + 6));
    EXPECT_NE(refusalOf(small(bound - 1)), "");
    EXPECT_EQ(refusalOf(small(bound)), "");
    Scene sc = small(bound);
    sc.run.engine = "cells";
    EXPECT_NO_THROW(preparePacking(sc));
}

TEST(RunPlan, TheTimeStepBoundNeverOverflowsToZero) {
    Interaction heavy;
    heavy.damping = 1e200;                                            // γ² overflows a double
    EXPECT_NEAR(stableTimeStep(heavy, 1.0, 1.0) * 6e200, 1.0, 1e-12); // → 1/γ
    EXPECT_GT(stableTimeStep(Interaction{}, 1.0, 1e-300), 0.0);
    Interaction stiff;
    stiff.epsilon = 1e308; // ω² overflows
    EXPECT_GT(stableTimeStep(stiff, 0.5, 1e-10), 0.0);
    EXPECT_NEAR(stableTimeStep(Interaction{}, 1.0, 1.0), 0.5411, 1e-4); // MODEL.md §3
    // γ itself overflowing (damping 1e308, or a mass of 5e-324) made the bound NaN, which no
    // comparison refuses: it is finite and ≥ 0, and 1/γ where γ dominates.
    Interaction huge;
    huge.damping = 1e308;
    const double b = stableTimeStep(huge, 1.0, 1.0);
    EXPECT_TRUE(std::isfinite(b) && b > 0.0) << b;
    EXPECT_NEAR(b * 6e307, 0.1, 1e-6);
    const double light = stableTimeStep(Interaction{}, 1.0, 5e-324);
    EXPECT_TRUE(std::isfinite(light) && light >= 0.0) << light;
}

TEST(RunPlan, BoundaryLayersTooThinForAnyPhiBlameTheThickness) {
    // size_ratio 100 needs phi >= 38.9 for a 2-diameter layer to span the box: no phi in (0, 2]
    // helps, so the refusal names boundary_thickness and the thickness that would do.
    Scene sc = small(64);
    sc.sizeRatio = 100.0;
    const std::string msg = refusalOf(sc);
    EXPECT_NE(msg.find("[packing] boundary_thickness = 2 is too thin"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("allowed phi >="), std::string::npos) << msg;
    const auto at = msg.find("allowed boundary_thickness >= ");
    ASSERT_NE(at, std::string::npos) << msg;
    sc.packing.boundaryThickness = std::stod(msg.substr(at + 30)) * 1.001;
    EXPECT_EQ(refusalOf(sc).find("boundary"), std::string::npos) << refusalOf(sc);
}

TEST(RunPlan, TooManyStressBinsBlameTheKeyThatMadeThem) {
    // phi = 1e-300 makes a box of 1e151: the default bin width is not to blame, phi is, with
    // the bound that works; a bin width the scene sets is blamed itself.
    Scene sparse = small(64);
    sparse.packing.walls = false;
    sparse.shear.mode = ShearSpec::Mode::None;
    sparse.run.time = 1.0;
    sparse.packing.phi = 1e-300;
    const std::string msg = refusalOf(sparse);
    EXPECT_NE(msg.find("[packing] phi = 1e-300 with N0 = 64 makes a box"), std::string::npos)
        << msg;
    EXPECT_EQ(msg.find("bin_width = 1.4 makes"), std::string::npos) << msg;
    const auto at = msg.find("allowed phi >= ");
    ASSERT_NE(at, std::string::npos) << msg;
    sparse.packing.phi = std::stod(msg.substr(at + 15)) * 1.01;
    EXPECT_EQ(refusalOf(sparse).find("stress bins"), std::string::npos) << refusalOf(sparse);
}

TEST(RunPlan, AForceGoalBelowTheSmallestDoubleBlamesEpsilon) {
    // epsilon = 5e-324 made the quench's goal 0: 1e6 CG iterations, then "diverged".
    Scene weak = small(64);
    weak.interaction.epsilon = 5e-324;
    const std::string msg = refusalOf(weak);
    EXPECT_NE(msg.find("[interaction] epsilon = 5e-324 makes the quench's force goal"),
              std::string::npos)
        << msg;
    const auto at = msg.find("allowed epsilon >= ");
    ASSERT_NE(at, std::string::npos) << msg;
    weak.interaction.epsilon = std::stod(msg.substr(at + 19)) * 1.01;
    EXPECT_EQ(refusalOf(weak).find("force goal"), std::string::npos) << refusalOf(weak);
    weak.packing.minimizer = "none"; // no quench, no goal
    weak.interaction.epsilon = 5e-324;
    EXPECT_EQ(refusalOf(weak).find("force goal"), std::string::npos) << refusalOf(weak);
}

TEST(RunPlan, ATimeStepRefusalNamesTheKeyThatSetsTheBound) {
    Scene damped = small(64);
    damped.interaction.damping = 1e308;
    const std::string d = refusalOf(damped);
    EXPECT_NE(d.find("[interaction] damping = 1e308"), std::string::npos) << d;
    EXPECT_EQ(d.find("nan"), std::string::npos) << d;
    Scene stiff = small(64);
    stiff.run.dt = 1.0;
    const std::string k = refusalOf(stiff);
    EXPECT_NE(k.find("[interaction] epsilon = 1"), std::string::npos) << k;
    Scene light = small(64); // the bound underflows: no dt can meet it, and the message says so
    light.interaction.damping = 1e308;
    light.mass = 1e-300;
    const std::string l = refusalOf(light);
    EXPECT_NE(l.find("no time step is stable"), std::string::npos) << l;
    EXPECT_NE(l.find("damping"), std::string::npos) << l;
}

TEST(RunPlan, TheStatedTimeStepBoundIsTheBoundApplied) {
    Scene sc = small(64);
    sc.run.dt = 1.0;
    const std::string msg = refusalOf(sc);
    const auto at = msg.find("allowed (0, ");
    ASSERT_NE(at, std::string::npos) << msg;
    sc.run.dt = std::stod(msg.substr(at + 12));
    EXPECT_EQ(refusalOf(sc), "") << "dt = the stated bound is refused";
}

TEST(RunPlan, RefusalsNameTheKeyTheValueAndTheBound) {
    Scene stiff = small(64);
    stiff.interaction.epsilon = 1e6;
    expectRefused(stiff, "[run] dt = 0.05 exceeds the stability bound");
    Scene late = small(64);
    late.run.averageFrom = 0.5;
    expectRefused(late, "[run] average_from = 0.5 is at or past the end of the run "
                        "(strain = 0.01): allowed [0, 0.01)");
    Scene fine = small(64);
    fine.run.binWidth = 1e-12; // ⌈L_y/w⌉ would overflow an int
    expectRefused(fine, "[run] bin_width = 1e-12 makes more than 1e6 stress bins");
    EXPECT_THROW(StressBins(1.0, std::ldexp(1.0, -20)), std::invalid_argument); // 1048576 bins
    EXPECT_EQ(StressBins(1.0, std::ldexp(1.0, -19)).count(), 524288);
    Scene fast = small(64);
    fast.shear.rate = 10.0;
    const std::string msg = refusalOf(fast);
    const auto at = msg.find("allowed rate <= ");
    ASSERT_NE(at, std::string::npos) << msg;
    expectRefused(fast, "[shear] rate = 10 moves the top boundary");
    fast.shear.rate = std::stod(msg.substr(at + 16)) * (1.0 - 1e-6);
    EXPECT_EQ(refusalOf(fast), "") << "refused inside the stated bound";
    Scene bare = small(64);
    bare.packing.boundaryThickness = 0.0;
    expectRefused(bare, "[packing] boundary_thickness = 0 leaves no boundary layers");
    Scene vast = small(64);
    vast.packing.phi = 1e-320; // an infinite box: no disk count
    expectRefused(vast, "[packing] phi = 1e-320 with boundary_thickness = 2 makes a box");
    Scene dilute = small(64);
    dilute.packing.phi = 1e-7;
    expectRefused(dilute, "[packing] phi = 1e-7");
    dilute.packing.walls = false;
    dilute.shear.mode = ShearSpec::Mode::None;
    dilute.run.time = 1.0;
    EXPECT_EQ(refusalOf(dilute), ""); // a periodic gas needs no boundary layers
}

TEST(RunPlan, ARefusalNamesTheKeyThatCausedItAndNoInfiniteNumber) {
    // The default rate was blamed for the box N0 = 1e8 makes: N0 is named with it.
    Scene many = small(100000000);
    expectRefused(many, "[shear] rate = 0.001 moves the top boundary");
    expectRefused(many, "from [packing] N0 = 100000000, phi = 0.85");
    // A periodic box past the largest double: "L_y = inf" and "bin_width >= ... = inf".
    Scene gas = small(1024);
    gas.packing.walls = false;
    gas.shear.mode = ShearSpec::Mode::None;
    gas.run.time = 1.0;
    gas.packing.phi = 5e-324;
    const std::string msg = refusalOf(gas);
    EXPECT_NE(msg.find("[packing] phi = 5e-324 with N0 = 1024 makes a box L_y = over 1e308"),
              std::string::npos)
        << msg;
    EXPECT_EQ(msg.find("inf"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("bin_width >="), std::string::npos) << msg; // beyond its range (0, 1e6]
    // A force goal below the smallest double is blamed on the force_tolerance given.
    Scene fussy = small(64);
    fussy.packing.forceTolerance = 5e-324;
    expectRefused(fussy, "[packing] force_tolerance = 5e-324 makes the quench's force goal");
    expectRefused(fussy, "allowed force_tolerance >= 2.225e-308 with epsilon = 1");
    // Steps past the doubles name dt, the key given, and what each key would need alone.
    Scene fine = small(64);
    fine.run.strain = 0.0;
    fine.run.time = 10.0;
    fine.run.dt = 5e-324;
    expectRefused(fine, "[run] time = 10 with [run] dt = 5e-324 gives over 1e308 steps: allowed "
                        "1 to 1e15 steps (time <= 4.941e-309, or dt >= 1e-14)");
    // Beyond a key's own range no bound is offered for it (rate <= 10, dt <= 10).
    Scene longRun = small(64);
    longRun.run.strain = 1e308;
    const std::string far = refusalOf(longRun);
    EXPECT_NE(far.find("(strain <= "), std::string::npos) << far;
    EXPECT_EQ(far.find("rate >="), std::string::npos) << far;
    EXPECT_EQ(far.find("dt >="), std::string::npos) << far;
}

TEST(RunPlan, APackingFileTooSmallForTheEngineNamesTheWidestDisk) {
    const Scene sc = small(64);
    PreparedPacking p = preparePacking(sc);
    p.state.diameter[5] = 0.49 * p.state.box.Lx; // within half the box, not within the skin
    try {
        planRun(sc, &p.state);
        ADD_FAILURE() << "accepted a disk of diameter " << p.state.diameter[5];
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("the widest disk is atom id " +
                                             std::to_string(p.state.id[5]) + ", diameter "),
                  std::string::npos)
            << e.what();
    }
}

TEST(RunPlan, AStateWhoseVelocitiesThrowADiskOutIsRefusedNamingTheDisk) {
    // A bulk vx of 1e200 in a packing file ran, then failed "unstable ... likely cause: the time
    // step is too large", whatever dt; the file's velocity is the cause.
    const Scene sc = small(64);
    PreparedPacking p = preparePacking(sc);
    std::size_t bulk = 0;
    while (p.state.role[bulk] != Role::Bulk) ++bulk;
    const double dMin = *std::min_element(p.state.diameter.begin(), p.state.diameter.end());
    p.state.vx[bulk] = 0.49 * dMin / sc.run.dt; // under half a diameter per step: runs
    EXPECT_NO_THROW(planRun(sc, &p.state));
    p.state.vx[bulk] = 1e200;
    try {
        planRun(sc, &p.state);
        ADD_FAILURE() << "accepted a disk at speed 1e200";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("disk id " + std::to_string(p.state.id[bulk]) +
                                             " starts at speed 1e+200"),
                  std::string::npos)
            << e.what();
    }
}

TEST(RunPlan, PredictsTheDisksAndStepsTheRunTakes) {
    const Scene sc = small(64);
    const RunPlan plan = planRun(sc, nullptr);
    const PreparedPacking p = preparePacking(sc);
    EXPECT_EQ(plan.disks, static_cast<long>(p.state.size()));
    const std::string dir = (fs::temp_directory_path() / "granshear_plan_steps").string();
    fs::remove_all(dir);
    const RunReport r = runScene(sc, p, dir);
    EXPECT_EQ(plan.steps, r.steps);
    fs::remove_all(dir);
}

TEST(RunPlan, MemoryBeyondTheMachineIsRefused) {
    EXPECT_GT(availableMemory(), 0.0); // /proc/meminfo is readable here
    RunPlan huge;
    huge.memory = 1e30;
    EXPECT_THROW(checkMemory(Scene{}, huge), SceneError);
    RunPlan modest;
    modest.memory = 1e6;
    EXPECT_NO_THROW(checkMemory(Scene{}, modest));
    // A large skin fills the Verlet list: ~2e4 neighbours a disk at skin 100 (the box must be
    // 2 (σ_max + skin) wide for it, so N0 >= 3e4), 4 GB where the default skin needs 60 MB.
    Scene wide = small(40000);
    wide.run.skin = 100.0;
    EXPECT_GT(planRun(wide, nullptr).memory, 20.0 * planRun(small(40000), nullptr).memory);
    // The refusal names what makes the disks: boundary layers of 1e6 σ dwarf N0.
    Scene thick = small(1024);
    thick.packing.boundaryThickness = 1e6;
    try {
        checkMemory(thick, planRun(thick, nullptr));
        ADD_FAILURE() << "boundary layers of 1e6 fit in memory";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("N0 = 1024 with boundary_thickness = 1e6 ("),
                  std::string::npos)
            << e.what();
    }
}

} // namespace
} // namespace granshear
