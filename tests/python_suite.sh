#!/usr/bin/env bash
# The Python package's pytest suite (tests/python/) under coverage, its subprocesses included
# (a sitecustomize on PYTHONPATH starts coverage in every Python the suite runs, commands in
# validation/ too), then the package's line coverage, which must be at least 85%.
# Arguments: source dir, build dir, scratch dir.
set -euo pipefail
src=$1 build=$2 work=$3
rm -rf "$work"
mkdir -p "$work/site"
printf 'import coverage\n\ncoverage.process_startup()\n' > "$work/site/sitecustomize.py"
export COVERAGE_PROCESS_START=$src/tests/python/coveragerc COVERAGE_FILE=$work/.coverage
export PYTHONPATH=$work/site:$build/python
cd "$work"
/usr/bin/python3 -m pytest -q -p no:cacheprovider "$src/tests/python"
/usr/bin/python3 -m coverage combine -q
echo "== line coverage of the granshear package (tests/python/ and the commands they run)"
/usr/bin/python3 -m coverage report --fail-under=85
