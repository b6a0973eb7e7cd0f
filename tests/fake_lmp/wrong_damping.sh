#!/bin/bash
# A LAMMPS that disagrees: runs the real LAMMPS command $REAL_LMP (default lmp; a launcher is
# split into words) on a copy of its -in script with the damping 0.0375 of every pair_coeff
# made 0.04, so every comparison runs and should fail (exit 1, not 3).
real=${REAL_LMP:-lmp}
args=()
while [ $# -gt 0 ]; do
  if [ "$1" = -in ] && [ $# -ge 2 ]; then
    sed 's/^\(pair_coeff .* hooke [^ ]*\) 0.0375 /\1 0.04 /' "$2" > "$2.wrong"
    args+=(-in "$2.wrong")
    shift 2
  else
    args+=("$1")
    shift
  fi
done
# shellcheck disable=SC2086
exec $real "${args[@]}"
