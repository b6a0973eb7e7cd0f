#!/usr/bin/python3
"""The LAMMPS input script equivalent to a granshear scene run from a packing file (SPEC §7):
pair granular with the scene's ε and b, the walls of its shear mode, its dt, run length and
sampling interval (thermo: step, top and bottom wall forces, bulk pair stress sum, the top's x
and v_x). The linear-profile constraint has no LAMMPS counterpart and is refused."""
import argparse
import math
import subprocess
import sys
import tomllib

from lammps_common import box_of, lammps_header, shear_script

ap = argparse.ArgumentParser(
    description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
)
ap.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
ap.add_argument("scene_path", metavar="SCENE.toml", help="the granshear scene")
ap.add_argument("data", metavar="PACKING.data", help="the packing it runs from")
ap.add_argument("out", metavar="OUT.in", help="the LAMMPS input written")
args = ap.parse_args()
granshear, scene_path, data, out = args.granshear, args.scene_path, args.data, args.out
r = subprocess.run([granshear, "scene", scene_path], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(r.stderr.strip())
scene = tomllib.loads(r.stdout)  # every default filled in by granshear itself
sh, run, inter = scene["shear"], scene["run"], scene["interaction"]
if sh["linear_profile"]:
    sys.exit(f"{scene_path}: [shear] linear_profile = true has no LAMMPS equivalent: allowed false")
dt = run["dt"]
if "time" in run:
    steps = math.ceil(run["time"] / dt)
else:
    steps = math.ceil(run["strain"] / (sh["rate"] * dt))
if sh["mode"] == "none":
    text = (
        lammps_header(data, inter["damping"], inter["epsilon"])
        + "\n".join(
            [
                "fix 1 all nve",
                "fix 2 all enforce2d",
                f"timestep {dt!r}",
                f"thermo {run['sample_every']}",
                "thermo_modify norm no format float %.17g",
                f"run {steps}",
            ]
        )
        + "\n"
    )
else:
    text = shear_script(
        data,
        sh["mode"],
        dt,
        steps,
        sh["rate"],
        sh["stress"],
        run["sample_every"],
        damping=inter["damping"],
        epsilon=inter["epsilon"],
    )
lx, ly = box_of(data)
open(out, "w").write(
    f"# granshear scene {scene_path} on {data}: L_x {lx!r}, L_y {ly!r}, {steps} steps\n" + text
)
print(f"wrote {out}: {steps} steps of dt {dt:g}, shear mode {sh['mode']}")
