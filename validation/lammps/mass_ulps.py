#!/usr/bin/python3
"""How far LAMMPS's mass is from granshear's: granshear writes density = m/((4 pi/3) r^3), LAMMPS's
read_data multiplies it back (atom_style sphere, 2D as 3D). For 23 size ratios from 1 to 7.5 and
5 masses from 0.5 to 3.3, prepares a walled packing of N0 = 64 (random placement), lets LAMMPS read
it and counts, per disk, the representable doubles between LAMMPS's mass and granshear's (ulps).
Prints the histogram and the largest; the README's "within 2 ulp" is this script's figure, and
ctest lammps_read_data checks it on two of these cases."""
import argparse
import os
from collections import Counter

from granshear.lammps.compare import lammps_read, ulps
from granshear.lammps.runner import LMP_HELP, prepare
from granshear.scenes import full_scene

# The default scene's size ratio and mass (1.4 and 1.0 today) are among them.
RATIOS = sorted({1.0 + 0.05 * k for k in range(21)} | {1.4, 3.0, 7.5})
MASSES = [0.5, 0.7, 1.0, 2.5, 3.3]


def run(a):
    work = os.path.abspath(a.work)
    os.makedirs(work, exist_ok=True)
    counted, default = Counter(), Counter()
    inter = full_scene({})["interaction"]
    for i, ratio in enumerate(RATIOS):
        for mass in MASSES:
            name = os.path.join(work, f"p{i}_{mass}")
            scene = {
                "packing": {"N0": 64, "minimizer": "none"},
                "interaction": {"size_ratio": ratio, "mass": mass},
            }
            data = prepare(a.granshear, scene, name + ".toml", name + ".data")
            for d, m in lammps_read(a.lmp, data, work).values():
                u = ulps(m, mass)
                counted[u] += 1
                if (ratio, mass) == (inter["size_ratio"], inter["mass"]):
                    default[(d, u)] += 1
    n = sum(counted.values())
    print(f"{len(RATIOS)} size ratios x {len(MASSES)} masses, {n} disks")
    for u in sorted(counted):
        print(f"  {u:+d} ulp: {counted[u]:6d} ({counted[u] / n:.1%})")
    print(f"largest: {max(abs(u) for u in counted)} ulp")
    print("default scene (diameter, ulp): disks", dict(default))


def main():
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
    ap.add_argument("lmp", metavar="LMP", help=LMP_HELP)
    ap.add_argument("work", metavar="WORKDIR", help="scratch directory (created)")
    run(ap.parse_args())


if __name__ == "__main__":
    main()
