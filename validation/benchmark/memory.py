#!/usr/bin/python3
"""Peak memory and checkpoint size of a run against its length (issue 11): the default shear
scene with a sample every step, run to strain 1 and to strain 100 (and any others given).
With the time series and the dump streamed to disk and the averages accumulated in O(log n),
neither should grow with the run. Prints one row per strain: steps, wall time, peak RSS of the
granshear process, checkpoint bytes, timeseries.csv bytes, and the ratios to the first row.
Exit status 2, one line, when the granshear program is missing or --strains is not a list of
positive numbers; 1 when a run fails."""
import argparse
import os
import subprocess
import sys
import tempfile
import time

from granshear.lammps.runner import BadArguments, program_path
from granshear.scenes import write_scene


def strains_arg(text):
    """--strains: comma-separated positive numbers."""
    try:
        strains = [float(s) for s in text.split(",")]
    except ValueError:
        strains = []
    if not strains or not all(s > 0 for s in strains):
        raise BadArguments(f"--strains {text!r}: expected comma-separated positive numbers")
    return strains


def main():
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("granshear", help="path to the granshear binary")
    p.add_argument("--strains", default="1,100", help="comma-separated run lengths (strain)")
    p.add_argument(
        "--checkpoint-every",
        type=int,
        default=20000,
        help="steps between checkpoints (so that one exists to be measured)",
    )
    p.add_argument("--keep", help="keep the run directories under this directory")
    a = p.parse_args()
    try:
        program_path(a.granshear)
        strains = strains_arg(a.strains)
    except BadArguments as e:
        sys.stderr.write(f"memory.py: {e}\n")
        sys.exit(2)
    base = a.keep or tempfile.mkdtemp(prefix="granshear-memory-")
    os.makedirs(base, exist_ok=True)
    print(
        f"{'strain':>7} {'steps':>9} {'seconds':>8} {'peak RSS (MB)':>14} {'checkpoint (B)':>15} "
        f"{'timeseries (B)':>15} {'RSS ratio':>9} {'ckpt ratio':>10}"
    )
    first = None
    for strain in strains:
        d = os.path.join(base, f"strain{strain:g}")
        scene = os.path.join(base, f"strain{strain:g}.toml")
        run = dict(strain=strain, sample_every=1, checkpoint_every=a.checkpoint_every)
        write_scene(scene, {"run": dict(run, progress=False)})
        t0 = time.time()
        proc = subprocess.Popen(
            [a.granshear, "run", scene, "--overwrite", "-o", d], stdout=subprocess.DEVNULL
        )
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.time() - t0
        if status != 0:
            sys.exit(f"memory.py: granshear run failed (status {status}) for strain {strain}")
        rss = usage.ru_maxrss / 1024.0  # kB on Linux
        ckpt = os.path.getsize(os.path.join(d, "checkpoint.txt"))
        series = os.path.getsize(os.path.join(d, "timeseries.csv"))
        steps = sum(1 for _ in open(os.path.join(d, "timeseries.csv"))) - 1
        first = first or (rss, ckpt)
        print(
            f"{strain:>7g} {steps:>9} {seconds:>8.1f} {rss:>14.1f} {ckpt:>15} {series:>15} "
            f"{rss / first[0]:>9.3f} {ckpt / first[1]:>10.3f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
