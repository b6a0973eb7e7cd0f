#!/usr/bin/env bash
# The fault classes of issue 12, end to end: run directories that could mix, work done before
# checks, inputs read without limits, signals and limits, zeros that look like measurements.
# Each case failed on the code before the fix. usage: run_faults_test.sh path/to/granshear
set -u
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
passes=0
check() { # name, condition...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
refused() { # name, pattern, args...: exit 2, one line naming the pattern
  local name=$1 pattern=$2; shift 2
  "$bin" "$@" > out 2> err
  local rc=$?
  check "$name: exit 2 (got $rc)" test "$rc" -eq 2
  check "$name: one line on stderr ($(cat err))" test "$(wc -l < err)" -eq 1
  check "$name: names '$pattern' ($(cat err))" grep -qF -- "$pattern" err
}
within() { # seconds, command...: the command finishes in time
  local limit=$1; shift
  local t0=$SECONDS
  "$@"
  test $((SECONDS - t0)) -le "$limit"
}
digest() { (cd "$1" && sha256sum $(ls) 2>/dev/null); }

printf '[packing]\nN0 = 64\n[run]\nstrain = 0.05\n' > small.toml
printf '[packing]\nN0 = 64\n[run]\nstrain = 0.05\ndump_every = 100\ncheckpoint_every = 200\n' \
  > dumped.toml
printf '[packing]\nN0 = 16384\n' > big.toml # its quench takes ~35 s
printf '[packing]\nN0 = 256\n[run]\nstrain = 20\nprogress = false\n' > long.toml

# --- Run directories never mix.
"$bin" run dumped.toml -o d1 > /dev/null
check "a first run fills its directory" test -s d1/summary.json -a -s d1/dump.lammpstrj
before=$(digest d1)
refused "a second run into a run directory" "is not empty" run small.toml -o d1
check "the refused run changed nothing" test "$(digest d1)" = "$before"
"$bin" run small.toml -o d1 --overwrite > /dev/null
check "--overwrite replaces the run" grep -q '^dump_every = 0' d1/scene.toml
check "--overwrite leaves no old dump" test ! -e d1/dump.lammpstrj
check "--overwrite's checkpoint is the new run's final one" \
  grep -A1 -x 'text run.status 8' d1/checkpoint.txt | grep -qx complete
check "--overwrite's checkpoint holds the new scene" grep -q '^dump_every = 0' d1/checkpoint.txt
mkdir foreign && echo keep > foreign/notes.txt
refused "--overwrite of a directory granshear did not make" "not a granshear run directory" \
  run small.toml -o foreign --overwrite
check "the foreign directory is untouched" test "$(cat foreign/notes.txt)" = keep
"$bin" run small.toml -o d2 > /dev/null && echo mine > d2/notes.txt
refused "--overwrite of a run holding other files" "did not write (notes.txt)" \
  run small.toml -o d2 --overwrite
"$bin" run long.toml -o busy > /dev/null 2>&1 &
pid=$!
sleep 1
refused "two runs in one directory at once" "in use by another granshear process" \
  run long.toml -o busy --overwrite
kill -INT "$pid"; wait "$pid"
check "the first run was interrupted, not mixed" grep -q '"interrupted"' busy/summary.json
refused "--resume with a scene" "scene cannot be given with --resume" run small.toml --resume busy
refused "--resume with -o" "output cannot be given with --resume" run --resume busy -o elsewhere
refused "--resume with --from" "from cannot be given with --resume" \
  run --resume busy --from d1/packing.data
for edit in 's/^dt = .*/dt = 0.04  # τ/' 's/^seed = .*/seed = 7/' 's/^engine = .*/engine = "reference"/'; do
  cp busy/scene.toml scene.orig
  sed -i "$edit" busy/scene.toml
  refused "--resume after editing scene.toml ($edit)" "when the run began" run --resume busy
  cp scene.orig busy/scene.toml
done
sed -i 's/^checkpoint_minutes = .*/checkpoint_minutes = 5.0/' busy/scene.toml
"$bin" run --resume busy > out
check "--resume accepts a changed result-neutral key and completes" \
  grep -q '"complete"' busy/summary.json
before=$(digest busy)
"$bin" run --resume busy > out
rc=$?
check "--resume of a finished run exits 0 (got $rc)" test "$rc" -eq 0
check "--resume of a finished run says so" grep -q "already complete" out
check "--resume of a finished run rewrites nothing" test "$(digest busy)" = "$before"
# --- A run directory verified as a whole: what a run is comes from its checkpoint (the final
# one records every output's length and checksum), not from files it does not vouch for.
tampered() { # name, pattern, directory to copy, edit (run in the copy)...
  local name=$1 pattern=$2 from=$3; shift 3
  rm -rf t && cp -a "$from" t && (cd t && eval "$@")
  refused "$name" "$pattern" run --resume t
}
tampered "--resume: a finished run's summary.json edited" "summary.json is not the file the run finished with" busy "sed -i 's/\"steps\"/\"steps\" /' summary.json"
tampered "--resume: a finished run's packing.data deleted" "packing.data: cannot be read" busy "rm packing.data"
# The hostile-input pass: a FIFO in an output's place hung the check of a finished run (open
# waited for a writer); a record without profiles.csv is tested in test_shear_run.
check "--resume: a finished run's timeseries.csv replaced by a FIFO is refused at once" within 5 \
  tampered "--resume: timeseries.csv a FIFO" "timeseries.csv: not a readable regular file" busy "rm timeseries.csv && mkfifo timeseries.csv"
tampered "--resume: a finished run's profiles.csv changed" "profiles.csv is not the file the run finished with" busy "sed -i '2s/^0,/9,/' profiles.csv"
tampered "--resume: a finished run's summary.json says failed" "the run failed (see summary.json)" busy "sed -i 's/\"status\": \"complete\"/\"status\": \"failed\"/' summary.json"
tampered "--resume: a finished run's checkpoint deleted" "summary.json says complete, but no checkpoint vouches for it" busy "rm checkpoint.txt"
"$bin" run long.toml -o part > /dev/null 2>&1 &
pid=$!
sleep 1
kill -INT "$pid"; wait "$pid"
check "an interrupted run to tamper with" grep -q '"interrupted"' part/summary.json
tampered "--resume: an unfinished run's summary.json edited to complete" "summary.json says complete, but checkpoint.txt says step" part "sed -i 's/\"status\": \"interrupted\"/\"status\": \"complete\"/' summary.json"
tampered "--resume: timeseries.csv hard-linked outside the directory" "hard links: appending would change a file outside the run" part "ln timeseries.csv ../outside.csv"
check "the file outside was not appended to" test "$(wc -c < outside.csv)" -eq "$(wc -c < part/timeseries.csv)"
rm -f outside.csv
tampered "--resume: timeseries.csv changed within its recorded length" "are not those the checkpoint recorded" part "sed -i '1s/^step/stap/' timeseries.csv"
tampered "--resume: timeseries.csv replaced by a link" "cannot reopen" part "mv timeseries.csv ../ts.csv && ln -s ../ts.csv timeseries.csv"
# The hostile-input pass: a checkpoint read through a symlink ran (to fail writing it, exit 1);
# a run that lost packing.data resumed and finished recording no packing.
tampered "--resume: checkpoint.txt a symlink" "checkpoint.txt is a symbolic link" part "mv checkpoint.txt ../ck.txt && ln -s ../ck.txt checkpoint.txt"
tampered "--resume: packing.data deleted" "packing.data: missing or not a regular file" part "rm packing.data"
tampered "--resume: timeseries.csv a directory" "timeseries.csv cannot be read" part "rm timeseries.csv && mkdir timeseries.csv"
rm -f ck.txt
rm -rf t ts.csv
"$bin" run --resume part > /dev/null 2>&1
check "the untouched interrupted run resumes to complete" grep -q '"complete"' part/summary.json
refused "--resume of a directory granshear did not make" "not a granshear run directory" \
  run --resume foreign
refused "--resume with an empty name" "an empty directory name" run small.toml --resume ''
before=$(digest d1)
refused "--overwrite of the run that holds the input" "holds the input" \
  run small.toml --from d1/final.data -o d1 --overwrite
check "the input stays as it was" test "$(digest d1)" = "$before"
"$bin" run big.toml -o d1 --overwrite > /dev/null 2> err &
pid=$!
sleep 1
kill -HUP "$pid"; wait "$pid"
check "an --overwrite interrupted in the quench leaves the previous run whole" \
  test "$(digest d1)" = "$before"
printf '[packing]\nN0 = 64\n[run]\nstrain = 0.5\ndt = 1.5\nallow_unstable_dt = true\n' > unstable.toml
"$bin" run unstable.toml -o failed > /dev/null 2>&1
check "an unstable run fails" grep -q '"failed"' failed/summary.json
before=$(digest failed)
refused "--resume of a failed run" "the run failed" run --resume failed
check "--resume of a failed run keeps its diagnosis" test "$(digest failed)" = "$before"
cp -r busy corrupt && echo '{"status": 3}' > corrupt/summary.json
refused "--resume with a corrupt summary" "not a granshear summary" run --resume corrupt

# --- Checks before work: each refusal comes at once (no quench first) and writes nothing.
printf '[packing]\nN0 = 16384\n[interaction]\nepsilon = 1e6\n' > stiff.toml
check "a dt above the bound is refused before the quench" within 10 \
  refused "dt bound" "[run] dt = 0.05 exceeds the stability bound" run stiff.toml -o never
touch afile
check "-o naming a file is refused before the quench" within 10 \
  refused "-o a file" "run directory afile: exists and is not a directory" run big.toml -o afile
check "-o under /proc is refused before the quench" within 10 \
  refused "-o /proc" "cannot be created" run big.toml -o /proc/granshear-run
long=$(printf 'x%.0s' $(seq 300))
check "-o too long is refused before the quench" within 10 \
  refused "-o too long" "is 300 characters long: allowed at most 255 (NAME_MAX)" run big.toml -o "$long"
printf '[packing]\nN0 = 100000000\n[shear]\nrate = 1e-5\n' > huge.toml
check "N0 = 1e8 is refused at once for memory" within 10 \
  refused "memory" "need an estimated" run huge.toml -o never
printf '[packing]\nN0 = 4\n' > tiny.toml
refused "N0 too small for the box" "N0 >= 9 here" run tiny.toml -o never
printf '[packing]\nphi = 2.0000001\n' > phi.toml
refused "phi just above 2 shows its exact value" "phi = 2.0000001 is out of range" run phi.toml -o never
printf '[packing]\nphi = 1e-7\n' > dilute.toml
refused "walls at phi = 1e-7" "allowed phi >= 0.484" run dilute.toml -o never
printf '[packing]\nN0 = 64\nwalls = false\n[shear]\nmode = "none"\n[run]\ntime = 1\n' > gas.toml
"$bin" prepare gas.toml -o gas.data > /dev/null
refused "a periodic packing under shear" 'mode = "velocity" needs a walled packing' \
  run small.toml --from gas.data -o never
check "nothing written by refused runs" test ! -e never

# --- Inputs read with limits; `from` beside its scene.
check "scene /dev/zero is refused at once" within 5 refused "/dev/zero" "not a regular file" scene /dev/zero
mkdir adir
refused "a directory as the scene" "not a regular file" run adir -o never
mkdir -p scenes && "$bin" prepare small.toml -o scenes/p.data > /dev/null
printf "[packing]\nfrom = 'p.data'\n[run]\nstrain = 0.05\n" > scenes/from.toml
"$bin" run scenes/from.toml -o fromrun > /dev/null
check "[packing] from is read beside the scene file" grep -q "scenes/p.data" fromrun/scene.toml
# A header's atom count is a claim: a sparse 4 GB file of NUL bytes claiming 2.8e8 atoms (27 GB
# of reserved atoms) is refused at its first overlong line, within 1 GB of address space.
printf 'sparse\n\n280000000 atoms\n2 atom types\n\n0 10 xlo xhi\n0 10 ylo yhi\n\nAtoms # sphere\n\n' > sparse.data
truncate -s 4000000000 sparse.data
bash -c "ulimit -v 1000000; exec \"$bin\" forces sparse.data -o sparse.json" > out 2> err
rc=$?
check "a sparse data file claiming 2.8e8 atoms is refused (got $rc: $(cat err))" test "$rc" -eq 2
check "its refusal names the overlong line" grep -q "sparse.data:11: a line longer than" err
check "the refused forces write nothing" test ! -e sparse.json
rm -f sparse.data

# --- Signals and limits.
"$bin" run big.toml -o quenching > out 2> err &
pid=$!
sleep 1
kill -TERM "$pid"; wait "$pid"
rc=$?
check "SIGTERM during the quench exits 130 (got $rc)" test "$rc" -eq 130
check "SIGTERM during the quench says so" grep -q "interrupted by SIGTERM during the quench" err
"$bin" run long.toml -o whole > /dev/null
"$bin" run long.toml -o hup > out 2>&1 &
pid=$!
sleep 1
kill -HUP "$pid"; wait "$pid"
rc=$?
check "SIGHUP exits 130 (got $rc)" test "$rc" -eq 130
check "SIGHUP checkpoints the run" test -s hup/checkpoint.txt
check "SIGHUP is named" grep -q "SIGHUP" out
"$bin" run --resume hup > /dev/null
check "a run resumed after SIGHUP is the uninterrupted run, byte for byte" \
  cmp -s hup/timeseries.csv whole/timeseries.csv
sed 's/^strain = 20/strain = 20\ncheckpoint_minutes = 0.002/' long.toml > clocked.toml
"$bin" run clocked.toml -o killed > /dev/null 2>&1 &
pid=$!
sleep 1.5
kill -KILL "$pid"; wait "$pid" 2> /dev/null
check "a SIGKILLed run left a clock checkpoint" test -s killed/checkpoint.txt
"$bin" run --resume killed > /dev/null
check "a run resumed after SIGKILL is the uninterrupted run, byte for byte" \
  cmp -s killed/timeseries.csv whole/timeseries.csv
bash -c "ulimit -f 16; exec \"$bin\" run small.toml -o limited" > out 2> err
rc=$?
check "a file-size limit is an error, not SIGXFSZ (got $rc)" test "$rc" -eq 1
check "a file-size limit is named" grep -q "file-size limit" err
bash -c "ulimit -f 1; exec \"$bin\" forces d1/final.data -o forces.json" > out 2> err
rc=$?
check "a file-size limit in forces is an error, not SIGXFSZ (got $rc)" test "$rc" -eq 1

# --- No zeros that look like measurements; diagnoses that name the cause.
# An unquenched packing (minimizer = "none", legal) fails blaming the missing quench, not dt.
printf '[packing]\nN0 = 64\nminimizer = "none"\n[run]\nstrain = 0.01\n' > raw.toml
"$bin" run raw.toml -o raw > out 2> err
rc=$?
check "an unquenched packing's run fails (exit 3, got $rc)" test "$rc" -eq 3
check "its diagnosis names the missing quench" grep -q 'the packing was not quenched (\[packing\] minimizer = "none")' err
check "its diagnosis does not blame the time step" test "$(grep -c 'time step is too large' err)" -eq 0
# A force-mode window that never opens (the top barely moves: strain 0.5 never reached) has
# no means: profiles.csv leaves them empty, never zeros.
printf '[packing]\nN0 = 64\n[shear]\nmode = "force"\nstress = 1e-6\n[run]\ntime = 20\naverage_from = 0.5\n' > idle.toml
"$bin" run idle.toml -o idle > out 2>&1
check "an empty force-mode window: the run says so" grep -q "no samples in the averaging window" out
check "an empty force-mode window: profiles.csv means are empty cells" \
  test "$(awk -F, 'NR > 1 && ($5 != "" || $6 != "" || $7 != "")' idle/profiles.csv | wc -l)" -eq 0
check "an empty force-mode window: profiles.csv has its bins" test "$(wc -l < idle/profiles.csv)" -gt 2
printf '[packing]\nN0 = 64\n[run]\nstrain = 0.05\naverage_from = 0.5\n' > late.toml
refused "average_from past the end" "average_from = 0.5 is at or past the end" run late.toml -o never
"$bin" demo --n 64 --steps 10 --dt 1e300 > out
rc=$?
check "demo on a non-finite trajectory fails (got $rc)" test "$rc" -eq 1
check "demo names the non-finite trajectory" grep -q "NON-FINITE" out
printf '[packing]\nN0 = 64\n[shear]\nmode = "force"\nstress = 1e300\n[run]\ntime = 10\n' > shove.toml
refused "an applied stress of 1e300" "[shear] stress = 1e300 drives the top boundary" \
  run shove.toml -o shoved
check "a refused stress leaves no run directory" test ! -e shoved
check "a refused stress runs no quench (refused by the plan)" test ! -s out
# ... and from a packing file, from its own top disks; the prepared packing's exact top mass is
# checked again by the run, with the same message and bound.
printf '[packing]\nN0 = 64\n' > calm.toml
"$bin" prepare calm.toml -o shove.data > /dev/null 2>&1
refused "an applied stress of 1e300 from a file" "[shear] stress = 1e300 drives the top boundary" \
  run shove.toml --from shove.data -o shoved
check "a refused stress from a file leaves no run directory" test ! -e shoved
# A path the run would record but could not be re-run from: scene.toml and summary.json are UTF-8.
cp shove.data "$(printf 'bad\377name.data')"
refused "a --from path that is not UTF-8" "--from: the path is not UTF-8 text" \
  run calm.toml --from "$(printf 'bad\377name.data')" -o badname
check "a path refused as not UTF-8 leaves no run directory" test ! -e badname
refused "forces on a path that is not UTF-8" "data: the path is not UTF-8 text" \
  forces "$(printf 'bad\377name.data')" -o badname.json
refused "check on a path that is not UTF-8" "state: the path is not UTF-8 text" \
  check "$(printf 'bad\377name.data')" --json badname.json
check "no verdict is written for a path that is not UTF-8" test ! -e badname.json

# --- An output path too long for its files (issue 25 §4): refused before the quench and before
# the directory is claimed, naming the length and the limit (it failed at the first write, after
# the quench, or left a directory without its marker).
part=$(printf 'x%.0s' $(seq 200))
deep=$part; while [ ${#deep} -lt 4090 ]; do deep=$deep/$part; done; deep=${deep:0:4090}
check "the long path is 4090 characters" test ${#deep} -eq 4090
check "a 4090-character run directory is refused at once" \
  within 5 refused "a 4090-character run directory" "allowed at most 4095 (PATH_MAX)" \
  run small.toml -o "$deep"
check "the refusal names its length" grep -qF "(4090 of the directory" err
check "a too-long run directory is not created" test ! -e "${deep%%/*}"
check "a too-long run directory runs no quench" bash -c "! grep -q 'quench (' out"
refused "a run directory of a 300-character name" "is 300 characters long: allowed at most 255" \
  run small.toml -o "sub/$(printf 'y%.0s' $(seq 300))"
check "nothing of a refused long name is created" test ! -e sub
refused "prepare -o a 250-character name" "allowed at most 247 (NAME_MAX 255, less its temporary" \
  prepare small.toml -o "$(printf 'z%.0s' $(seq 250))"

echo "$passes passed, $failures failed"
test "$failures" -eq 0
