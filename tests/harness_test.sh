#!/usr/bin/env bash
# The LAMMPS oracle harness tells the truth (issue 10): with a broken lmp (fake ones in
# tests/fake_lmp/) compare_all.py and run.sh fail with the crash status 3, naming each case and
# showing LAMMPS's last lines; a hung case is killed at its timeout; bad arguments exit 2; figures
# without a tolerance are info, not passes. Small N0 and two cases: a few seconds. speed.py
# (issue 13) likewise: a failed lmp or granshear is a crash (3) with its last lines, and a
# cached measurement is not repeated.
# A real LAMMPS with the wrong damping (mode disagree) is the other side: exit 1, rows **FAIL**.
# usage: harness_test.sh MODE GRANSHEAR SOURCE_DIR WORKDIR [LMP (disagree, speed)]
#   MODE: exit_nonzero | garbage | no_granular | timeout | cli | disagree | speed
set -uo pipefail
mode=$1 gs=$2 src=$3 work=$4 real_lmp=${5:-lmp}
py=/usr/bin/python3
all="$src/validation/lammps/compare_all.py"
run="$src/validation/lammps/run.sh"
fake="$src/tests/fake_lmp"
speed="$src/validation/lammps/speed.py"
speed_slice="--sizes 1024 --cases periodic --orders spatial --temps cold --threads 1 --repeats 1 --triad none"
rm -rf "$work" && mkdir -p "$work"
# The commands import the granshear package: build/python beside the granshear program.
export PYTHONPATH="$(cd "$(dirname "$gs")" && pwd)/python${PYTHONPATH:+:$PYTHONPATH}"
fail() { echo "FAIL ($mode): $*" >&2; [ -f "$work/out" ] && sed 's/^/  > /' "$work/out" >&2; exit 1; }
expect() {  # expect STATUS: the last command's status
  [ "$rc" = "$1" ] || fail "exit status $rc, expected $1"
}
has() { grep -qF -- "$1" "$work/out" || fail "output lacks: $1"; }

