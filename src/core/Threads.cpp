#include "core/Threads.hpp"

#include <omp.h>

#include <atomic>
#include <charconv>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granshear {

int useThreads(long requested) {
    if (requested > 0) omp_set_num_threads(static_cast<int>(requested));
    return threadCount();
}

int threadCount() {
    return omp_get_max_threads();
}

namespace {
std::atomic<int> largest{0};
}

int largestTeam() {
    return largest.load(std::memory_order_relaxed);
}

void resetLargestTeam() {
    largest.store(0, std::memory_order_relaxed);
}

void detail::noteTeam() {
    const int team = omp_get_num_threads();
    int seen = largest.load(std::memory_order_relaxed);
    while (team > seen && !largest.compare_exchange_weak(seen, team, std::memory_order_relaxed)) {
    }
}

void checkThreadEnvironment() {
    const char* env = std::getenv("OMP_NUM_THREADS");
    if (env == nullptr) return;
    std::string_view text(env);
    text = text.substr(0, text.find(','));
    while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
    while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
    long n = 0;
    const auto [at, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
    if (ec != std::errc() || at != text.data() + text.size() || n < 1 || n > kMaxThreads)
        throw std::invalid_argument("OMP_NUM_THREADS = \"" + std::string(env) +
                                    "\": allowed a whole number in [1, " +
                                    std::to_string(kMaxThreads) + "] (or unset)");
}

} // namespace granshear
