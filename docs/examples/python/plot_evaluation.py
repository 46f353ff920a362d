#!/usr/bin/env python3
"""Plots of a `skinning evaluate` report (run by the command itself when
python3-matplotlib is installed, or by hand):

    plot_evaluation.py REPORT_DIR

reads REPORT_DIR/results.csv and timings.csv and writes, as PNG into REPORT_DIR:
  volume_vs_twist.png    volume ratio against the twist angle, per character and deformer
  collapse_vs_twist.png  twist collapse (smallest cross-section / rest) against the twist angle
  error_per_example.png  RMS distance to the ground truth per example (examples and leave-one-out)
  time_per_frame.png     mean deform time per frame, per character and deformer
Prints the names of the files it wrote, one per line (nothing for a plot without data).
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    return float(text) if text not in ("", None) else None


def main(folder):
    with open(os.path.join(folder, "results.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    timings = []
    if os.path.exists(os.path.join(folder, "timings.csv")):
        with open(os.path.join(folder, "timings.csv"), newline="") as f:
            timings = list(csv.DictReader(f))
    written = []

    def save(figure, name):
        path = os.path.join(folder, name)
        figure.tight_layout()
        figure.savefig(path + ".partial.png", dpi=110)
        os.replace(path + ".partial.png", path)
        plt.close(figure)
        written.append(name)

    # Twist sweeps: per (character, deformer, bone), metric against the angle.
    for metric, name, label in (("volume_ratio", "volume_vs_twist.png", "volume / rest volume"),
                                ("twist_collapse", "collapse_vs_twist.png", "smallest cross-section / rest")):
        curves = defaultdict(list)
        for r in rows:
            if r["pose_set"] == "stress" and number(r["bend_degrees"]) == 0 and number(r[metric]) is not None:
                curves[(r["character"], r["deformer"], r["bone"])].append((number(r["twist_degrees"]), number(r[metric])))
        if not curves:
            continue
        figure, axis = plt.subplots(figsize=(9, 4.2))
        for (character, deformer, bone), points in sorted(curves.items()):
            points.sort()
            axis.plot([p[0] for p in points], [p[1] for p in points], marker="o", markersize=3,
                      label=f"{character} bone {bone}: {deformer}")
        axis.set_xlabel("twist about the bone axis (degrees)")
        axis.set_ylabel(label)
        axis.set_title(f"{label} under twist")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        save(figure, name)

    # Error per example.
    bars = defaultdict(dict)
    for r in rows:
        if r["pose_set"] in ("examples", "loo") and number(r["rms_percent"]) is not None:
            example = r["pose"].replace("without ", "")
            bars[f"{r['character']}: {r['deformer']}" + (" (held out)" if r["pose_set"] == "loo" else "")][example] = \
                number(r["rms_percent"])
    if bars:
        examples = sorted({e for values in bars.values() for e in values})
        figure, axis = plt.subplots(figsize=(9, 4.2))
        width = 0.8 / len(bars)
        for k, (series, values) in enumerate(sorted(bars.items())):
            axis.bar([i + k * width for i in range(len(examples))], [values.get(e, 0) for e in examples], width,
                     label=series)
        axis.set_xticks([i + 0.4 - width / 2 for i in range(len(examples))], examples)
        axis.set_yscale("log")
        axis.set_ylabel("RMS distance to the example (% of the diagonal)")
        axis.set_title("error per example")
        axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        save(figure, "error_per_example.png")

    # Deform time per frame.
    times = defaultdict(list)
    for r in timings:
        if number(r.get("deform_ms")) is not None:
            times[(r["character"], r["deformer"])].append(number(r["deform_ms"]))
    if times:
        figure, axis = plt.subplots(figsize=(7, 4.2))
        keys = sorted(times)
        axis.bar(range(len(keys)), [sum(v) / len(v) for v in (times[k] for k in keys)])
        axis.set_xticks(range(len(keys)), [f"{c}\n{d}" for c, d in keys], fontsize=7)
        axis.set_ylabel("deform time per frame (ms)")
        axis.set_title("time per frame (one thread)")
        save(figure, "time_per_frame.png")
    for name in written:
        print(name)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
