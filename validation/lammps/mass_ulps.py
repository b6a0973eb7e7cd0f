#!/usr/bin/python3
"""How far LAMMPS's mass is from granshear's: granshear writes density = m/((4 pi/3) r^3), LAMMPS's
read_data multiplies it back (atom_style sphere, 2D as 3D). For 23 size ratios from 1 to 7.5 and
5 masses from 0.5 to 3.3, prepares a walled packing of N0 = 64 (random placement), lets LAMMPS read
it and counts, per disk, the representable doubles between LAMMPS's mass and granshear's (ulps).
Prints the histogram and the largest; the README's "within 2 ulp" is this script's figure, and
ctest lammps_read_data checks it on two of these cases."""
import argparse
import os
import struct
import subprocess
from collections import Counter

from lammps_common import LMP_HELP, lmp_command

ap = argparse.ArgumentParser(
    description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
)
ap.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
ap.add_argument("lmp", metavar="LMP", help=LMP_HELP)
ap.add_argument("work", metavar="WORKDIR", help="scratch directory (created)")
args = ap.parse_args()


def bits(v):
    return struct.unpack("<q", struct.pack("<d", v))[0]


def main():
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    ratios = sorted({1.0 + 0.05 * k for k in range(21)} | {1.4, 3.0, 7.5})
    masses = [0.5, 0.7, 1.0, 2.5, 3.3]
    ulps, default = Counter(), Counter()
    for i, ratio in enumerate(ratios):
        for mass in masses:
            name = os.path.join(work, f"p{i}_{mass}")
            open(name + ".toml", "w").write(
                f'[packing]\nN0 = 64\nminimizer = "none"\n[interaction]\n'
                f"size_ratio = {ratio!r}\nmass = {mass!r}\n"
            )
            subprocess.run(
                [args.granshear, "prepare", name + ".toml", "-o", name + ".data"],
                check=True,
                capture_output=True,
            )
            open(name + ".in", "w").write(
                f"units lj\ndimension 2\natom_style sphere\nread_data {name}.data\n"
                f"write_dump all custom {name}.dump id diameter mass modify "
                f"format float %.17g\n"
            )
            subprocess.run(
                lmp_command(args.lmp) + ["-in", name + ".in", "-log", "none", "-screen", "none"],
                check=True,
                cwd=work,
            )
            lines = open(name + ".dump").read().split("\n")
            for ln in lines[lines.index("ITEM: ATOMS id diameter mass") + 1 :]:
                if ln.strip():
                    _, d, m = ln.split()
                    u = bits(float(m)) - bits(mass)
                    ulps[u] += 1
                    if ratio == 1.4 and mass == 1.0:
                        default[(float(d), u)] += 1
    n = sum(ulps.values())
    print(f"{len(ratios)} size ratios x {len(masses)} masses, {n} disks")
    for u in sorted(ulps):
        print(f"  {u:+d} ulp: {ulps[u]:6d} ({ulps[u] / n:.1%})")
    print(f"largest: {max(abs(u) for u in ulps)} ulp")
    print("default scene (diameter, ulp): disks", dict(default))


main()
