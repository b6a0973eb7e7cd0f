#pragma once
/// \file Demo.hpp
/// The main job on the embedded default scene (until scene files exist): prepare a periodic
/// packing, then run it on both engines and print how well they agree and how fast they are.

#include <cstddef>
#include <cstdint>

namespace granshear {

struct DemoOptions {
    std::size_t n = 1024;
    double phi = 0.85;
    std::uint64_t seed = 1;
    long steps = 2000;
    double dt = 0.05;
    double velocityRms = 1e-3;
};

/// Returns the process exit status: 0 when the engines agree, 1 when they do not.
int runDemo(const DemoOptions& options);

} // namespace granshear
