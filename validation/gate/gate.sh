#!/usr/bin/env bash
# Gate a LAMMPS (or any code's) run on granshear, as a CI job would: prepare the default
# scene's packing, shear it in LAMMPS (in.gate), and let `granshear check` judge every dumped
# frame. Exit status: check's own (0 agree, 1 disagree, 2 not judged), 3 if LAMMPS failed.
# usage: gate.sh [OUTDIR (gate-out)]; GRANSHEAR (default build/granshear) and LMP (default lmp,
# a launcher such as "mpirun -np 2 lmp_mpi" allowed) name the programs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gs=${GRANSHEAR:-$here/../../build/granshear}
lmp=${LMP:-lmp}
case "${1:-}" in -h | --help) sed -n '2,7p' "$0"; exit 0 ;; esac
out=${1:-gate-out}
mkdir -p "$out"
cd "$out"
"$gs" prepare -o packing.data > prepare.log
# u = (u/L_y) L_y with the default scene's rate 1e-3; L_y from the packing's comment line.
u=$(awk 'NR == 1 { for (i = 1; i < NF; i++) if ($i == "Ly") printf "%.17g", 1e-3 * $(i + 1) }' packing.data)
# shellcheck disable=SC2086 # $lmp may be a launcher and its arguments
$lmp -in "$here/in.gate" -var u "$u" -log lammps.log -screen none \
  || { echo "gate: LAMMPS failed:"; tail -n 20 lammps.log; exit 3; }
"$gs" check gate.dump --half-step-dt 0.05 --values walls.txt \
  --value top_force_x=f_2[1] --value bottom_force_x=f_3[1] --value bulk_virial_xy=-c_sxy \
  --json verdict.json --junit junit.xml
