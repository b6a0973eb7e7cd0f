#!/usr/bin/python3
"""How far LAMMPS's mass is from granshear's: granshear writes density = m/((4 pi/3) r^3), LAMMPS's
read_data multiplies it back (atom_style sphere, 2D as 3D). For 23 size ratios from 1 to 7.5 and
5 masses from 0.5 to 3.3, prepares a periodic packing of N0 = 64 (random placement; masses do not
depend on walls, and a walled N0 = 64 at phi 0.85 has too few boundary disks for granshear from
size ratio 3 on), lets LAMMPS read it and counts, per disk, the representable doubles between
LAMMPS's mass and granshear's (ulps). Prints the histogram and the largest; the README's "within
2 ulp" is this script's figure, and ctest lammps_read_data checks it on two of these cases.

exit status: 0 measured; 2 bad arguments (one line: no granshear program, ...); 3 crashed (LAMMPS
or granshear failed, its last lines printed)."""
import argparse
import os
from collections import Counter

from granshear.lammps.cases import MASS_MASSES as MASSES
from granshear.lammps.cases import MASS_RATIOS as RATIOS
from granshear.lammps.cases import mass_scene
from granshear.lammps.compare import bad, guarded, lammps_read, ulps
from granshear.lammps.runner import LMP_HELP, BadArguments, prepare, program_path
from granshear.scenes import full_scene


def run(a):
    work = os.path.abspath(a.work)
    os.makedirs(work, exist_ok=True)
    counted, default = Counter(), Counter()
    inter = full_scene({})["interaction"]
    for i, ratio in enumerate(RATIOS):
        for mass in MASSES:
            name = os.path.join(work, f"p{i}_{mass}")
            data = prepare(a.granshear, mass_scene(ratio, mass), name + ".toml", name + ".data")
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
    a = ap.parse_args()
    try:
        a.granshear = program_path(a.granshear)
    except BadArguments as e:
        bad(ap.prog, e)
    guarded("mass_ulps", run, a, work=a.work)


if __name__ == "__main__":
    main()
