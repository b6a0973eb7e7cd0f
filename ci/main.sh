#!/usr/bin/env bash
# The main job on the embedded default scene: quench a periodic packing of 1024 disks at
# φ = 0.85, run it on both engines, print their agreement and speed. Extra arguments go to
# `granshear demo` (see `build/granshear demo --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "granshear: building (log in build.log) ..."
bash ci/build.sh > build.log 2>&1 || { cat build.log; exit 1; }
exec build/granshear demo "$@"
