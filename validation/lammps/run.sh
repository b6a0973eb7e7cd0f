#!/usr/bin/env bash
# One command for the LAMMPS oracle (issue 5): builds, runs every comparison (cases 1-6 and the
# long-run divergence study; about 2 minutes on 2 cores) against Debian's lmp and prints the table,
# which also goes to validation/lammps/output/comparison.md. Exits 1 if any comparison fails.
# usage: validation/lammps/run.sh [N0 (256)]
set -euo pipefail
cd "$(dirname "$0")/../.."
bash ci/build.sh > build.log 2>&1 || { cat build.log; exit 1; }
command -v lmp > /dev/null || { echo "lmp not found: bash ci/deps.sh installs Debian's lammps" >&2; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p validation/lammps/output
status=0
/usr/bin/python3 validation/lammps/compare_all.py build/granshear "$(command -v lmp)" "$scratch" "${1:-256}" || status=$?
cp "$scratch/comparison.md" validation/lammps/output/
exit $status
