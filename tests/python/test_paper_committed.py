"""Committed results are what the code at HEAD makes of the committed records: the headline
(combined_sizes.md and its figure, combine_sizes.py over the committed size studies) comes out
byte for byte. (Each study's own report takes minutes of bootstrap fits: reproduced by hand,
`report.py results/STUDY/records.jsonl DIR`, whenever an estimator changes.)"""

import os
import subprocess
import sys

RESULTS = os.path.join(os.path.dirname(__file__), "..", "..", "validation", "paper", "results")
COMMAND = os.path.join(RESULTS, "..", "combine_sizes.py")
STUDIES = ["quick", "size512", "deep1024", "size2048", "size4096"]  # as combined_sizes.md says


def test_the_headline_regenerates_byte_for_byte(tmp_path):
    out = tmp_path / "combined_sizes.md"
    r = subprocess.run(
        [sys.executable, COMMAND, *STUDIES, "-o", str(out)],
        cwd=RESULTS,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    for name in ("combined_sizes.md", "combined_sizes.png"):
        with open(os.path.join(RESULTS, name), "rb") as f:
            assert (tmp_path / name).read_bytes() == f.read(), f"{name} differs from the committed"
