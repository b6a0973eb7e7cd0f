#!/usr/bin/python3
"""Every LAMMPS comparison of issue 5 in one go, then one table: case, what, quantity, value
(max difference, or a reported figure), tolerance, pass/fail. Writes WORKDIR/comparison.md too.
usage: compare_all.py GRANSHEAR LMP WORKDIR [N0 (256)]"""
import json
import os
import subprocess
import sys
import time

granshear, lmp, work = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
n0 = sys.argv[4] if len(sys.argv) > 4 else "256"
here = os.path.dirname(os.path.abspath(__file__))
os.makedirs(work, exist_ok=True)
table = os.path.join(work, "table.jsonl")
if os.path.exists(table):
    os.remove(table)

runs = [("compare_forces.py", [n0]), ("compare_trajectory.py", [n0, "1000"]),
        ("compare_shear.py", [n0, "500", "velocity"]), ("compare_shear.py", [n0, "500", "force"]),
        ("divergence.py", [n0, "20000", "100"]), ("compare_quench.py", [n0, "20000", "8"]),
        ("compare_statistics.py", [n0, "8"])]
env = dict(os.environ, GRANSHEAR_LAMMPS_TABLE=table)
status = {}
for k, (script, args) in enumerate(runs):
    name = f"{script[:-3]} {' '.join(args)}"
    t0 = time.time()
    r = subprocess.run([sys.executable, os.path.join(here, script), granshear, lmp,
                        os.path.join(work, f"{k}_{script[:-3]}")] + args, env=env,
                       capture_output=True, text=True)
    status[name] = (r.returncode, time.time() - t0)
    if r.returncode not in (0, 1):  # 1 is "a comparison failed": its rows are in the table
        sys.stderr.write(r.stdout + r.stderr)
    print(f"{name}: {'ok' if r.returncode == 0 else 'FAILED'} ({time.time() - t0:.0f} s)", flush=True)

rows = [json.loads(ln) for ln in open(table)] if os.path.exists(table) else []
lines = ["| case | what | quantity | value | tolerance | result |", "|---|---|---|---:|---:|---|"]
for r in rows:
    v = r["value"]
    v = "—" if v is None else str(v) if isinstance(v, int) else f"{v:.2e}"
    t = "—" if r["tolerance"] is None else f"{r['tolerance']:.1e}"
    lines.append(f"| {r['case']} | {r['what']} | {r['quantity']} | {v} | {t} | "
                 f"{'pass' if r['ok'] else '**FAIL**'} |")
failed = sum(not r["ok"] for r in rows)
crashed = [n for n, (rc, _) in status.items() if rc not in (0, 1)]
lines.append("")
lines.append(f"{len(rows) - failed} passed, {failed} failed" +
             (f"; did not finish: {', '.join(crashed)}" if crashed else ""))
open(os.path.join(work, "comparison.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
sys.exit(1 if failed or crashed else 0)
