#!/usr/bin/env bash
# Runs one LAMMPS test, or skips it (exit 77, ctest's SKIP_RETURN_CODE) when there is no LAMMPS.
# usage: lammps_test.sh LMP COMMAND...   (LMP: the LAMMPS command the test uses, a path or a
# launcher and a path such as "mpirun -np 2 lmp_mpi"; *-NOTFOUND, OFF or empty: none)
set -euo pipefail
lmp=$1
shift
read -r -a words <<< "$lmp"
prog=${words[0]:-}
if [ -z "$prog" ] || [[ "$prog" == *-NOTFOUND ]] || [ "$prog" = OFF ]; then
  echo "skipped: no lmp found (set LMP or -DLMP_EXECUTABLE=/path/to/lmp and reconfigure)"
  exit 77
fi
if ! [ -x "$lmp" ] && ! command -v "$prog" > /dev/null; then
  echo "skipped: LAMMPS command '$lmp' not found (set LMP or -DLMP_EXECUTABLE and reconfigure)"
  exit 77
fi
exec "$@"
