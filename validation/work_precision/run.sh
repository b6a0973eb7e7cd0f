#!/usr/bin/env bash
# One command for the integrator study: builds, runs the work–precision and stability sweeps
# against CVODE, and plots. Outputs in validation/work_precision/output/:
# work_precision.csv, work_precision.png, stability.csv, stability.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash ci/build.sh > build.log 2>&1 || { cat build.log; exit 1; }
out=validation/work_precision/output
mkdir -p "$out"
build/granshear_study_integrators "$out"
/usr/bin/python3 validation/work_precision/plot.py "$out"
cat "$out/stability.md"
