#!/usr/bin/env bash
# Configures and builds granshear in build/ (Release, warnings as errors).
set -euo pipefail
cd "$(dirname "$0")/.."
bash ci/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRANSHEAR_WERROR=ON
cmake --build build -j"$(nproc)"
