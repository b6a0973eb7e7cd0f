#!/usr/bin/env bash
# study.py's MPI task farm (issue 13) on the tiny study of study_test.sh: under
# `mpirun -n 3` rank 0 hands out the tasks and ranks 1 and 2 run them, every packing prepared
# once and every run run once, only by the workers, each granshear with OMP_NUM_THREADS=1; the
# results are those of the local pool (--jobs 2) file for file; both print and record a farm
# efficiency in (0, 1]; a rerun does nothing and is the same study; a failing packing fails the
# same runs with the same lines as locally (exit 1); without mpi4py mpirun refuses in one line,
# exit 2, OUT not created. No mpirun or no mpi4py here is a failure, not a skip.
# usage: study_farm_test.sh GRANSHEAR SOURCE_DIR WORKDIR
set -euo pipefail
gs=$1 src=$2 work=$3
py=/usr/bin/python3
study=$src/validation/paper/study.py
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v mpirun > /dev/null || fail "no mpirun on PATH (Debian: openmpi-bin, bash ci/deps.sh)"
$py -c 'import mpi4py' 2> /dev/null || fail "$py cannot import mpi4py (Debian: python3-mpi4py, bash ci/deps.sh)"
rm -rf "$work" && mkdir -p "$work"
mpi() { mpirun --oversubscribe --allow-run-as-root -n 3 "$@"; }
cp "$src/tests/studies/tiny.toml" "$work/tiny.toml"
# granshear, logging who called it: rank, OMP_NUM_THREADS, command, scene.
cat > "$work/granshear_log" <<SH
#!/usr/bin/env bash
echo "\${OMPI_COMM_WORLD_RANK:-local} \${OMP_NUM_THREADS:-unset} \$1 \${2:-}" >> "$work/calls.log"
exec "$gs" "\$@"
SH
chmod +x "$work/granshear_log"
$py "$study" "$work/tiny.toml" -o "$work/local" --granshear "$gs" --list > "$work/list"
total=$(wc -l < "$work/list")
[ "$total" = 28 ] || fail "expected 28 tasks, listed $total"

$py "$study" "$work/tiny.toml" -o "$work/local" --granshear "$gs" --jobs 2 > "$work/local.log" \
  2> "$work/local.err" || fail "local run: exit $?: $(cat "$work/local.err")"
mpi $py "$study" "$work/tiny.toml" -o "$work/mpi" --granshear "$work/granshear_log" \
  > "$work/mpi.log" 2> "$work/mpi.err" || fail "mpirun: exit $?: $(cat "$work/mpi.err")"
