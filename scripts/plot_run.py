#!/usr/bin/env python3
"""Plots explored volume against simulated time for one voxplore-sim output folder.

Usage: plot_run.py OUT_DIR  (reads volume.csv and summary.json, writes volume.png)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = sys.argv[1]
    t, v, o = [], [], []
    with open(os.path.join(out, "volume.csv"), newline="") as f:
        for row in csv.DictReader(f):
            t.append(float(row["t_s"]))
            v.append(float(row["explored_m3"]))
            o.append(float(row["observed_m3"]))
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=120)
    ax.plot(t, v, color="tab:blue", lw=1.6, label=f"explored, {s['planner']} (seed {s['seed']})")
    ax.plot(t, o, color="tab:green", lw=1.2, label="observed and observable (coverage)")
    obs = s.get("observable_m3", 0.0)
    if obs > 0:
        ax.axhline(obs, color="0.4", ls="--", lw=1.0, label=f"observable volume {obs:.0f} m³")
        ax.axhline(0.95 * obs, color="0.6", ls=":", lw=1.0, label="95 % of observable")
        ax.set_ylim(top=1.08 * max(max(v), obs))
    for key, style in (("time_to_95_s", "tab:orange"), ("time_to_99_s", "tab:red")):
        if s.get(key) is not None and s[key] > 0:
            ax.axvline(s[key], color=style, lw=0.8, alpha=0.7,
                       label=f"{key[8:10]} % coverage at {s[key]:.0f} s")
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel("explored volume [m³]")
    ax.set_title(f"{s['scene']}: coverage {100 * s['coverage']:.1f} %, "
                 f"{s['collisions']} collision(s), end: {s['end_reason']}")
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    fig.text(0.01, 0.01, "explored: every known voxel, also inside thin walls, behind surfaces and around the body; "
             "coverage: only the observable ones a sensor saw", fontsize=7, color="0.35")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(os.path.join(out, "volume.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
