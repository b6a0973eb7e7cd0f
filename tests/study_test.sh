#!/usr/bin/env bash
# The study machinery of issue 6 end to end on a tiny study: two --task slices together run
# every task once; a rerun redoes nothing (the mpirun task farm: study_farm_test.sh);
# report.py merges into tables, figures and report.md; combine_sizes.py refuses too few sizes;
# bad study input is refused up front (exit 2, one line naming file, key, value and what is
# allowed, OUT not created); runs and packings are cached by content and results version (a
# changed seed or dt reruns and prepares anew, an unchanged study is done before, a granshear
# with another results version reuses nothing); every file study.py writes is written atomically.
# The commands import granshear.paper from PYTHONPATH (build/python).
# usage: study_test.sh GRANSHEAR SOURCE_DIR WORKDIR
set -euo pipefail
gs=$1 src=$2 work=$3
py=/usr/bin/python3
study=$src/validation/paper/study.py
rm -rf "$work" && mkdir -p "$work"
cp "$src/tests/studies/tiny.toml" "$work/tiny.toml"
fail() { echo "FAIL: $*" >&2; exit 1; }
total=$($py "$study" "$work/tiny.toml" -o "$work/a" --granshear "$gs" --list | wc -l)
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
$py "$src/validation/paper/report.py" "$work/a" > "$work/report.log"
grep -q "flow curve 16/16, constant force 8/8, overshoot 4/4" "$work/a/report/report.md" \
  || fail "report does not count every run"
for f in fig1_flow_curve.png fig2_strain_under_force.png fig5_protocols.png fig6_overshoot.png \
         flow_curve.csv constant_force.csv overshoot.csv; do
  [ -s "$work/a/report/$f" ] || fail "report wrote no $f"
done
[ -s "$work/a/report/fits.csv" ] || fail "report wrote no fits.csv"
# One run directory drawn (plot_run.py): stresses, velocity profile, energies, budget.
one_run=$(dirname "$(find "$work/a/runs" -name summary.json | head -1)")
$py "$src/validation/paper/plot_run.py" "$one_run" -o "$work/run.png" > /dev/null \
  && [ -s "$work/run.png" ] || fail "plot_run.py drew nothing for $one_run"
# Per-run records (records.py): the report made from the records alone is the same report.
recs=$work/a/report/records.jsonl
[ "$(wc -l < "$recs")" = $((total + 1)) ] || fail "records: $(wc -l < "$recs") lines for $total runs"
grep -q "Study file SHA-256 $(sha256sum "$work/tiny.toml" | cut -c1-64)" "$work/a/report/report.md" \
  || fail "report.md does not state the study file's SHA-256"
mkdir -p "$work/from_records" && cp "$recs" "$work/from_records/"
$py "$src/validation/paper/report.py" "$work/from_records/records.jsonl" > /dev/null
diff <(sed 1d "$work/a/report/report.md") <(sed 1d "$work/from_records/report.md") \
  || fail "the report from the records alone differs"
# Row by row within combined errors (compare_tables.py): a report against itself passes.
$py "$src/validation/paper/compare_tables.py" "$work/a/report" "$work/from_records" \
  | grep -q "PASS: .* largest |z| 0.0" || fail "compare_tables.py: a report differs from itself"
# A slice's records accumulate: records of runs no longer in OUT are kept.
mkdir -p "$work/slice" && cp "$work/a/study.json" "$work/slice/" && mkdir -p "$work/slice/runs"
$py "$src/validation/paper/records.py" "$work/slice" "$work/from_records/records.jsonl" \
  | grep -q "0 runs from .*, $total kept, 0 dropped" || fail "records of earlier slices not kept"
# The reproduction check: recorded runs rerun bit for bit; a changed number, another results
# version and a changed scene are each caught.
$py "$src/validation/paper/reproduce.py" "$recs" --granshear "$gs" --per-kind 1 \
  --json "$work/repro.json" > "$work/repro.log" || fail "reproduce: $(cat "$work/repro.log")"
