#!/usr/bin/env bash
# One command for the LAMMPS oracle (issue 5): builds, runs every comparison (cases 1-6 and the
# long-run divergence study; about 2 minutes on 2 cores at N0 = 256) against lmp and prints one
# table, written with its rows (table.jsonl) to the output directory. See usage() below.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: validation/lammps/run.sh [options] [N0]

Runs every LAMMPS comparison (validation/lammps/compare_all.py) at N0 (default 256) and writes
OUT/comparison.md (a header with the lmp command, LAMMPS's version line and installed packages,
granshear's git describe, N0 and the UTC date, then the table) and OUT/table.jsonl.

options:
  -o, --out DIR       output directory (default: a new /tmp/lammps-oracle-<UTC date>-XXXX)
  --lmp "CMD"         LAMMPS command, split as a shell would: a path or a launcher such as
                      "mpirun -np 2 lmp_mpi" (default: $LMP, else lmp on PATH)
  --granshear PATH    the granshear program (default: build/granshear)
  --no-build          use the existing build instead of running ci/build.sh
  --cases LIST        comma-separated subset of forces,trajectory,velocity-shear,force-shear,
                      divergence,quench,statistics (default all)
  --timeout S         seconds a case may run before it is killed (default 3600)
  --keep              keep the cases' working files (OUT/cases) instead of deleting them
                      (each case's output is kept in OUT/logs either way)
  -h, --help          this text

exit status:
  0  every comparison passed
  1  a comparison ran and disagreed (its rows are marked **FAIL**)
  2  bad arguments
  3  a case crashed, timed out or produced no rows, nothing was compared, or the set-up failed
     (build, lmp not found); its last lines of output are printed. 3 takes precedence over 1.
Rows reporting a figure without a tolerance are "info": counted apart, never as passes.
EOF
}

bad() { echo "run.sh: $*" >&2; echo "run.sh --help for usage" >&2; exit 2; }

cd "$(dirname "$0")/../.."
out="" lmp="${LMP:-}" gs="" build=1 keep=0 n0="" extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    -o|--out) [ $# -ge 2 ] || bad "$1 needs a directory"; out=$2; shift ;;
    --lmp) [ $# -ge 2 ] || bad "--lmp needs a command"; lmp=$2; shift ;;
    --granshear) [ $# -ge 2 ] || bad "--granshear needs a path"; gs=$2; shift ;;
    --no-build) build=0 ;;
    --cases|--timeout) [ $# -ge 2 ] || bad "$1 needs a value"; extra+=("$1" "$2"); shift ;;
    --keep) keep=1 ;;
    --) shift; break ;;
    -*) bad "unknown option $1" ;;
    *) [ -z "$n0" ] || bad "one N0 only (got $n0 and $1)"; n0=$1 ;;
  esac
  shift
done
if [ $# -eq 1 ] && [ -z "$n0" ]; then n0=$1; elif [ $# -gt 0 ]; then bad "unexpected arguments: $*"; fi
n0=${n0:-256}
[[ "$n0" =~ ^[1-9][0-9]*$ ]] || bad "N0 must be a positive integer, not '$n0'"

if [ -z "$out" ]; then
  out=$(mktemp -d "/tmp/lammps-oracle-$(date -u +%Y%m%dT%H%M%SZ)-XXXX")
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)

if [ "$build" = 1 ]; then
  echo "run.sh: building (log in $out/build.log) ..."
  bash ci/build.sh > "$out/build.log" 2>&1 || { tail -n 40 "$out/build.log"; echo "run.sh: build failed" >&2; exit 3; }
fi
gs=${gs:-build/granshear}
[ -x "$gs" ] || { echo "run.sh: no granshear at $gs (build it, or --granshear PATH)" >&2; exit 3; }
# The comparisons import the granshear package, built into python/ beside the program.
export PYTHONPATH="$(cd "$(dirname "$gs")" && pwd)/python${PYTHONPATH:+:$PYTHONPATH}"

if [ -z "$lmp" ]; then
  lmp=$(command -v lmp) || { echo "run.sh: lmp not found: set LMP or --lmp, or bash ci/deps.sh installs Debian's lammps" >&2; exit 3; }
fi
read -r -a words <<< "$lmp"
[ -x "$lmp" ] || command -v "${words[0]:-}" > /dev/null \
  || { echo "run.sh: LAMMPS command '$lmp': ${words[0]:-(empty)} not found" >&2; exit 3; }

scratch="$out/cases"
[ "$keep" = 1 ] || trap 'rm -rf "$scratch"' EXIT
status=0
/usr/bin/python3 validation/lammps/compare_all.py "$gs" "$lmp" "$out" "$n0" --scratch "$scratch" \
  ${extra[@]+"${extra[@]}"} || status=$?
exit $status
