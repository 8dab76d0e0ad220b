#!/usr/bin/env python3
"""Plots frame time (log) against PSNR for the texture plans `vvis budget --csv` measured,
one marker per layout, marker size by texture memory.

    bench/plot_budget.py out/budget.csv out/budget.png

Needs python3-matplotlib (Debian), installed by scripts/install-deps.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    rows = [r for r in csv.DictReader(open(sys.argv[1]))
            if r["frame_ms"] not in ("", "nan") and not math.isnan(float(r["frame_ms"]))]
    if not rows:
        print("plot_budget: no measured plans in " + sys.argv[1], file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for layout in sorted({r["layout"] for r in rows}):
        pts = [r for r in rows if r["layout"] == layout and r["stacks"] in ("1", "2")]
        ax.scatter([float(r["frame_ms"]) for r in pts], [float(r["psnr_db"]) for r in pts],
                   s=[8 + float(r["bytes"]) / 2**20 for r in pts], alpha=0.6,
                   label=layout + " (size: MiB)")
    ax.set_xscale("log")
    ax.set_xlabel("frame time, ms (log)")
    ax.set_ylabel("PSNR against the CPU reference, dB")
    ax.set_title("texture plans within the budget")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
