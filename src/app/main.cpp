/// granshear command line. Errors in the input print one line and exit with status 2.

#include "app/Demo.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <stdexcept>

int main(int argc, char** argv) {
    CLI::App app{"granshear: boundary-driven shear of 2D frictionless granular packings"};
    app.require_subcommand(1);

    granshear::DemoOptions demo;
    auto* demoCmd = app.add_subcommand(
        "demo", "Quench a periodic packing, run it on both engines, compare and time them");
    demoCmd->add_option("--n", demo.n, "number of disks")->check(CLI::Range(2, 100000000));
    demoCmd->add_option("--phi", demo.phi, "packing fraction")->check(CLI::Range(0.01, 2.0));
    demoCmd->add_option("--seed", demo.seed, "random seed");
    demoCmd->add_option("--steps", demo.steps, "steps per engine")
        ->check(CLI::Range(1L, 1000000000L));
    demoCmd->add_option("--dt", demo.dt, "time step")->check(CLI::PositiveNumber);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    try {
        if (*demoCmd) return granshear::runDemo(demo);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "granshear: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "granshear: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