case "$mode" in
  exit_nonzero)
    "$py" "$all" "$gs" "$fake/exit_nonzero.sh" "$work/o" 32 --cases trajectory,forces > "$work/out" 2>&1
    rc=$?; expect 3
    has "trajectory (compare_trajectory.py): crashed (exit 3)"
    has "forces (compare_forces.py): crashed (exit 3)"
    has "exited 7"
    has "fake lmp: cannot start"
    has "0 passed, 0 failed, 0 info"
    grep -q "did not finish: trajectory" "$work/o/comparison.md" || fail "comparison.md does not say which case"
    "$py" "$speed" "$gs" "$fake/exit_nonzero.sh" "$work/sp" $speed_slice > "$work/out" 2>&1
    rc=$?; expect 3
    has "speed: crashed: LAMMPS failed"
    has "exited 7"
    has "fake lmp: cannot start"
    "$py" "$speed" /bin/false lmp "$work/sp" $speed_slice > "$work/out" 2>&1
    rc=$?; expect 3
    has "speed: crashed: /bin/false --version exited 1"
    ;;
  garbage)
    "$py" "$all" "$gs" "$fake/garbage.sh" "$work/o" 32 --cases trajectory,forces > "$work/out" 2>&1
    rc=$?; expect 3
    has "trajectory (compare_trajectory.py): crashed (exit 3)"
    has "forces (compare_forces.py): crashed (exit 3)"
    has "without LAMMPS's banner"
    has "%%% 1 2 3 garbage"
    "$py" "$speed" "$gs" "$fake/garbage.sh" "$work/sp" $speed_slice > "$work/out" 2>&1
    rc=$?; expect 3
    has "speed: crashed: LAMMPS failed"
    has "without LAMMPS's banner"
    ;;
  no_granular)  # through run.sh, as a user would: --no-build, --lmp, -o
    bash "$run" --no-build --granshear "$gs" --lmp "$fake/no_granular.sh" -o "$work/o" \
      --cases forces,trajectory 32 > "$work/out" 2>&1
    rc=$?; expect 3
    has "forces (compare_forces.py): crashed (exit 3)"
    has "trajectory (compare_trajectory.py): crashed (exit 3)"
    has "ERROR: Unrecognized pair style 'granular'"
    for f in comparison.md table.jsonl logs/forces.log; do [ -f "$work/o/$f" ] || fail "no $f in -o DIR"; done
    [ -d "$work/o/cases" ] && fail "run.sh kept the scratch directory without --keep"
    grep -q "no GRANULAR: pair granular will fail" "$work/o/comparison.md" || fail "header misses the packages"
    grep -q "^- N0: 32" "$work/o/comparison.md" || fail "header misses N0"
    grep -q "^- granshear: .*git " "$work/o/comparison.md" || fail "header misses git describe"
    # $LMP reaches the scripts as well as --lmp.
    LMP="$fake/no_granular.sh" bash "$run" --no-build --granshear "$gs" -o "$work/o2" --cases trajectory 32 > "$work/out" 2>&1
    rc=$?; expect 3
    has "lmp: \`$fake/no_granular.sh\`"
    has "Unrecognized pair style 'granular'"
    ;;
  timeout)
    "$py" "$all" "$gs" "$fake/hang.sh" "$work/o" 32 --cases trajectory --timeout 3 > "$work/out" 2>&1
    rc=$?; expect 3
    has "trajectory (compare_trajectory.py): timed out after 3 s"
    pid=$(cat "$work/o/cases/trajectory/hang.pid") || fail "the fake lmp never ran"
    has "lmp -h failed"  # the header's lmp -h hangs too, and is killed at the timeout
    alive() { [ -r "/proc/$1/stat" ] && ! awk '{exit $3 != "Z"}' "/proc/$1/stat"; }
    for _ in 1 2 3 4 5 6 7 8 9 10; do alive "$pid" || break; sleep 0.5; done
    alive "$pid" && { kill "$pid"; fail "the hung lmp ($pid) was left running"; }
    ;;
  cli)
    bash "$run" --help > "$work/out" 2>&1; rc=$?; expect 0
    has "exit status:"; has "--no-build"; has "info"
    bash "$run" --no-such-option > "$work/out" 2>&1; rc=$?; expect 2
    bash "$run" --no-build 64 128 > "$work/out" 2>&1; rc=$?; expect 2
    "$py" "$all" "$gs" lmp "$work/o" --no-such-option > "$work/out" 2>&1; rc=$?; expect 2
    "$py" "$all" "$gs" lmp "$work/o" --cases forces,nonsense > "$work/out" 2>&1; rc=$?; expect 2
    for s in compare_all compare_forces compare_trajectory compare_shear compare_quench \
             compare_statistics divergence speed to_lammps; do
      "$py" "$src/validation/lammps/$s.py" --help > "$work/out" 2>&1; rc=$?; expect 0
      has "usage: $s.py"
      "$py" "$src/validation/lammps/$s.py" a b c 1 2 3 4 5 6 7 --bogus > "$work/out" 2>&1; rc=$?; expect 2
    done
    "$py" "$src/validation/lammps/compare_shear.py" "$gs" lmp "$work/s" 32 10 sideways > "$work/out" 2>&1
    rc=$?; expect 2
    for bad in "--sizes 8" "--sizes 20000" "--cases periodic,nonsense" "--repeats 0" "--threads 0"; do
      # shellcheck disable=SC2086  # (after the small slice: were one accepted, it would run small)
      "$py" "$speed" "$gs" lmp "$work/sp" $speed_slice $bad > "$work/out" 2>&1; rc=$?; expect 2
    done
    "$py" "$speed" "$gs" lmp "$work/sp" --sizes 1024 --cases periodic --only '*/hot/granshear2t' --list \
      > "$work/out" 2>&1; rc=$?; expect 0
    [ "$(cat "$work/out")" = "periodic/1024/spatial/hot/granshear2t
periodic/1024/shuffled/hot/granshear2t" ] || fail "speed.py --list: not the two rows asked for"
    [ -e "$work/sp" ] && fail "speed.py --list wrote WORKDIR"
    # finish(): a row without a tolerance is info, never a pass; nothing compared is a crash.
    cd "$work" || fail "no $work"
    GRANSHEAR_LAMMPS_TABLE="$work/t.jsonl" "$py" -c 'from granshear.lammps.compare import finish
finish("x", [("a", "q", 1e-16, 1e-10, True), ("a", "figure", 3.0, None, True), ("a", "first", None, None, True)])' > "$work/out" 2>&1
    rc=$?; expect 0
    has "1 passed, 0 failed, 2 info"
    grep -c '"result": "info"' "$work/t.jsonl" | grep -qx 2 || fail "table.jsonl rows not marked info"
    "$py" -c 'from granshear.lammps.compare import finish
finish("x", [("a", "figure", 3.0, None, True)])' > "$work/out" 2>&1; rc=$?; expect 3
    has "nothing was compared"
    "$py" -c 'from granshear.lammps.compare import finish
finish("x", [("a", "q", 1.0, 1e-10, False), ("a", "figure", 3.0, None, True)])' > "$work/out" 2>&1; rc=$?; expect 1
    has "0 passed, 1 failed, 1 info"
    ;;
  speed)  # speed.py with a real LAMMPS, the smallest slice: a table; a rerun measures nothing
    "$py" "$speed" "$gs" "$real_lmp" "$work/sp" $speed_slice > "$work/out" 2>&1
    rc=$?; expect 0
    has "| periodic | 1,024 | spatial | cold | 2,000 |"
    has "speed: [1/1] periodic/1024/spatial/cold/granshear1t"
    [ -f "$work/sp/speed.md" ] && [ -f "$work/sp/speed-cache.json" ] || fail "no speed.md or cache"
    "$py" "$speed" "$gs" "$real_lmp" "$work/sp" $speed_slice > "$work/out" 2>&1
    rc=$?; expect 0
    grep -q "speed: \[" "$work/out" && fail "a cached row was measured again"
    has "| periodic | 1,024 | spatial | cold | 2,000 |"
    ;;
  disagree)  # compared and disagreed: 1, not 3; every row a failure, none crashed
    REAL_LMP="$real_lmp" "$py" "$all" "$gs" "$fake/wrong_damping.sh" "$work/o" 32 \
      --cases trajectory,forces > "$work/out" 2>&1
    rc=$?; expect 1
    has "trajectory (compare_trajectory.py): disagreed"
    has "forces (compare_forces.py): disagreed"
    has "0 passed, 28 failed, 0 info"
    grep -q "crashed" "$work/out" && fail "a disagreement reported as a crash"
    [ "$(grep -c '| \*\*FAIL\*\* |' "$work/o/comparison.md")" = 28 ] || fail "comparison.md: not 28 **FAIL** rows"
    ;;
  *) echo "harness_test.sh: unknown mode $mode" >&2; exit 2 ;;
esac
echo "harness test $mode passed"
