#!/usr/bin/env bash
# Instructions per disk and force evaluation of the cluster-pair kernel (AVX2 path) and of the cell
# engine's pair loop, counted by callgrind on the frozen state of bench_cluster_pairs.cpp.
#
# usage: validation/benchmark/callgrind_clusters.sh [build dir (build)] [N (4096)] [evaluations (20)]
#
# Debian's libhwy.so (1.0.3) executes RDTSCP in a static initializer, which valgrind 3.19 refuses
# on a CPU whose cpuinfo lists no rdtscp (this machine's): granshear_bench_clusters, linking it,
# dies under valgrind. So the benchmark is linked here again, without libhwy, from the build's
# static libraries and a copy of the kernel compiled for the AVX2 target alone
# (HWY_COMPILE_ONLY_STATIC, which needs no library). Each kernel runs 0 and E times after the same
# set-up; the difference per function, over E·N, is what one evaluation costs per disk.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-build}" && pwd)
n=${2:-4096}
evaluations=${3:-20}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c++20 -O3 -DNDEBUG -ffp-contract=off -fno-math-errno -fopenmp -I"$root/src" -I"$root")
# Highway's AVX2 target asks for AVX2, BMI2, FMA, F16C, PCLMUL and AES (FMA is never contracted:
# -ffp-contract=off, and the kernel calls no fused operation).
g++ "${flags[@]}" -DHWY_COMPILE_ONLY_STATIC -march=haswell -maes \
    -c "$root/src/clusters/ClusterPairs.cpp" -o "$work/kernel.o"
g++ "${flags[@]}" -DHWY_COMPILE_ONLY_STATIC -march=haswell -maes \
    -c "$root/validation/benchmark/bench_cluster_pairs.cpp" -o "$work/bench.o"
g++ -fopenmp "$work/bench.o" "$work/kernel.o" "$build"/libgranshear_{registry,quench,reference,cells,core}.a \
    -o "$work/bench"
for kernel in cells clusters; do
  for e in 0 "$evaluations"; do
    valgrind --tool=callgrind --callgrind-out-file="$work/$kernel.$e" "$work/bench" "$n" "$kernel" "$e" \
      2>/dev/null | sed -n 1p
    callgrind_annotate "$work/$kernel.$e" | grep -E '^ *[0-9,]+ ' | sed 's/ (.*%)//' >"$work/$kernel.$e.txt"
  done
  python3 - "$work/$kernel.0.txt" "$work/$kernel.$evaluations.txt" "$evaluations" "$n" "$kernel" <<'EOF'
import re, sys
def load(path):
    counts = {}
    for line in open(path):
        m = re.match(r"\s*([\d,]+)\s+(.*)", line)
        if m:
            counts[m.group(2)] = int(m.group(1).replace(",", ""))
    return counts
before, after = load(sys.argv[1]), load(sys.argv[2])
per = int(sys.argv[3]) * int(sys.argv[4])
rows = sorted(((after[f] - before.get(f, 0)) / per, f) for f in after)
for ir, f in reversed(rows[-4:]):
    if ir > 0.5:
        print(f"{sys.argv[5]:9s} {ir:7.1f} instructions per disk  {f[:120]}")
EOF
done
echo "(memset/memcpy: valgrind counts each byte-step of rep movsb/stosb, so their counts overstate them)"
