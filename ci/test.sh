#!/usr/bin/env bash
# Everything that gates a change: format check, Release build with warnings as errors, the
# whole test suite, an ASan+UBSan build running every GoogleTest binary (CVODE's included),
# then each fuzzer for its CI time (30 s; `bash ci/fuzz.sh 600` searches longer). Each stage
# prints how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
times=()
stage() { # name, command...
  local name=$1 t0=$SECONDS
  shift
  echo "== $name"
  "$@"
  times+=("$(printf '%-34s %5d s' "$name" $((SECONDS - t0)))")
  echo "== $name: $((SECONDS - t0)) s"
}
sanitize() {
  # -O1 with line tables only: the stack traces a report needs, at half the compile time of -O2 -g.
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANSHEAR_WERROR=ON \
        -DGRANSHEAR_SANITIZE=ON -DGRANSHEAR_BENCHMARKS=OFF \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
  cmake --build build-sanitize -j"$(nproc)" --target granshear_unit_tests
  (cd build-sanitize && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -L 'fast|physics' -j"$(nproc)")
}
stage "dependencies" bash ci/deps.sh
stage "format" bash ci/format.sh
stage "build (Release, -Werror)" bash ci/build.sh
# The ten slowest tests after the run: each must stay under a third of its timeout.
release_tests() {
  local rc=0
  (cd build && ctest --output-on-failure -j"$(nproc)") || rc=$?
  echo "== ten slowest tests (seconds)"
  # A report, never the stage's verdict (awk reads all of sort's output: no SIGPIPE under pipefail).
  awk 'NF >= 3 && $NF ~ /^[0-9.]+$/ { printf "%8.1f  %s\n", $NF, $1 }' \
    build/Testing/Temporary/CTestCostData.txt | sort -rn | awk 'NR <= 10' || true
  # The Python package's line coverage as python_package measured it (that test fails below 85%).
  echo "== line coverage of the granshear Python package (ctest python_package)"
  COVERAGE_FILE=build/tests/python_package/.coverage /usr/bin/python3 -m coverage report \
    --rcfile=tests/python/coveragerc || echo "(no coverage data: python_package did not run)"
  return $rc
}
stage "tests (Release)" release_tests
stage "sanitizers (ASan+UBSan, unit tests)" sanitize
stage "fuzzers (30 s each)" bash ci/fuzz.sh 30
echo "== stage times"
printf '%s\n' "${times[@]}"
printf '%-34s %5d s\n' "total" $((SECONDS - start))
