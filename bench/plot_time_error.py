#!/usr/bin/env python3
"""Plots run time (log) against PSNR per renderer, marking each renderer's Pareto front (no
other setting of it is both faster and more accurate), one panel per case.

    bench/plot_time_error.py bench/results/render-512.csv bench/results/render-512.png
    bench/plot_time_error.py bench/results/suite.csv bench/results/suite-time-psnr.png

Reads a bench_render CSV (case, renderer, median_ms_per_frame, psnr_db), the suite's
suite.csv from `vvis bench --quick|--full` (rows of sections matrix and narrow-tf; a panel
per case, transfer function and image size), or the renderers.csv of `vvis bench FILE`
(renderer, median_ms, psnr_db: one panel, titled with the CSV's path).
Rows without a finite PSNR (renderers that show other quantities, rows not run) are left
out.

    bench/plot_time_error.py out/renderers.csv out/renderers-time-psnr.png

Needs python3-matplotlib (Debian), installed by scripts/install-deps.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Identical images have an infinite PSNR; they are drawn at this height.
PSNR_CAP = 100.0


def pareto(points):
    """Points (ms, psnr) not dominated by a faster-and-at-least-as-accurate one; of equal
    times the more accurate one (the same rule as src/app/bench_suite_rows.cpp)."""
    front = []
    for ms, db in sorted(points, key=lambda p: (p[0], -p[1])):
        if not front or db > front[-1][1]:
            front.append((ms, db))
    return front


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def panels(rows, name):
    """{panel title: [(renderer, ms, psnr)]} for any of the CSV layouts, in order of
    appearance; name titles the one panel of a renderers.csv."""
    out = {}
    suite = rows and "section" in rows[0]
    single = rows and "case" not in rows[0] and not suite
    for r in rows:
        if suite:
            if r["section"] not in ("matrix", "narrow-tf"):
                continue
            title = f'{r["section"]}: {r["case"]} {r["tf"]} {r["width"]}x{r["height"]}'
            ms = number(r["median_ms"])
        elif single:
            title = name
            ms = number(r["median_ms"])
        else:
            title = r["case"]
            ms = number(r["median_ms_per_frame"])
        db = number(r["psnr_db"])
        if math.isnan(ms) or math.isnan(db) or ms <= 0:
            continue
        out.setdefault(title, []).append((r["renderer"], ms, min(db, PSNR_CAP)))
    return out


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    cases = panels(rows, sys.argv[1])
    if not cases:
        print(f"{sys.argv[1]}: no rows with a time and a PSNR", file=sys.stderr)
        return 1
    columns = min(3, len(cases))
    lines = (len(cases) + columns - 1) // columns
    fig, axes = plt.subplots(lines, columns, figsize=(6 * columns, 4.5 * lines), squeeze=False)
    for ax in axes.flat[len(cases):]:
        ax.set_visible(False)
    for ax, (title, points) in zip(axes.flat, cases.items()):
        for renderer in sorted({p[0] for p in points}):
            pts = [(p[1], p[2]) for p in points if p[0] == renderer]
            dots = ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, alpha=0.5,
                              label=renderer)
            front = pareto(pts)
            ax.plot([p[0] for p in front], [p[1] for p in front], "-o", ms=4,
                    color=dots.get_facecolor()[0])
        ax.set_xscale("log")
        ax.set_xlabel("median ms per frame (log)")
        ax.set_ylabel("PSNR dB against the reference")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("run time against error (lines: each renderer's Pareto front)")
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(sys.argv[2], dpi=80)
    return 0


if __name__ == "__main__":
    sys.exit(main())
