#!/usr/bin/env python3
"""How close each automatic weight solver comes to a character's own (artist's)
weights: `skinning evaluate CHARACTER --poses reference --deformer lbs` for every
solver and handle selector, summarised as a Markdown table (docs/formats.md).

  python3 tools/weight_solver_table.py [--cli build/bin/skinning] CHARACTER...

Per row: the mean over the clip's frames of the per-frame RMS distance to the
file's own skinning, and the largest distance over all frames, both in percent
of the bounding-box diagonal (results.csv's rms_percent and max_percent).
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

SOLVERS = ["harmonic", "biharmonic", "bbw", "heat"]
SELECTORS = ["cylinder", "geometric"]


def evaluate(cli, character, selector, solver, folder):
    out = os.path.join(folder, f"{selector}-{solver}")
    subprocess.run([cli, "evaluate", character, "--poses", "reference", "--handles", selector, "--solver", solver,
                    "--deformer", "lbs", "--no-plots", "--fresh", "--out-dir", out],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "results.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{character}: no rows for {selector}/{solver}")
    rms = [float(r["rms_percent"]) for r in rows]
    largest = max(float(r["max_percent"]) for r in rows)
    return sum(rms) / len(rms), largest, len(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cli", default="build/bin/skinning")
    parser.add_argument("characters", nargs="+")
    args = parser.parse_args()
    print("| character | solver | handles | RMS, mean over the clip (% of diagonal) | max (% of diagonal) |")
    print("|---|---|---|---:|---:|")
    with tempfile.TemporaryDirectory() as folder:
        for character in args.characters:
            name = os.path.basename(character)
            for solver in SOLVERS:
                for selector in SELECTORS:
                    mean, largest, frames = evaluate(args.cli, character, selector, solver, folder)
                    print(f"| {name} | {solver} | {selector} | {mean:.3f} | {largest:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
