#!/usr/bin/env bash
# Installs, with apt-get, whatever granshear needs that this Debian machine does not have yet.
set -euo pipefail
packages=(cmake g++ make clang-format libeigen3-dev libsundials-dev libgtest-dev libgmock-dev
          librapidcheck-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
          libbenchmark-dev python3-numpy python3-scipy python3-matplotlib lammps openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "ci/deps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
