#!/usr/bin/env bash
# The study machinery of issue 6 end to end on a tiny study: two --task slices together run
# every task once; a rerun redoes nothing; `mpirun -n 2` splits the same study over two ranks;
# report.py merges into tables, figures and report.md; combine_sizes.py refuses too few sizes;
# bad study input is refused naming the key.
# usage: study_test.sh GRANSHEAR SOURCE_DIR WORKDIR
set -euo pipefail
gs=$1 src=$2 work=$3
py=/usr/bin/python3
study=$src/validation/paper/study.py
rm -rf "$work" && mkdir -p "$work"
cat > "$work/tiny.toml" <<'TOML'
[study]
seed = 10
realizations = 2
N0 = [32, 48]
[flow_curve]
rates = [1e-2, 5e-3, 2e-3, 1e-3]
transient = 1.0
window = 2.0
[constant_force]
t_max = 600
stop_window = 200
flow_strain = 1.0
stresses = [2e-4, 5e-3]
[overshoot]
N0 = [32]
phi = [0.85]
strain = 0.3
rate = 1e-2
TOML
fail() { echo "FAIL: $*" >&2; exit 1; }
total=$($py "$study" "$work/tiny.toml" -o "$work/a" --list | wc -l)
[ "$total" = 28 ] || fail "expected 28 tasks, listed $total"
$py "$study" "$work/tiny.toml" -o "$work/a" --granshear "$gs" --task 0/2 --jobs 2 > "$work/s0.log" \
  2> "$work/s0.err"
# Progress on stderr: one line per finished task, with the time left once a run has finished.
[ "$(grep -c "tasks done, .* elapsed" "$work/s0.err")" = "$(grep -c "^\[" "$work/s0.log")" ] \
  || fail "not one progress line per task: $(cat "$work/s0.err")"
grep -q "14/14 tasks done, .* about 0:00:00 left" "$work/s0.err" || fail "no ETA: $(cat "$work/s0.err")"
$py "$study" "$work/tiny.toml" -o "$work/a" --granshear "$gs" --task 1/2 --jobs 2 > "$work/s1.log"
ran=$(cat "$work/s0.log" "$work/s1.log" | grep -c ": ran$")
[ "$ran" = "$total" ] || fail "two slices ran $ran of $total tasks"
n=$(find "$work/a/runs" -name summary.json | wc -l)
[ "$n" = "$total" ] || fail "$n run directories complete, expected $total"
$py "$study" "$work/tiny.toml" -o "$work/a" --granshear "$gs" > "$work/again.log"
grep -q ": ran$" "$work/again.log" && fail "a rerun redid finished runs"
mpirun --allow-run-as-root --oversubscribe -n 2 $py "$study" "$work/tiny.toml" -o "$work/m" \
  --granshear "$gs" > "$work/mpi.log"
grep -q "slice 0/2" "$work/mpi.log" && grep -q "slice 1/2" "$work/mpi.log" || fail "mpirun did not split"
n=$(find "$work/m/runs" -name summary.json | wc -l)
[ "$n" = "$total" ] || fail "mpirun: $n of $total runs complete"
$py "$src/validation/paper/report.py" "$work/a" > "$work/report.log"
grep -q "flow curve 16/16, constant force 8/8, overshoot 4/4" "$work/a/report/report.md" \
  || fail "report does not count every run"
for f in fig1_flow_curve.png fig2_strain_under_force.png fig5_protocols.png fig6_overshoot.png \
         flow_curve.csv constant_force.csv overshoot.csv; do
  [ -s "$work/a/report/$f" ] || fail "report wrote no $f"
done
# Two sizes are too few for a size fit: combine_sizes.py says so instead of fitting noise.
if $py "$src/validation/paper/combine_sizes.py" "$work/a/report" 2> "$work/combine.err"; then
  fail "combine_sizes.py fitted 2 sizes"
fi
grep -q "at least 4" "$work/combine.err" || fail "combine_sizes.py: $(cat "$work/combine.err")"
sed 's/realizations = 2/realizations = 0/' "$work/tiny.toml" > "$work/bad.toml"
if $py "$study" "$work/bad.toml" -o "$work/b" --list 2> "$work/bad.err"; then fail "accepted realizations = 0"; fi
grep -q "realizations" "$work/bad.err" && grep -q "allowed" "$work/bad.err" || fail "unclear error: $(cat "$work/bad.err")"
# Scenes are checked against `granshear scene --schema`: a misspelt key is refused by name.
echo '{"run": {"sample_evry": 10}}' > "$work/typo.json"
if $py "$src/validation/schema/scene_schema.py" "$gs" "$work/typo.json" 2> "$work/typo.err"; then
  fail "scene_schema.py accepted sample_evry"
fi
grep -q "\[run\] sample_evry is not a known key" "$work/typo.err" || fail "typo: $(cat "$work/typo.err")"
echo "study test passed"
