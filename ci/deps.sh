#!/usr/bin/env bash
# Installs, with apt-get, whatever granshear needs that this Debian machine does not have yet.
# With LMP set (your own LAMMPS command, e.g. LMP=/opt/lammps/bin/lmp or "mpirun -np 2 lmp_mpi"),
# Debian's lammps is not installed: the oracle scripts and ctest use $LMP instead.
set -euo pipefail
packages=(cmake g++ make clang-format libeigen3-dev libsundials-dev libgtest-dev libgmock-dev libssl-dev
          librapidcheck-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
          libbenchmark-dev python3-numpy python3-scipy python3-matplotlib python3-tomli-w
          openmpi-bin python3-mpi4py libxxhash-dev libhwy-dev clang-14 libfuzzer-14-dev libomp-14-dev
          black flake8 pybind11-dev python3-dev python3-pytest python3-gsd python3-ase
          python3-hypothesis python3-coverage valgrind)
if [ -n "${LMP:-}" ]; then
  echo "ci/deps.sh: LMP is set ($LMP): not installing Debian's lammps"
else
  packages+=(lammps)
fi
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