grep -q "PASS: 3 of 3" "$work/repro.log" || fail "reproduce: $(cat "$work/repro.log")"
# Pinned prefixes (what ctest's paper_reproduce_* check): pinned after a whole rerun, checked bit
# for bit, and a changed pin is caught.
$py "$src/validation/paper/reproduce.py" "$recs" --granshear "$gs" --per-kind 1 --pin 200 \
  --pinned "$work/pinned.json" > "$work/pin.log" || fail "pin: $(cat "$work/pin.log")"
$py "$src/validation/paper/reproduce.py" "$recs" --granshear "$gs" --pinned "$work/pinned.json" \
  > "$work/pinned.log" || fail "pinned: $(cat "$work/pinned.log")"
grep -q "PASS: 3 of 3 .* over their pinned prefix" "$work/pinned.log" || fail "pinned: $(cat "$work/pinned.log")"
sed '0,/"final_sha256": "./s//"final_sha256": "x/' "$work/pinned.json" > "$work/pinned_bad.json"
rc=0
$py "$src/validation/paper/reproduce.py" "$recs" --granshear "$gs" --pinned "$work/pinned_bad.json" \
  > "$work/pinned.log" || rc=$?
[ "$rc" = 1 ] && grep -q "first 200 steps DIFFER: final_sha256" "$work/pinned.log" \
  || fail "a changed pin not caught (exit $rc): $(cat "$work/pinned.log")"
task=$(sed -n 2p "$recs" | $py -c 'import json,sys; print(json.load(sys.stdin)["task"])')
$py - "$recs" "$work/tampered.jsonl" <<'PY'
import json, math, sys
lines = [json.loads(x) for x in open(sys.argv[1])]
n = lines[1]["numbers"]
k = next(k for k, v in n.items() if isinstance(v, float))
n[k] = math.nextafter(n[k], math.inf)  # one ulp
open(sys.argv[2], "w").write("".join(json.dumps(x) + "\n" for x in lines))
PY
caught() {  # caught WHAT RECORDS GRANSHEAR PATTERN: reproduce.py exits 1 saying PATTERN
  local rc=0
  $py "$src/validation/paper/reproduce.py" "$2" --granshear "$3" --task "$task" \
    > "$work/repro.log" || rc=$?
  [ "$rc" = 1 ] && grep -q "$4" "$work/repro.log" || fail "$1 not caught (exit $rc): $(cat "$work/repro.log")"
}
caught "one ulp" "$work/tampered.jsonl" "$gs" "$task: DIFFERS: numbers"
printf '#!/usr/bin/env bash\nif [ "$1" = --version ]; then echo "granshear (commit test, results version 99)"; exit 0; fi\nexec "%s" "$@"\n' "$gs" > "$work/granshear_v99"
chmod +x "$work/granshear_v99"
caught "another results version" "$recs" "$work/granshear_v99" "renew the records"
sed '2s/"scene_sha256": "[0-9a-f]*"/"scene_sha256": "00"/' "$recs" > "$work/scene.jsonl"
caught "a changed scene" "$work/scene.jsonl" "$gs" "scene text: SHA-256 recorded 00"
# Two sizes are too few for a size fit: combine_sizes.py says so instead of fitting noise.
if $py "$src/validation/paper/combine_sizes.py" "$work/a/report" 2> "$work/combine.err"; then
  fail "combine_sizes.py fitted 2 sizes"
fi
grep -q "at least 4" "$work/combine.err" || fail "combine_sizes.py: $(cat "$work/combine.err")"
sed 's/realizations = 2/realizations = 0/' "$work/tiny.toml" > "$work/bad.toml"
if $py "$study" "$work/bad.toml" -o "$work/b" --granshear "$gs" --list 2> "$work/bad.err"; then
  fail "accepted realizations = 0"
fi
grep -q "realizations" "$work/bad.err" && grep -q "allowed" "$work/bad.err" || fail "unclear error: $(cat "$work/bad.err")"

