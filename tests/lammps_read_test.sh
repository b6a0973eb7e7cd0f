#!/usr/bin/env bash
# The packing file contract (MODEL.md §2b): LAMMPS read_data takes granshear's data file with every
# atom, every velocity and, from the density column, granshear's mass to within 2 ulp.
# usage: lammps_read_test.sh path/to/granshear LMP   (LMP: a path, or a launcher and a path)
set -euo pipefail
bin=$1
if [ -x "$2" ]; then lmp=("$2"); else read -r -a lmp <<< "$2"; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# LAMMPS's mass ρ (4π/3) r³ from the density column is granshear's mass to within 2 ulp (the
# figure of validation/lammps/README.md): the default sizes and mass, and σ_large the double after 1.7 with m = 0.7 (2 ulp there).
for case in "1.4 1.0" "1.7000000000000002 0.7"; do
  read -r ratio mass <<< "$case"
  printf '[packing]\nN0 = 200\nseed = 3\n[interaction]\nsize_ratio = %s\nmass = %s\n' "$ratio" "$mass" \
    > "$work/scene.toml"
  "$bin" prepare "$work/scene.toml" -o "$work/p.data" > /dev/null
  n=$(awk 'NR > 1 && $2 == "atoms" {print $1; exit}' "$work/p.data")
  cat > "$work/in.read" <<EOF2
units lj
dimension 2
atom_style sphere
read_data $work/p.data
write_dump all custom $work/m.dump id mass modify format float %.17g
EOF2
  (cd "$work" && "${lmp[@]}" -in in.read -log none -screen "$work/out") || { cat "$work/out"; exit 1; }
  grep -q "^  $n atoms" "$work/out" || { echo "atom count differs from $n"; exit 1; }
  grep -q "^  $n velocities" "$work/out" || { echo "velocity count differs from $n"; exit 1; }
  /usr/bin/python3 - "$work/m.dump" "$mass" "$n" <<'EOF2' || exit 1
import struct, sys
def bits(v):
    return struct.unpack("<q", struct.pack("<d", v))[0]
lines = open(sys.argv[1]).read().split("\n")
rows = [ln.split() for ln in lines[lines.index("ITEM: ATOMS id mass") + 1:] if ln.strip()]
m = float(sys.argv[2])
worst = max(abs(bits(float(w[1])) - bits(m)) for w in rows)
if len(rows) != int(sys.argv[3]) or worst > 2:
    sys.exit(f"LAMMPS masses {worst} ulp from {m} over {len(rows)} atoms (expected <= 2, {sys.argv[3]})")
EOF2
done
# The trajectory dump: LAMMPS read_dump takes its frames.
printf '[packing]\nN0 = 200\nseed = 3\n[run]\nstrain = 0.01\ndump_every = 20\n' > "$work/dump.toml"
"$bin" run "$work/dump.toml" -o "$work/run" > /dev/null
n=$(awk 'NR > 1 && $2 == "atoms" {print $1; exit}' "$work/run/packing.data")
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
echo "LAMMPS read $n atoms with granshear's masses (2 ulp) and a dump frame: 3 passed, 0 failed"
