#!/usr/bin/env bash
# End-to-end tests of the granshear command line: bad input exits 2 with one line naming the
# key and writes nothing; prepare/run/--from work; SIGINT checkpoints and --resume completes.
# usage: cli_test.sh path/to/granshear
set -u
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0
check() { # name, condition...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
expect_refusal() { # name, pattern, args...
  local name=$1 pattern=$2; shift 2
  "$bin" "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  check "$name: exit status 2 (got $rc)" test "$rc" -eq 2
  check "$name: one line on stderr" test "$(wc -l < "$work/err")" -eq 1
  check "$name: message names '$pattern'" grep -q -- "$pattern" "$work/err"
}

"$bin" scene --default > "$work/default.toml"
check "scene --default prints the paper's N0" grep -q "N0 = 1024" "$work/default.toml"
"$bin" scene "$work/default.toml" > "$work/full.toml"
check "scene FILE fills in defaults" grep -q "bin_width" "$work/full.toml"
# scene applies prepare's rules, not only each key's range: N0 = 2 is in [packing] N0's range
# but gives a box too small for the engine at phi 0.85, and scene refuses it as run does.
printf '[packing]\nN0 = 2\n' > "$work/n2.toml"
expect_refusal "scene: N0 too small for the engine" "N0 >= 9" scene "$work/n2.toml"
expect_refusal "run: the same N0" "N0 >= 9" run "$work/n2.toml" -o "$work/never"

printf '[packing]\nN0 = 1\n' > "$work/bad.toml"
expect_refusal "N0 below range" "N0" run "$work/bad.toml" -o "$work/never"
check "nothing written for a bad scene" test ! -e "$work/never"
printf '[run]\nsample_evry = 3\n' > "$work/typo.toml"
expect_refusal "unknown key" "sample_evry is not a known key" run "$work/typo.toml" -o "$work/never"
expect_refusal "missing scene" "cannot read" run "$work/none.toml" -o "$work/never"
printf 'not a data file\n' > "$work/bad.data"
printf '[packing]\nN0 = 64\n[run]\nstrain = 0.01\n' > "$work/small.toml"
expect_refusal "malformed packing" "bad.data" run "$work/small.toml" --from "$work/bad.data" -o "$work/never"
printf '[packing]\nN0 = 64\n[interaction]\ndamping = 10\n' > "$work/stiff.toml"
expect_refusal "unstable dt" "stability bound" run "$work/stiff.toml" -o "$work/never"
check "nothing written for refused runs" test ! -e "$work/never"

"$bin" prepare "$work/small.toml" -o "$work/p.data" > /dev/null
check "prepare writes a data file" grep -q "Atoms # sphere" "$work/p.data"
"$bin" run "$work/small.toml" --from "$work/p.data" -o "$work/r1" > /dev/null
check "run --from completes" grep -q '"status": "complete"' "$work/r1/summary.json"
# A relative --from is recorded one way in both files: the absolute path scene.toml holds.
abs_bin=$(realpath "$bin")
(cd "$work" && "$abs_bin" run small.toml --from p.data -o rrel > /dev/null 2>&1)
/usr/bin/python3 - "$work/rrel" "$work/p.data" <<'PY' > "$work/rrel.check"
import json, sys, tomllib
summary = json.load(open(sys.argv[1] + "/summary.json"))
scene = tomllib.load(open(sys.argv[1] + "/scene.toml", "rb"))
print(summary["provenance"]["from"] == scene["packing"]["from"] == sys.argv[2])
PY
check "run --from rel: summary.json and scene.toml record one absolute path" grep -qx True "$work/rrel.check"

# A long run stopped by SIGINT leaves a checkpoint and an interrupted summary; --resume finishes.
printf '[packing]\nN0 = 256\n[run]\nstrain = 20.0\ncheckpoint_every = 1000\n' > "$work/long.toml"
"$bin" run "$work/long.toml" -o "$work/r2" > "$work/r2.log" 2>&1 &
pid=$!
for _ in $(seq 1 100); do [ -e "$work/r2/packing.data" ] && break; sleep 0.1; done
sleep 0.5
kill -INT "$pid"
wait "$pid"
rc=$?
check "SIGINT exits 130 (got $rc)" test "$rc" -eq 130
check "SIGINT leaves a checkpoint" test -e "$work/r2/checkpoint.txt"
check "SIGINT marks the summary interrupted" grep -q '"status": "interrupted"' "$work/r2/summary.json"
"$bin" run --resume "$work/r2" > /dev/null 2>&1 &
pid=$!
sleep 0.5
kill -TERM "$pid"
wait "$pid"
rc=$?
check "SIGTERM during a resumed run exits 130 (got $rc)" test "$rc" -eq 130
ls -A "$work/r2" | grep '^\.' | grep -qv '^\.granshear-run$'
check "no temporary files left" test $? -ne 0

# Outputs that cannot hurt (issue 10): refused before any work when they name a directory, a
# device, a symlink or the input; '-' is standard output; a planted temporary is never followed.
"$bin" forces "$work/p.data" -o - > "$work/stdout.json" 2> /dev/null
check "forces -o - writes JSON to stdout" grep -q '"potential_energy"' "$work/stdout.json"
check "forces JSON keeps atom ids and units" grep -q '"units"' "$work/stdout.json"
# A periodic scene (issue 23 §2): prepare needs no shear mode or run length; run needs a time.
printf '[packing]\nN0 = 64\nwalls = false\n' > "$work/periodic.toml"
"$bin" prepare "$work/periodic.toml" -o "$work/periodic.data" > /dev/null 2>&1
check "prepare of a periodic scene needs no mode or time" grep -q "Atoms # sphere" "$work/periodic.data"
expect_refusal "run of a periodic scene without a time" "time is required" run "$work/periodic.toml" -o "$work/never"
# A discriminating state (issue 23 §2): written, and its per-disk forces catch the force law.
"$bin" test-state "$work/small.toml" -o "$work/state.data" > "$work/state.out" 2>&1
check "test-state writes a data file" grep -q "Velocities" "$work/state.data"
check "test-state reports what it catches" grep -q "k_geometric .*caught" "$work/state.out"
expect_refusal "test-state --jitter out of range" "allowed (0, 0.5]" test-state --jitter 3 -o "$work/never"
check "test-state refuses its options before printing a plan" test ! -s "$work/out"
# Integers are read exactly from their text: CLI11 alone read 2^64 as the seed 2^64 − 1.
expect_refusal "demo --seed 2^64" "2^64 - 1\], got 18446744073709551616" demo --seed 18446744073709551616
expect_refusal "demo --seed -1" "got -1" demo --seed -1
expect_refusal "demo --n 1e3 (not an integer)" "--n: must be an integer in .2, 100000000., got 1e3" demo --n 1e3
expect_refusal "test-state --near-contact beyond int" "got 99999999999" test-state --near-contact 99999999999 -o "$work/never"
expect_refusal "check --reference-max beyond long" "--reference-max" check "$work/default.toml" --reference-max 99999999999999999999
check "nothing written for refused integers" test ! -e "$work/never"
# Bounds are printed the short way (issue 25 §4): an end without bound is none, never DBL_MAX's
# 309 digits (CLI11's own validators printed "0.000000 to 179769313486231570814527...").
short_numbers() { # name: the last refusal holds no run of 20 digits and no "inf"
  check "$1: short numbers ($(cat "$work/err"))" bash -c "! grep -qE '[0-9]{20}|\binf\b' '$work/err'"
}
expect_refusal "demo --dt -1" "--dt: -1 is out of range: allowed > 0" demo --dt -1
short_numbers "demo --dt -1"
expect_refusal "demo --phi 5" "--phi: 5 is out of range: allowed \[0.01, 2\]" demo --phi 5
short_numbers "demo --phi 5"
expect_refusal "check --half-step-dt 0" "--half-step-dt: 0 is out of range: allowed > 0" check "$work/default.toml" --half-step-dt 0
short_numbers "check --half-step-dt 0"
expect_refusal "test-state --speed 2" "--speed 2: allowed \[0, 1\]" test-state --speed 2 -o "$work/never"
short_numbers "test-state --speed 2"
expect_refusal "demo --seed -1 (range)" "--seed: must be an integer in \[0, 2^64 - 1\]" demo --seed -1
short_numbers "demo --seed -1"
for kv in "interaction epsilon -1" "interaction damping -1e308" "run average_from -5e-324" \
  "packing seed -1" "run time -0.0" "run strain 1e308" \
  "packing force_tolerance 5e-324" "interaction mass 5e-324" "run dt 5e-324"; do
  set -- $kv
  printf '[%s]\n%s = %s\n' "$1" "$2" "$3" > "$work/extreme.toml"
  expect_refusal "[$1] $2 = $3" "\[$1\] $2 = " run "$work/extreme.toml" -o "$work/never"
  short_numbers "[$1] $2 = $3"
done
check "nothing written for refused extremes" test ! -e "$work/never"
# OMP_NUM_THREADS is validated: OpenMP alone ran 99999999999 as 1215752191 threads.
OMP_NUM_THREADS=99999999999 expect_refusal "OMP_NUM_THREADS too large" 'OMP_NUM_THREADS = "99999999999": allowed a whole number in .1, 1024.' demo --n 16 --steps 1
# (libgomp itself warns about text on stderr before granshear starts: not one line here)
OMP_NUM_THREADS=two "$bin" run "$work/small.toml" -o "$work/never" > /dev/null 2> "$work/err"
rc=$?
check "OMP_NUM_THREADS not a number: exit 2 (got $rc)" test "$rc" -eq 2
check "OMP_NUM_THREADS not a number: named" grep -q 'OMP_NUM_THREADS = "two"' "$work/err"
check "nothing written for a refused thread count" test ! -e "$work/never"
# A dangling -o link is named as such (creating the directory failed with "File exists").
ln -s "$work/nowhere/at/all" "$work/dangling"
expect_refusal "run -o a dangling link" "is a symbolic link to a path that does not exist" run "$work/small.toml" -o "$work/dangling"
check "nothing made through the dangling link" test ! -e "$work/nowhere"
OMP_NUM_THREADS=2,1 "$bin" demo --n 16 --steps 1 > /dev/null 2>&1
rc=$?
check "OMP_NUM_THREADS as a list is judged by its first count (exit $rc)" test "$rc" -eq 0
# A gate that cannot be fooled (issue 22): at a prepared (force-balanced) packing, all-zero forces
# and granshear's own forces alike are "not judged" (2), never agreed; with the virial they are.
/usr/bin/python3 - "$work/stdout.json" "$work" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
rows = list(zip(j["id"], j["fx"], j["fy"]))
open(sys.argv[2] + "/zero.csv", "w").write("id,fx,fy\n" + "".join(f"{i},0,0\n" for i, _, _ in rows))
open(sys.argv[2] + "/own.csv", "w").write("id,fx,fy\n" + "".join(f"{i},{x!r},{y!r}\n" for i, x, y in rows))
v = j["virial_all"]
open(sys.argv[2] + "/virial.csv", "w").write(f"virial_xx,virial_xy\n{v['xx']!r},{v['xy']!r}\n")
open(sys.argv[2] + "/zero_virial.csv", "w").write("virial_xx,virial_xy\n0,0\n")
PY
for f in zero own; do
  "$bin" check "$work/p.data" --forces "$work/$f.csv" --json "$work/$f.json" > "$work/$f.out" 2>&1
  rc=$?
  check "check: $f forces at a quenched packing are not judged (exit $rc)" test "$rc" -eq 2
  check "check: $f: the verdict says why" grep -q "force-balanced" "$work/$f.out"
  check "check: $f: JSON not_judged" grep -q '"verdict": "not_judged"' "$work/$f.json"
done
"$bin" check "$work/p.data" --forces "$work/own.csv" --values "$work/virial.csv" > "$work/virial.out" 2>&1
rc=$?
check "check: own forces with the virial agree (exit $rc)" test "$rc" -eq 0
"$bin" check "$work/p.data" --forces "$work/zero.csv" --values "$work/zero_virial.csv" > /dev/null 2>&1
rc=$?
check "check: a code answering zero for all disagrees on its virial (exit $rc)" test "$rc" -eq 1
# Output lost to a full device is a failure naming the cause, 1 as for any file, never 0; for
# check (whose 1 is "disagree") an agreeing verdict that could not be delivered is not judged, 2.
full_device() { # name, expected status, args...
  local name=$1 want=$2; shift 2
  "$bin" "$@" > /dev/full 2> "$work/err"
  local rc=$?
  check "$name > /dev/full: exit $want (got $rc)" test "$rc" -eq "$want"
  check "$name > /dev/full: names the failed write" grep -q "writing standard output failed" "$work/err"
}
full_device "scene --schema" 1 scene --schema
full_device "scene --default" 1 scene --default
full_device "scene FILE" 1 scene "$work/default.toml"
full_device "outputs" 1 outputs
full_device "--version" 1 --version
full_device "check (agree, table on stdout)" 2 check "$work/p.data" --forces "$work/own.csv" --values "$work/virial.csv"
# The hostile-input pass: "+-0.5" was read as -0.5 ("out of range"); integers beyond 64 bits.
expect_refusal "a real option of '+-'" "+-0.5 is not a number" check "$work/p.data" --half-step-dt +-0.5
expect_refusal "an integer option of 2^64" "must be an integer in" demo --seed 18446744073709551616
expect_refusal "an integer option of -2^63-1" "must be an integer in" check "$work/p.data" --reference-max -9223372036854775809
# The hostile-input pass: the other writers to standard output (each already failed, kept).
full_device "check --json -" 2 check "$work/p.data" --forces "$work/own.csv" --values "$work/virial.csv" --json -
full_device "forces -o -" 1 forces "$work/p.data" -o -
full_device "--help" 1 --help
full_device "run -o DIR (its plan and done lines)" 1 run "$work/small.toml" -o "$work/full_run"
# A values table naming a column twice is refused: which one would count is no one's guess.
{ head -1 "$work/virial.csv" | sed 's/$/,virial_xx/'; tail -1 "$work/virial.csv" | sed 's/$/,0/'; } > "$work/twice.csv"
expect_refusal "check: a values column twice" "column 'virial_xx' appears twice" check "$work/p.data" --forces "$work/own.csv" --values "$work/twice.csv"
sed '1s/fy$/fx/' "$work/own.csv" > "$work/twice_forces.csv"
expect_refusal "check: a forces column twice" "column 'fx' appears twice" check "$work/p.data" --forces "$work/twice_forces.csv"
"$bin" prepare "$work/small.toml" -o - > "$work/stdout.data" 2> /dev/null
check "prepare -o - writes the data file to stdout" grep -q "Atoms # sphere" "$work/stdout.data"
expect_refusal "output is a directory" "is a directory" forces "$work/p.data" -o "$work"
expect_refusal "output is the input" "is the input file" forces "$work/p.data" -o "$work/p.data"
expect_refusal "output is a device" "is a symbolic link" forces "$work/p.data" -o /dev/stdout
ln -s "$work/victim" "$work/link.json"
expect_refusal "output is a symlink" "is a symbolic link" forces "$work/p.data" -o "$work/link.json"
check "nothing written through the symlink" test ! -e "$work/victim"
expect_refusal "output directory missing" "does not exist" forces "$work/p.data" -o "$work/no/f.json"
check "/dev/stdout is still a link" test -L /dev/stdout
echo precious > "$work/victim2"
ln -s "$work/victim2" "$work/.f.json.XXXXXX"
"$bin" forces "$work/p.data" -o "$work/f.json" > /dev/null
check "a planted temporary name is not followed" grep -q precious "$work/victim2"

# Provenance of a run from a packing file: its seed and SHA-256, not the scene's seed.
printf '[packing]\nN0 = 64\nseed = 77\n[run]\nstrain = 0.01\n' > "$work/seed77.toml"
"$bin" prepare "$work/seed77.toml" -o "$work/p77.data" > /dev/null
"$bin" run "$work/small.toml" --from "$work/p77.data" -o "$work/r77" > /dev/null
sha=$(sha256sum "$work/p77.data" | cut -d' ' -f1)
check "scene.toml records the packing's seed" grep -q '^seed = 77' "$work/r77/scene.toml"
check "scene.toml records the packing's SHA-256" grep -q "from_sha256 = '$sha'" "$work/r77/scene.toml"
check "summary.json records the packing's SHA-256" grep -q "\"sha256\": \"$sha\"" "$work/r77/summary.json"
sed "s/^from_sha256 = .*/from_sha256 = '0000'/" "$work/r77/scene.toml" > "$work/wrongsha.toml"
expect_refusal "a packing whose SHA-256 differs" "from_sha256" run "$work/wrongsha.toml" -o "$work/never2"
# Another code's numbering of types, mapped with --role.
awk 'BEGIN { s = 0 } /^Atoms/ { s = 1 } /^Velocities/ { s = 0 }
     s && NF == 10 { $2 = $2 + 10 } { print }' "$work/p77.data" | sed '1s/.*/foreign/' \
  | sed 's/^6 atom types/16 atom types/' > "$work/foreign.data"
expect_refusal "unmapped types" "has no role" run "$work/small.toml" --from "$work/foreign.data" -o "$work/never3"
"$bin" run "$work/small.toml" --from "$work/foreign.data" --role bulk=11,12 --role bottom=13,14 \
  --role top=15,16 -o "$work/rf" > /dev/null 2>&1
check "--role maps another numbering" grep -q '"status": "complete"' "$work/rf/summary.json"
check "a file without a seed records none" grep -q '"seed": null' "$work/rf/summary.json"

# check: outputs refused without writing, special files refused without hanging, option ranges.
"$bin" forces "$work/p.data" -o "$work/pf.json" > /dev/null
awk '{ print }' "$work/p.data" > "$work/copy.data"
printf 'id,fx,fy\n' > "$work/forces.csv"
cp "$work/copy.data" "$work/copy.orig"
expect_refusal "check --json naming the input" "is the input file" check "$work/copy.data" --forces "$work/forces.csv" --json "$work/copy.data"
check "the input is left as it was" cmp -s "$work/copy.data" "$work/copy.orig"
expect_refusal "check --json and --junit one file" "same file" check "$work/copy.data" --json "$work/v.json" --junit "$work/./v.json"
check "nothing written for refused outputs" test ! -e "$work/v.json"
expect_refusal "check --half-step-dt nan" "half-step-dt" check "$work/copy.data" --half-step-dt nan
mkfifo "$work/fifo"
timeout 10 "$bin" check "$work/fifo" > "$work/out" 2> "$work/err"
rc=$?
check "check refuses a FIFO as state (exit $rc)" test "$rc" -eq 2
timeout 10 "$bin" forces "$work/p.data" "$work/fifo" -o - > "$work/out" 2> "$work/err"
rc=$?
check "forces refuses a FIFO as scene (exit $rc)" test "$rc" -eq 2
"$bin" check "$work/copy.data" --forces "$work/forces.csv" --json - > "$work/verdict.out" 2> /dev/null
/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$work/verdict.out"
check "check --json - is valid JSON on stdout" test $? -eq 0

# A run from a prepared file is the run from the scene, bit for bit (the file reads back exactly).
"$bin" run "$work/small.toml" -o "$work/direct" > /dev/null
check "run SCENE and prepare + run --from give one time series" cmp -s "$work/direct/timeseries.csv" "$work/r1/timeseries.csv"
# The same for the default scene, and with disks of diameter 1.05, whose mass 1 the density
# column alone gives back 1 ulp low: the comment line's masses keep the two runs one (compared
# also on final.data, which has all 17 digits).
printf '[run]\nstrain = 0.002\n' > "$work/default_short.toml"
printf '[interaction]\nsize_ratio = 1.05\n[run]\nstrain = 0.005\n' > "$work/ratio105.toml"
for scene in default_short ratio105; do
  "$bin" run "$work/$scene.toml" -o "$work/$scene.direct" > /dev/null
  "$bin" prepare "$work/$scene.toml" -o "$work/$scene.data" > /dev/null
  "$bin" run "$work/$scene.toml" --from "$work/$scene.data" -o "$work/$scene.from" > /dev/null
  check "$scene: run SCENE and prepare + run --from give one time series" \
    cmp -s "$work/$scene.direct/timeseries.csv" "$work/$scene.from/timeseries.csv"
  check "$scene: ... and one final state" \
    cmp -s "$work/$scene.direct/final.data" "$work/$scene.from/final.data"
done

echo "$passes passed, $failures failed"
test "$failures" -eq 0
