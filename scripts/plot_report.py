#!/usr/bin/env python3
"""Plots explored volume and reconstruction recall against simulated time for several
voxplore-sim runs: per scene, one curve per planner (mean over seeds) with the min-max band
over seeds (thesis Figures 4.1 and 4.5).

Usage: plot_report.py OUT_DIR RUN_DIR...   (writes volume_<scene>.png and recall_<scene>.png)
"""
import csv
import json
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_series(path, column):
    t, v = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t.append(float(row["t_s"]))
            v.append(float(row[column]))
    return np.array(t), np.array(v)


def band_plot(out, scene, runs, filename, column, ylabel, title):
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    for planner, series in sorted(runs.items()):
        t_end = max(t[-1] for t, _ in series)
        grid = np.linspace(0.0, t_end, 600)
        # A run that ended early keeps its last value (its plateau).
        ys = np.array([np.interp(grid, t, v, right=v[-1]) for t, v in series])
        line, = ax.plot(grid, ys.mean(axis=0), lw=1.6, label=f"{planner} ({len(series)} seeds)")
        ax.fill_between(grid, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{scene}: {title}")
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, filename))
    plt.close(fig)


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = sys.argv[1]
    volume = defaultdict(lambda: defaultdict(list))
    recall = defaultdict(lambda: defaultdict(list))
    for d in sys.argv[2:]:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        volume[s["scene"]][s["planner"]].append(read_series(os.path.join(d, "volume.csv"), "explored_m3"))
        rp = os.path.join(d, "recall.csv")
        if os.path.exists(rp):
            t, v = read_series(rp, "recall")
            if len(t) > 0:
                recall[s["scene"]][s["planner"]].append((t, v))
    for scene, runs in volume.items():
        band_plot(out, scene, runs, f"volume_{scene}.png", "explored_m3", "explored volume [m³]",
                  "explored volume, mean and min-max over seeds")
    for scene, runs in recall.items():
        band_plot(out, scene, runs, f"recall_{scene}.png", "recall", "recall at 4 cm",
                  "reconstruction recall, mean and min-max over seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
