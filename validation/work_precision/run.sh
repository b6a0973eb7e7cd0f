#!/usr/bin/env bash
# One command for the integrator study: builds, runs the work–precision and stability sweeps
# against CVODE (about 20 s), and plots. Outputs in validation/work_precision/output/:
# work_precision.csv, work_precision.png, stability.csv, stability.md.
# With --sheared [R [F]] it also runs the sheared flow-curve point at several dt against dt/8 over R
# realizations (default 6; about 6 minutes on 2 cores) and the bias extrapolation over F
# realizations at dt up to the stability bound (default 64; about 20 minutes more): sheared.csv,
# sheared_fit.csv, sheared.md. SCRATCH=DIR keeps the runs there (a rerun reuses finished runs).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash ci/build.sh > build.log 2>&1 || { cat build.log; exit 1; }
out=validation/work_precision/output
mkdir -p "$out"
build/granshear_study_integrators "$out"
/usr/bin/python3 validation/work_precision/plot.py "$out"
cat "$out/stability.md"
if [ "${1:-}" = "--sheared" ]; then
  scratch=${SCRATCH:-$(mktemp -d)}
  [ -n "${SCRATCH:-}" ] || trap 'rm -rf "$scratch"' EXIT
  /usr/bin/python3 validation/work_precision/sheared.py build/granshear "$scratch" "${2:-6}" "${3:-64}"
  cp "$scratch/sheared.csv" "$scratch/sheared_fit.csv" "$scratch/sheared.md" "$out/"
fi
