#!/usr/bin/env bash
# to_lammps.py: a granshear scene and packing become a LAMMPS input that lmp runs to the same
# number of steps as granshear runs the scene (its own count: strain 0.01 at u/L_y = 1e-3 and
# dt = 0.04 is 251 steps, ceil of 250.00000000000003), with the scene's time step and sampling;
# the linear-profile constraint, which LAMMPS lacks, is refused naming the key.
# usage: lammps_export_test.sh GRANSHEAR LMP SOURCE_DIR   (LMP: a path, or a launcher and a path)
set -euo pipefail
gs=$1 src=$3
if [ -x "$2" ]; then lmp=("$2"); else read -r -a lmp <<< "$2"; fi
# to_lammps.py imports the granshear package: build/python beside the granshear program.
export PYTHONPATH="$(cd "$(dirname "$gs")" && pwd)/python${PYTHONPATH:+:$PYTHONPATH}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
printf '[packing]\nN0 = 100\nseed = 2\n[interaction]\ndamping = 0.05\n[shear]\nrate = 1e-3\n[run]\nstrain = 0.01\ndt = 0.04\nsample_every = 25\n' > "$work/s.toml"
"$gs" prepare "$work/s.toml" -o "$work/p.data" > /dev/null
/usr/bin/python3 "$src/validation/lammps/to_lammps.py" "$gs" "$work/s.toml" "$work/p.data" "$work/in.lmp" > /dev/null
grep -q "timestep 0.04" "$work/in.lmp" || fail "time step not carried over"
grep -q " 0.05 tangential" "$work/in.lmp" || fail "damping not carried over"
(cd "$work" && "${lmp[@]}" -in in.lmp -log none > out.txt) || fail "lmp refused the input"
steps=$(awk '$1 == "Loop" {print $9}' "$work/out.txt")
sed 's/^sample_every = 25$/sample_every = 25\nprogress = false/' "$work/s.toml" > "$work/q.toml"
"$gs" run "$work/q.toml" --from "$work/p.data" -o "$work/run" > /dev/null
ours=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["performance"]["steps"])' "$work/run/summary.json")
[ "$steps" = "$ours" ] || fail "lmp ran $steps steps, granshear $ours"
sed 's/^rate = 1e-3$/rate = 1e-3\nlinear_profile = true/' "$work/s.toml" > "$work/c.toml"
if /usr/bin/python3 "$src/validation/lammps/to_lammps.py" "$gs" "$work/c.toml" "$work/p.data" "$work/x.in" 2> "$work/err"; then
  fail "accepted the linear-profile constraint"
fi
grep -q "linear_profile" "$work/err" || fail "unclear error: $(cat "$work/err")"
echo "export test passed"
