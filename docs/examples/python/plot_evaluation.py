#!/usr/bin/env python3
"""Plots of a `skinning evaluate` report (run by the command itself when
python3-matplotlib is installed, or by hand):

    plot_evaluation.py REPORT_DIR

reads REPORT_DIR/results.csv and timings.csv and writes, as PNG into REPORT_DIR:
  volume_vs_twist.png    volume ratio against the twist angle, per character and deformer; poses whose
                         surface intersects itself are ringed (their volume is not a volume)
  collapse_vs_twist.png  twist collapse (smallest cross-section / rest) against the twist angle
  error_per_example.png  RMS distance to the ground truth per example (examples and leave-one-out)
  time_per_frame.png     deform time per frame against the vertex count, per deformer (log-log)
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
        figure.savefig(path + ".partial.png", dpi=110, bbox_inches="tight")
        os.replace(path + ".partial.png", path)
        plt.close(figure)
        written.append(name)

    # Twist sweeps: per (character, deformer, bone), metric against the angle.
    for metric, name, label in (("volume_ratio", "volume_vs_twist.png", "volume / rest volume"),
                                ("twist_collapse", "collapse_vs_twist.png", "smallest cross-section / rest")):
        curves = defaultdict(list)
        for r in rows:
            if r["pose_set"] == "stress" and number(r["bend_degrees"]) == 0 and number(r[metric]) is not None:
                crossing = (number(r.get("self_intersecting_faces")) or 0) > 0
                curves[(r["character"], r["deformer"], r["bone"])].append(
                    (number(r["twist_degrees"]), number(r[metric]), crossing))
        if not curves:
            continue
        # One panel per character; one color per deformer in every panel, one line style per bone.
        characters = sorted({c for c, _, _ in curves})
        deformers = sorted({d for _, d, _ in curves})
        colors = {d: plt.get_cmap("tab10")(i % 10) for i, d in enumerate(deformers)}
        styles = ["-", "--", ":", "-."]
        flagged = False
        columns = min(len(characters), 3)
        rows_ = (len(characters) + columns - 1) // columns
        figure, axes = plt.subplots(rows_, columns, figsize=(4.2 * columns + 1.8, 3.4 * rows_), squeeze=False,
                                    sharey=True)
        for k, character in enumerate(characters):
            axis = axes[k // columns][k % columns]
            bones = sorted({b for c, _, b in curves if c == character}, key=int)
            for (c, deformer, bone), points in sorted(curves.items()):
                if c != character:
                    continue
                points.sort()
                axis.plot([p[0] for p in points], [p[1] for p in points], marker="o", markersize=3,
                          color=colors[deformer], linestyle=styles[bones.index(bone) % len(styles)],
                          label=deformer if len(bones) == 1 else f"{deformer}, bone {bone}")
                # Poses where the surface passes through itself: a hollow ring (their volume is not a volume).
                crossing = [p for p in points if p[2]]
                if crossing:
                    axis.plot([p[0] for p in crossing], [p[1] for p in crossing], linestyle="none", marker="o",
                              markersize=8, markerfacecolor="none", markeredgecolor=colors[deformer])
                    flagged = True
            axis.set_title(character + (f" (bone {bones[0]})" if len(bones) == 1 else ""), fontsize=9)
            axis.set_xlabel("twist about the bone axis (degrees)", fontsize=8)
            axis.grid(alpha=0.3)
            if k % columns == 0:
                axis.set_ylabel(label, fontsize=8)
        for k in range(len(characters), rows_ * columns):
            axes[k // columns][k % columns].axis("off")
        handles, names = [], []
        for axis in axes.flat:
            for h, n in zip(*axis.get_legend_handles_labels()):
                if n not in names:
                    handles.append(h)
                    names.append(n)
        figure.legend(handles, names, fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 0.95))
        figure.suptitle(f"{label} under twist" + ("  (ringed: the surface intersects itself)" if flagged else ""),
                        fontsize=10)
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

    # Deform time per frame against the vertex count: the median over a cell's poses, one line per deformer.
    times = defaultdict(list)
    for r in timings:
        if number(r.get("deform_ms")) is not None and number(r.get("vertices")):
            times[(r["deformer"], int(number(r["vertices"])), r["character"])].append(number(r["deform_ms"]))
    if times:
        figure, axis = plt.subplots(figsize=(7.5, 4.4))
        lines = defaultdict(list)
        for (deformer, vertices, character), values in times.items():
            values.sort()
            lines[deformer].append((vertices, values[len(values) // 2], character))
        for deformer, points in sorted(lines.items()):
            points.sort()
            axis.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=deformer)
        top = {}
        for points in lines.values():
            for vertices, ms, character in points:
                top[vertices] = (max(ms, top.get(vertices, (0, ""))[0]), character)
        for vertices, (ms, character) in top.items():
            axis.annotate(character, (vertices, ms), xytext=(0, 6), textcoords="offset points", fontsize=7,
                          color="0.35", ha="center")
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("vertices")
        axis.set_ylabel("deform time per frame (ms, median over poses)")
        axis.set_title("time per frame against mesh size (one thread per cell)")
        axis.grid(alpha=0.3, which="both")
        axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        save(figure, "time_per_frame.png")
    for name in written:
        print(name)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
