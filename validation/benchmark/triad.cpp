// STREAM-like triad (issue 13): this machine's memory bandwidth at OMP_NUM_THREADS threads, the
// ceiling a memory-bound engine's two-thread speed-up is measured against (validation/lammps/
// speed.py prints it beside its table). a[i] = b[i] + s c[i] over three arrays of doubles
// together 4x the last-level cache (L3 as the C library reports it, which in a VM may be the
// host's whole L3; 32 MiB if it reports none), first touched by the threads that use them (static
// schedule); best of 10 passes, counting 24 bytes per element (two loads, one store; write-
// allocate traffic not counted, as STREAM).
// usage: granshear_triad [MiB per array]   (default: 4/3 x L3)
#include <omp.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>

int main(int argc, char** argv) {
    long l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
    const bool l3Known = l3 > 0;
    if (!l3Known) l3 = 32L << 20;
    long bytes = 4 * l3 / 3;
    if (argc > 1) {
        char* end = nullptr;
        const double mib = std::strtod(argv[1], &end);
        if (end == argv[1] || *end != '\0' || !(mib > 0.0) || mib > 1e6) {
            std::fprintf(stderr, "usage: %s [MiB per array]\n", argv[0]);
            return 2;
        }
        bytes = static_cast<long>(mib * 1048576.0);
    }
    const long n = std::max(1L, bytes / static_cast<long>(sizeof(double)));
    std::unique_ptr<double[]> a(new double[static_cast<std::size_t>(n)]);
    std::unique_ptr<double[]> b(new double[static_cast<std::size_t>(n)]);
    std::unique_ptr<double[]> c(new double[static_cast<std::size_t>(n)]);
    double* pa = a.get();
    double* pb = b.get();
    double* pc = c.get();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) {
        pa[i] = 0.0;
        pb[i] = 1.0;
        pc[i] = 2.0;
    }
    const double s = 3.0;
    double best = 1e300;
    for (int pass = 0; pass < 10; ++pass) {
        const double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
        best = std::min(best, omp_get_wtime() - t0);
    }
    for (long i = 0; i < n; i += std::max(1L, n / 97))
        if (pa[i] != 7.0) {
            std::fprintf(stderr, "triad: wrong result a[%ld] = %g\n", i, pa[i]);
            return 1;
        }
    const double gbps = 24.0 * static_cast<double>(n) / best / 1e9;
    std::printf("triad: %d threads, 3 arrays of %ld doubles (%.0f MiB each; L3 %.0f MiB%s), "
                "best of 10: %.2f GB/s\n",
                omp_get_max_threads(), n, static_cast<double>(n) * 8.0 / 1048576.0,
                static_cast<double>(l3) / 1048576.0, l3Known ? "" : " assumed", gbps);
    return 0;
}
