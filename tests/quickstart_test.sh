#!/usr/bin/env bash
# The README's quick starts as printed (issue 23 §3): the shell block between its quickstart
# markers (all but the build line) in a scratch directory beside build/ and validation/, then
# the pytest example passing, and failing with its planted bug as the README says.
# usage: quickstart_test.sh SOURCE_DIR BUILD_DIR WORKDIR
set -u
src=$1 build=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
ln -s "$build" build && ln -s "$src/validation" validation
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
sed -n '/<!-- quickstart:shell -->/,/<!-- \/quickstart:shell -->/p' "$src/README.md" \
  | sed -n '/^```bash$/,/^```$/p' | sed '1d;$d' | grep -v '^bash ci/build.sh' > quickstart.sh
[ "$(wc -l < quickstart.sh)" -ge 4 ] || fail "no quick start found in README.md"
bash -e quickstart.sh > quickstart.out 2>&1 || fail "the shell quick start: $(tail -5 quickstart.out)"
grep -q "verdict: agree" quickstart.out || fail "the shell quick start did not agree"
grep -q "explained by the wrong model k_geometric" quickstart.out || fail "the planted bug not named"
grep -q 'failures="0"' junit.xml || fail "junit.xml has failures"
export PYTHONPATH=$build/python
py=(/usr/bin/python3 -m pytest -q -p no:cacheprovider "$src/validation/gate/test_numpy_gate.py")
"${py[@]}" > pass.out 2>&1 || fail "the pytest example: $(tail -5 pass.out)"
PLANT_BUG=1 "${py[@]}" > bug.out 2>&1 && fail "the pytest example passed with the planted bug"
grep -q "AssertionError: granshear check: disagree (exit 1)" bug.out || fail "no verdict in the failure"
grep -q "explained by the wrong model k_geometric" bug.out || fail "the failure does not name the bug"
echo "quickstart: $failures failures"
[ "$failures" -eq 0 ]
