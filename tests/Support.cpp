#include "Support.hpp"

#include "core/Random.hpp"
#include "protocols/Preparation.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "scene/Scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

namespace granshear::test {

std::string readFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream b;
    b << in.rdbuf();
    return b.str();
}

void writeFile(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

std::filesystem::path freshTestDirectory(const std::string& group) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto dir = std::filesystem::temp_directory_path() / group / info->name();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

State randomState(std::size_t n, double phi, bool walled, double aspect, std::uint64_t seed,
                  double velocityScale, double topVelocity) {
    const double area = static_cast<double>(n) * meanDiskArea(1.4) / phi;
    const double Lmin = 1.01 * minimumPeriod(1.4); // margin for the compressions below
    Box box;
    box.Lx = std::max(Lmin, std::sqrt(area * aspect));
    box.Ly = std::max(Lmin, area / box.Lx);
    box.periodicY = !walled;
    State s = randomPlacement(n, box, seed);
    Random rng(seed ^ 0x5deece66dULL);
    for (std::size_t i = 0; i < n; ++i) {
        s.vx[i] = velocityScale * (2.0 * rng.uniform() - 1.0);
        s.vy[i] = velocityScale * (2.0 * rng.uniform() - 1.0);
        if (!walled) continue;
        if (s.y[i] < 1.2) {
            s.role[i] = Role::Bottom;
            s.vx[i] = s.vy[i] = 0.0;
        } else if (s.y[i] > box.Ly - 1.2) {
            s.role[i] = Role::Top;
            s.vx[i] = topVelocity;
            s.vy[i] = 0.0;
        }
    }
    return s;
}

rc::Gen<State> genState() {
    return rc::gen::apply(
        [](int n, int phiPermille, bool walled, int aspectPercent, std::uint64_t seed) {
            return randomState(static_cast<std::size_t>(n), phiPermille / 1000.0, walled,
                               aspectPercent / 100.0, seed);
        },
        rc::gen::inRange(2, 301), rc::gen::inRange(50, 1301), rc::gen::arbitrary<bool>(),
        rc::gen::inRange(50, 201), rc::gen::arbitrary<std::uint64_t>());
}

State quenchedPacking(std::size_t n, double phi, std::uint64_t seed, Engine& e) {
    const double L = squareSideFor(n, phi, 1.4);
    State s = randomPlacement(n, Box{L, L, true}, seed);
    e.prepare(s, Interaction{});
    const MinimizeReport rep = minimizeConjugateGradient(e, s);
    EXPECT_TRUE(rep.converged) << "quench of N = " << n << " at phi = " << phi;
    return s;
}

Result evaluateAll(Engine& e, const State& s, const Interaction& in) {
    e.prepare(s, in);
    Result r;
    e.evaluate(s, Request::all(), r);
    return r;
}

double maxForceDifference(const Result& a, const Result& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.fx.size(); ++i)
        d = std::max({d, std::abs(a.fx[i] - b.fx[i]), std::abs(a.fy[i] - b.fy[i])});
    return d;
}

void expectRefusal(const std::string& text, const std::string& mustMention) {
    try {
        parseScene(text, "bad.toml");
        ADD_FAILURE() << "accepted: " << text;
    } catch (const SceneError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
        EXPECT_NE(msg.find(mustMention), std::string::npos) << msg;
    }
}

const PreparedPacking& smallPacking() {
    static const PreparedPacking p =
        preparePacking(parseScene("[packing]\nN0 = 150\nseed = 9\n", "t"));
    return p;
}

Permutation shuffled(std::size_t n, std::uint64_t seed) {
    Permutation p(n);
    std::iota(p.begin(), p.end(), std::uint32_t{0});
    Random rng(seed);
    for (std::size_t k = n; k > 1; --k)
        std::swap(p[k - 1], p[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k))]);
    return p;
}

double uniform(double lo, double hi) {
    return lo + (hi - lo) * *rc::gen::inRange(0, 1 << 30) / double(1 << 30);
}

double nearestOfTheImages(double dx, double dy, const Box& b) {
    double best = std::numeric_limits<double>::infinity();
    for (int kx = -1; kx <= 1; ++kx)
        for (int ky = -1; ky <= 1; ++ky) {
            if (!b.periodicY && ky != 0) continue;
            const double ex = dx + kx * b.Lx, ey = dy + ky * b.Ly;
            best = std::min(best, std::sqrt(ex * ex + ey * ey));
        }
    return best;
}

} // namespace granshear::test