grep -q "^farm: 28 of 28 tasks, 2 worker ranks" "$work/mpi.log" || fail "no farm: $(head -1 "$work/mpi.log")"
# Every task reported once, as ran.
sed -n 's/^\[[0-9]*\/28\] \(.*\): ran$/\1/p' "$work/mpi.log" | sort > "$work/mpi.ran"
sort "$work/list" > "$work/list.sorted"
cmp -s "$work/mpi.ran" "$work/list.sorted" || fail "tasks reported as ran differ from the study's: $(diff "$work/list.sorted" "$work/mpi.ran")"
[ "$(grep -c "^\[" "$work/mpi.log")" = 28 ] || fail "not 28 task lines: $(cat "$work/mpi.log")"
[ "$(grep -c "tasks done, .* elapsed" "$work/mpi.err")" = 28 ] || fail "not one progress line per task: $(cat "$work/mpi.err")"
# ... and run exactly once, every packing prepared exactly once, by the workers only.
grep -E " (run|prepare) " "$work/calls.log" > "$work/work.log" || fail "no task ran: $(cat "$work/calls.log")"
runs=$(grep -c " run " "$work/work.log")
[ "$runs" = 28 ] || fail "$runs granshear runs, expected 28"
[ "$(grep " run " "$work/work.log" | awk '{print $4}' | sort -u | wc -l)" = 28 ] || fail "a run ran twice"
preps=$(grep -c " prepare " "$work/work.log")
[ "$preps" = 4 ] || fail "$preps packings prepared, expected 4 (2 sizes x 2 realizations), each once"
[ "$(grep " prepare " "$work/work.log" | awk '{print $4}' | sort -u | wc -l)" = 4 ] || fail "a packing prepared twice"
if grep -vE "^[12] 1 " "$work/work.log"; then fail "a task run by rank 0 or without OMP_NUM_THREADS=1"; fi
for r in 1 2; do grep -q "^$r " "$work/work.log" || fail "worker rank $r ran nothing"; done
# The same results as the local pool, file by file (but timings and the packing's path).
$py - "$work/local" "$work/mpi" <<'PY' || fail "the MPI results differ from the local ones"
import json
import os
import sys

a, b = sys.argv[1:]


def files(top):
    out = set()
    for d, _, names in os.walk(top):
        out |= {os.path.relpath(os.path.join(d, n), top) for n in names}
    # A run's final checkpoint records its CPU seconds and its summary's checksum (timings): the
    # same run on another rank is the same in every other file.
    skip = (".time.json", ".granshear-run", "checkpoint.txt")
    return {f for f in out if not f.endswith(skip)}


def content(top, f):
    raw = open(os.path.join(top, f), "rb").read()
    if f == "study.json":
        j = json.loads(raw)
        assert j.pop("farm")["mode"] == ("local" if top == a else "mpi")
        return j
    if f.endswith("summary.json"):
        j = json.loads(raw)
        j.pop("performance")
        raw = json.dumps(j, sort_keys=True).encode()
    return raw.replace(os.path.abspath(top).encode(), b"OUT")


fa, fb = files(a), files(b)
assert fa == fb, sorted(fa ^ fb)
assert sum(f.endswith("summary.json") for f in fa) == 28, "not 28 runs"
differ = [f for f in sorted(fa) if content(a, f) != content(b, f)]
assert not differ, differ
PY
# The farm's efficiency, printed and recorded, in (0, 1] for both.
for how in local mpi; do
  line=$(grep "^farm efficiency " "$work/$how.log") || fail "$how: no efficiency printed"
  $py - "$work/$how/study.json" "$how" "$line" <<'PY' || fail "$how: efficiency: $line"
import json
import sys

f = json.load(open(sys.argv[1]))["farm"]
printed = float(sys.argv[3].split()[2].rstrip(":"))
assert f["mode"] == sys.argv[2] and f["workers"] == 2 and f["tasks"] == 28, f
assert f.get("ranks", 3) == 3, f
assert 0 < f["efficiency"] <= 1 and abs(printed - f["efficiency"]) <= 5e-4, (printed, f)
assert 0 < f["cpu_seconds"] <= 2 * f["wall_seconds"], f
print(f"{sys.argv[2]}: efficiency {f['efficiency']:.3f}")
PY
done
# A rerun under mpirun: every task done before, nothing run, the same study (not archived).
: > "$work/calls.log"
mpi $py "$study" "$work/tiny.toml" -o "$work/mpi" --granshear "$work/granshear_log" \
  > "$work/again.log" 2> "$work/again.err" || fail "rerun: exit $?: $(cat "$work/again.err")"
[ "$(grep -c ": done before$" "$work/again.log")" = 28 ] || fail "rerun: $(cat "$work/again.log")"
if grep -E " (run|prepare) " "$work/calls.log"; then fail "rerun ran granshear"; fi
grep -q "held another study" "$work/again.err" && fail "rerun: the same study taken for another"
[ ! -e "$work/mpi/studies" ] || fail "rerun archived the study's own record"
[ -z "$(find "$work/local" "$work/mpi" -name '.*' ! -name .granshear-run)" ] ||
  fail "temporaries left: $(find "$work/local" "$work/mpi" -name '.*' ! -name .granshear-run)"

# A packing that cannot be prepared (realization 1's seed): its runs fail with the same lines
# as locally, the others run, exit 1.
cat > "$work/granshear_bad" <<SH
#!/usr/bin/env bash
if [ "\$1" = prepare ] && grep -q "^seed = 11" "\$2"; then echo "refused by the test" >&2; exit 3; fi
exec "$gs" "\$@"
SH
chmod +x "$work/granshear_bad"
sed 's/^N0 = \[32, 48\]/N0 = [32]/' "$work/tiny.toml" > "$work/small.toml"
rc=0
$py "$study" "$work/small.toml" -o "$work/bad_local" --granshear "$work/granshear_bad" --jobs 2 \
  > "$work/bad_local.log" 2> /dev/null || rc=$?
[ "$rc" = 1 ] || fail "failing packing, local: exit $rc"
rc=0
mpi $py "$study" "$work/small.toml" -o "$work/bad_mpi" --granshear "$work/granshear_bad" \
  > "$work/bad_mpi.log" 2> /dev/null || rc=$?
[ "$rc" = 1 ] || fail "failing packing, mpirun: exit $rc"
grep -q ": FAILED (packing .*: prepare exit 3: refused by the test)$" "$work/bad_mpi.log" ||
  fail "failing packing: no FAILED line: $(cat "$work/bad_mpi.log")"
tasks() { sed -n 's/^\[[0-9]*\/[0-9]*\] //p' "$1" | sort; }
[ "$(tasks "$work/bad_local.log")" = "$(tasks "$work/bad_mpi.log")" ] ||
  fail "failing packing: lines differ: $(diff <(tasks "$work/bad_local.log") <(tasks "$work/bad_mpi.log"))"
grep -q "/r0: ran$" "$work/bad_mpi.log" || fail "failing packing: the other realization did not run"

# Without mpi4py (hidden), mpirun refuses: exit 2, one line from study.py, OUT not created.
mkdir -p "$work/no_mpi4py/mpi4py"
echo 'raise ImportError("No module named mpi4py (hidden by the test)")' > "$work/no_mpi4py/mpi4py/__init__.py"
rc=0
mpirun --oversubscribe --allow-run-as-root -x PYTHONPATH="$work/no_mpi4py:${PYTHONPATH:-}" -n 3 $py "$study" \
  "$work/tiny.toml" -o "$work/none" --granshear "$gs" > /dev/null 2> "$work/none.err" || rc=$?
[ "$rc" = 2 ] || fail "without mpi4py: exit $rc, expected 2: $(cat "$work/none.err")"
[ "$(grep -c "^study.py: " "$work/none.err")" = 1 ] || fail "without mpi4py: not one line: $(cat "$work/none.err")"
grep -q "^study.py: under mpirun .* needs mpi4py" "$work/none.err" || fail "without mpi4py: $(cat "$work/none.err")"
grep -q Traceback "$work/none.err" && fail "without mpi4py: traceback"
[ ! -e "$work/none" ] || fail "without mpi4py: created OUT"
echo "study farm test passed"