# Bad input of any kind: exit 2, one line on stderr with the given pattern, no traceback, OUT
# not created. refused NAME PATTERN STUDY [OPTIONS...]
refused() {
  local what=$1 pattern=$2 file=$3 rc=0
  shift 3
  rm -rf "$work/bad_out"
  $py "$study" "$file" -o "$work/bad_out" --granshear "$gs" "$@" > /dev/null 2> "$work/bad.err" || rc=$?
  [ "$rc" = 2 ] || fail "$what: exit $rc, expected 2: $(cat "$work/bad.err")"
  [ "$(wc -l < "$work/bad.err")" = 1 ] || fail "$what: not one line: $(cat "$work/bad.err")"
  grep -q Traceback "$work/bad.err" && fail "$what: traceback"
  grep -qF -- "$pattern" "$work/bad.err" || fail "$what: no '$pattern' in: $(cat "$work/bad.err")"
  [ ! -e "$work/bad_out" ] || fail "$what: created OUT"
}
bad() { printf '%b' "$2" > "$work/$1.toml"; echo "$work/$1.toml"; }
refused "wrong type" 'seed_str.toml: study.seed = "10": allowed an integer in [0, ' \
  "$(bad seed_str '[study]\nseed = "10"\n')"
refused "constraint string" 'overshoot.constraint = "yes": allowed a list of distinct booleans' \
  "$(bad constraint '[overshoot]\nphi = [0.85]\nconstraint = "yes"\n')"
refused "unknown key" 'flow_curve.ratez = [0.01]: unknown key; allowed keys of [flow_curve]: rates' \
  "$(bad ratez '[flow_curve]\nratez = [1e-2]\n')"
refused "unknown table" '[flow]: unknown table' "$(bad table '[flow]\nrates = [1e-2]\n')"
refused "scalar for a list" 'study.N0 = 32: allowed a list' "$(bad n0 '[study]\nN0 = 32\n')"
refused "nan" 'study.dt = nan: allowed a number in (0, 10]' "$(bad nan '[study]\ndt = nan\n')"
refused "scene range" 'flow_curve.rates = [0.01, 20.0]: allowed a list of distinct numbers in (0, 10]; 20.0 is not' \
  "$(bad rate '[flow_curve]\nrates = [1e-2, 20.0]\n')"
refused "twice" '0.01 is given twice' "$(bad twice '[flow_curve]\nrates = [1e-2, 0.01]\n')"
refused "transient of no rate" 'flow_curve.transient_at."0.002" = 40.0: not a rate of flow_curve.rates; allowed 0.01, 0.001' \
  "$(bad tr_rate '[flow_curve]\nrates = [1e-2, 1e-3]\ntransient_at = { "0.002" = 40.0 }\n')"
refused "negative transient" 'flow_curve.transient_at.1e-3 = -1.0: allowed a number >= 0' \
  "$(bad tr_neg '[flow_curve]\nrates = [1e-2, 1e-3]\ntransient_at = { "1e-3" = -1.0 }\n')"
refused "invalid TOML" 'invalid TOML' "$(bad toml '[study\n')"
refused "missing file" 'nothing.toml: cannot read' "$work/nothing.toml"
touch "$work/a_file"
rc=0
$py "$study" "$work/tiny.toml" -o "$work/a_file" --granshear "$gs" 2> "$work/bad.err" || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l < "$work/bad.err")" = 1 ] \
  && grep -q "a_file: exists and is not a directory" "$work/bad.err" || fail "OUT a file: $(cat "$work/bad.err")"

