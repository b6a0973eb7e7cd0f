#!/usr/bin/env bash
# The example gate of src/check/README.md (validation/gate/gate.sh) with LAMMPS: the default scene's walled,
# damped packing sheared 500 steps, six frames judged: it passes; one bulk force moved by 1e-6
# fails naming the atom; a %g dump is "not judged" (2), not a disagreement; LAMMPS's own
# write_data file is read (ids shuffled, no granshear comment) and its forces agree.
# usage: gate_test.sh GRANSHEAR LMP SOURCE_DIR WORKDIR
set -u
gs=$(realpath "$1") lmp=$2 src=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
passes=0 failures=0
check() { # name, condition...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
GRANSHEAR=$gs LMP=$lmp bash "$src/validation/gate/gate.sh" "$work/gate" > "$work/gate.out" 2>&1
rc=$?
cat "$work/gate.out"
check "the gate passes (exit $rc)" test "$rc" -eq 0
check "verdict agree in JSON" grep -q '"verdict": "agree"' "$work/gate/verdict.json"
check "JUnit has no failures" grep -q 'failures="0"' "$work/gate/junit.xml"
check "six frames judged" grep -q 'verdict: agree (6 frames' "$work/gate.out"
cd "$work/gate" || exit 1
args=(--half-step-dt 0.05 --values walls.txt --value top_force_x=f_2[1]
      --value bottom_force_x=f_3[1] --value bulk_virial_xy=-c_sxy)

# One bulk disk's fx at step 300 moved by 1e-6.
awk '/^ITEM: TIMESTEP/ { getline s; print; print s; step = s; next }
     /^ITEM: ATOMS/ { atoms = 1; print; next } /^ITEM:/ { atoms = 0 }
     atoms && step == 300 && $2 == 1 && !done { $8 = sprintf("%.17g", $8 + 1e-6); id = $1; done = 1 }
     { print } END { print id > "perturbed.id" }' gate.dump > perturbed.dump
id=$(cat perturbed.id)
"$gs" check perturbed.dump "${args[@]}" --json perturbed.json > perturbed.out 2>&1
rc=$?
check "a force off by 1e-6 disagrees (exit $rc)" test "$rc" -eq 1
check "the disagreement names atom id $id" grep -q "force (cells).*at atom id $id, step 300" perturbed.out
check "JSON names the worst atom" grep -q "\"worst_atom_id\": $id" perturbed.json

# The same dump written with LAMMPS's default %g: not judged.
awk '/^ITEM:/ { print; hdr = ($2 == "TIMESTEP" || $2 == "NUMBER" || $2 == "BOX") ? 1 : 0; next }
     hdr { print; next } NF == 9 { printf "%d %d %g %g %g %g %g %g %g\n", $1, $2, $3, $4, $5, $6, $7, $8, $9; next }
     { print }' gate.dump > low.dump
"$gs" check low.dump "${args[@]}" --json low.json > low.out 2>&1
rc=$?
check "a %g dump is not judged (exit $rc)" test "$rc" -eq 2
check "it says too few digits" grep -q "too few digits" low.out
check "JSON says not_judged" grep -q '"verdict": "not_judged"' low.json

# LAMMPS's write_data file (shuffled ids, no granshear comment) and the last frame's forces.
awk '/^ITEM: TIMESTEP/ { getline s; step = s } /^ITEM: ATOMS/ { on = (step == 500); print "id,fx,fy"; next }
     /^ITEM:/ { on = 0 } on && NF == 9 { print $1 "," $8 "," $9 }' gate.dump | awk 'NR == 1 || $0 != "id,fx,fy"' > last.csv
"$gs" forces final.data -o final.json > /dev/null 2>&1
check "forces reads LAMMPS's write_data file" grep -q '"walled": true' final.json
"$gs" check final.data --forces last.csv --half-step-dt 0.05 > final.out 2>&1
rc=$?
cat final.out
check "write_data state and last forces agree (exit $rc)" test "$rc" -eq 0

# Bad input: a column that is not there.
"$gs" check gate.dump --values walls.txt --value top_force_x=f_9 --json bad.json > bad.out 2>&1
rc=$?
check "an unknown column is bad input (exit $rc)" test "$rc" -eq 2
check "it names the column" grep -q "no column 'f_9'" bad.out

echo "$passes passed, $failures failed"
test "$failures" -eq 0
