#!/usr/bin/env python3
"""Plots run time (log) against PSNR per renderer from a bench_render CSV, marking each
renderer's Pareto front (no other setting of it is both faster and more accurate).

    bench/plot_time_error.py bench/results/render-512.csv bench/results/render-512.png

Needs python3-matplotlib (Debian), installed by scripts/install-deps.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pareto(points):
    """Points (ms, psnr) not dominated by a faster-and-at-least-as-accurate one."""
    front = []
    for ms, db in sorted(points):
        if not front or db > front[-1][1]:
            front.append((ms, db))
    return front


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    rows = list(csv.DictReader(open(sys.argv[1])))
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(6 * len(cases), 4.5), squeeze=False)
    for ax, case in zip(axes[0], cases):
        for renderer in sorted({r["renderer"] for r in rows if r["case"] == case}):
            pts = [(float(r["median_ms_per_frame"]), float(r["psnr_db"]), r)
                   for r in rows if r["case"] == case and r["renderer"] == renderer]
            line = ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, alpha=0.5, label=renderer)
            front = pareto([(p[0], p[1]) for p in pts])
            ax.plot([p[0] for p in front], [p[1] for p in front], "-o", ms=4, color=line.get_facecolor()[0])
        ax.set_xscale("log")
        ax.set_xlabel("median ms per frame (log)")
        ax.set_ylabel("PSNR dB against the reference")
        ax.set_title(case)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("run time against error (lines: each renderer's Pareto front)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
