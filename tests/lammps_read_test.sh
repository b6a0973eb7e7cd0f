#!/usr/bin/env bash
# The packing file contract (SPEC §2b): LAMMPS read_data takes granshear's data file with every
# atom, every velocity and mass m = 1 from the density column.
# usage: lammps_read_test.sh path/to/granshear LMP   (LMP: a path, or a launcher and a path)
set -euo pipefail
bin=$1
if [ -x "$2" ]; then lmp=("$2"); else read -r -a lmp <<< "$2"; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '[packing]\nN0 = 200\nseed = 3\n[interaction]\nmass = 1.0\n' > "$work/scene.toml"
"$bin" prepare "$work/scene.toml" -o "$work/p.data" > /dev/null
n=$(awk 'NR > 1 && $2 == "atoms" {print $1; exit}' "$work/p.data")
cat > "$work/in.read" <<EOF2
units lj
dimension 2
atom_style sphere
read_data $work/p.data
compute m all property/atom mass
compute mmin all reduce min c_m
compute mmax all reduce max c_m
thermo_style custom atoms c_mmin c_mmax
thermo_modify format float %.17g
run 0
EOF2
(cd "$work" && "${lmp[@]}" -in in.read -log none -screen "$work/out") || { cat "$work/out"; exit 1; }
grep -q "^  $n atoms" "$work/out" || { echo "atom count differs from $n"; exit 1; }
grep -q "^  $n velocities" "$work/out" || { echo "velocity count differs from $n"; exit 1; }
line=$(awk '/^ *Atoms +c_mmin/ {getline; print; exit}' "$work/out")
read -r atoms mmin mmax <<< "$line"
awk -v a="${atoms:-0}" -v lo="${mmin:-0}" -v hi="${mmax:-0}" -v n="$n" \
  'BEGIN { d1 = lo - 1; d2 = hi - 1; exit !(a == n && d1 * d1 < 1e-28 && d2 * d2 < 1e-28) }' \
  || { echo "masses ${mmin:-?}..${mmax:-?}, atoms ${atoms:-?} (expected 1, $n)"; exit 1; }
# The trajectory dump: LAMMPS read_dump takes its frames.
printf '[packing]\nN0 = 200\nseed = 3\n[run]\nstrain = 0.01\ndump_every = 20\n' > "$work/dump.toml"
"$bin" run "$work/dump.toml" -o "$work/run" > /dev/null
cat > "$work/in.dump" <<EOF2
units lj
dimension 2
atom_style sphere
read_data $work/run/packing.data
change_box all boundary p f p
read_dump $work/run/dump.lammpstrj 40 x y vx vy box no
run 0
EOF2
(cd "$work" && "${lmp[@]}" -in in.dump -log none -screen "$work/out2") || { cat "$work/out2"; exit 1; }
grep -q "^  $n atoms replaced" "$work/out2" \
  || { echo "read_dump did not replace all $n atoms"; cat "$work/out2"; exit 1; }
echo "LAMMPS read $n atoms with mass 1 and a dump frame: 2 passed, 0 failed"
