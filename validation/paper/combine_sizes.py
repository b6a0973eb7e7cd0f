#!/usr/bin/python3
"""Size dependence across several reported studies (report.py fits one study at a time): reads
each REPORT_DIR/size.csv (a later directory wins a size both hold) and fits
Σ_y = Σ_y∞ + B N0^(−η) to Σ_yf and to Σ_yv apart and with one shared Σ_y∞ (standard errors as
weights, parameter errors from the fit's covariance), compares the two by AIC, and states the
verdict on the paper's "Σ_yf − Σ_yv → 0": the difference of the separate asymptotes with its
error, and which model the AIC prefers. Also the slope of log u_c against log N0, weighted by
the errors of ln u_c (granshear.paper.sizes). Writes markdown on stdout; with -o FILE.md also
into FILE.md, with the headline figure (the paper's Fig. 4 over every size: both yield
stresses, both fits and the shared asymptote) beside it as FILE.png, referenced from FILE.md.
The committed one: combine_sizes.py results/quick results/size512 results/deep1024
results/size2048 results/size4096 -o results/combined_sizes.md
Exit status 0 combined, 2 bad input (one line naming the file or why the sizes do not fit).
usage: combine_sizes.py REPORT_DIR [REPORT_DIR ...] [-o FILE.md]"""
import argparse
import os
import sys

from granshear.files import atomic_write
from granshear.paper import figures, sizes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nThe committed")[0])
    ap.add_argument(
        "report_dirs",
        metavar="REPORT_DIR",
        nargs="*",
        help="a study's report directory (report.py's output, holding size.csv)",
    )
    ap.add_argument("-o", "--out", metavar="FILE.md", help="also write the markdown and FILE.png")
    args = ap.parse_args()
    try:
        combined = sizes.combine(sizes.read_sizes(args.report_dirs))
    except sizes.SizesError as e:
        print(f"combine_sizes.py: {e}", file=sys.stderr)
        sys.exit(2)
    if not args.out:
        print(sizes.markdown(combined), end="")
        return
    stem = os.path.splitext(args.out)[0]
    png = os.path.basename(stem) + ".png"
    figures.draw_headline(combined, os.path.dirname(os.path.abspath(args.out)), png)
    text = sizes.markdown(combined, png)
    atomic_write(args.out, text)
    print(text, end="")


if __name__ == "__main__":
    main()
