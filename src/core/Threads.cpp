#include "core/Threads.hpp"

#include <omp.h>

namespace granshear {

int useThreads(long requested) {
    if (requested > 0) omp_set_num_threads(static_cast<int>(requested));
    return threadCount();
}

int threadCount() {
    return omp_get_max_threads();
}

} // namespace granshear
