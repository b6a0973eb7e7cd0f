#!/bin/sh
# A fake lmp: a LAMMPS built without the GRANULAR package. It prints what such a build prints
# on `pair_style granular` and exits 1 (for `-h`, a help text without GRANULAR).
if [ "${1:-}" = "-h" ]; then
  printf '\nLarge-scale Atomic/Molecular Massively Parallel Simulator - 29 Sep 2021 - fake, no GRANULAR\n\nInstalled packages:\n\nKSPACE MANYBODY MOLECULE \n\n'
  exit 0
fi
echo "LAMMPS (29 Sep 2021 - fake, no GRANULAR)"
echo "Reading data file ..."
echo "ERROR: Unrecognized pair style 'granular' (src/force.cpp:271)"
echo "Last command: pair_style granular"
exit 1