# The cache: one run, keyed by its result-changing scene and the results version.
cat > "$work/one.toml" <<'TOML'
[study]
seed = 10
realizations = 1
N0 = [32]
[flow_curve]
rates = [1e-2]
transient = 1.0
window = 2.0
TOML
rel=flow_curve/N32/rate0.01/r0
one() {  # one STUDY [OPTIONS...]: run STUDY into $work/c, log in $work/c.log, stderr $work/c.err
  local file=$1
  shift
  $py "$study" "$file" -o "$work/c" --granshear "$gs" "$@" > "$work/c.log" 2> "$work/c.err" \
    || fail "$file: exit $?: $(cat "$work/c.err")"
}
run_of() {  # the summary.json of $rel in the study recorded in $work/c
  $py -c 'import json, sys; j = json.load(open(sys.argv[1])); print(j["cache"]["runs"][sys.argv[2]]["run"])' \
    "$work/c/study.json" "$rel" | sed "s|^|$work/c/runs/|; s|$|/summary.json|"
}
packed_seed() { $py -c 'import json, sys; print(json.load(open(sys.argv[1]))["provenance"]["seed"])' "$(run_of)"; }
packings() { find "$work/c/packings" -name '*.data' ! -name '.*' | wc -l; }
one "$work/one.toml"
grep -q "$rel: ran$" "$work/c.log" || fail "first run: $(cat "$work/c.log")"
one "$work/one.toml"
grep -q "$rel: done before$" "$work/c.log" || fail "unchanged study not done before: $(cat "$work/c.log")"
sed 's/seed = 10/seed = 11/' "$work/one.toml" > "$work/seed11.toml"
one "$work/seed11.toml"
grep -q "$rel: ran$" "$work/c.log" || fail "changed seed: not rerun: $(cat "$work/c.log")"
[ "$(packings)" = 2 ] || fail "changed seed: $(packings) packings, expected a new one"
[ "$(packed_seed)" = 11 ] || fail "changed seed: the run started from a packing of seed $(packed_seed)"
cmp -s "$work/seed11.toml" "$work/c/study.toml" || fail "study.toml is not the study run"
grep -q "held another study: its record is kept in" "$work/c.err" || fail "no note: $(cat "$work/c.err")"
cmp -s "$work/one.toml" "$(grep -l 'seed = 10' "$work"/c/studies/*/study.toml)" \
  || fail "the earlier study's record is not kept"
one "$work/one.toml"
grep -q "$rel: done before$" "$work/c.log" || fail "seed 10 again: not done before: $(cat "$work/c.log")"
[ "$(packed_seed)" = 10 ] || fail "seed 10 again: report would read seed $(packed_seed)"
sed 's/^N0 = \[32\]/N0 = [32]\ndt = 0.04/' "$work/one.toml" > "$work/dt.toml"
one "$work/dt.toml"
grep -q "$rel: ran$" "$work/c.log" || fail "changed dt: not rerun: $(cat "$work/c.log")"
[ "$(packings)" = 3 ] || fail "changed dt: $(packings) packings"
# Another results version (a granshear that says so): nothing cached is reused.
cat > "$work/granshear_v99" <<SH
#!/usr/bin/env bash
if [ "\$1" = --version ]; then echo "granshear 0.1.0 (commit test, results version 99)"; exit 0; fi
exec "$gs" "\$@"
SH
cat > "$work/granshear_none" <<SH
#!/usr/bin/env bash
if [ "\$1" = --version ]; then echo "granshear 0.0.9 (commit test)"; exit 0; fi
exec "$gs" "\$@"
SH
chmod +x "$work/granshear_v99" "$work/granshear_none"
one "$work/one.toml" --granshear "$work/granshear_v99"
grep -q "$rel: ran$" "$work/c.log" || fail "results version 99: not rerun: $(cat "$work/c.log")"
[ "$(packings)" = 4 ] || fail "results version 99: $(packings) packings, expected a new one"
refused "no results version" 'no results version' "$work/one.toml" --granshear "$work/granshear_none"
[ -z "$(find "$work/c" -name '.*' ! -name .granshear-run)" ] ||
  fail "temporaries left: $(find "$work/c" -name '.*' ! -name .granshear-run)"
# Atomic writes: every file the study machinery writes goes through granshear.files.atomic_write
# (a temporary in the same directory, fsynced, renamed; tests/python/test_paper_study.py kills
# one before its rename).
lib=$src/src/python/granshear/paper
if grep -nE '(^|[^a-z_.])open\([^)]*"[wax]|json\.dump\(|copyfile' "$study" "$lib"/{spec,tasks,cache,farm,records}.py; then
  fail "a write not through atomic_write"
fi
echo "study test passed"
