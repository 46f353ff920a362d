#!/usr/bin/env python3
"""Volume of a character along its animation under LBS and DQS (docs/python.md).

Solves harmonic weights once (the hosts' default handles), binds "lbs" on one
session and "dqs" on a second one given the same weights (set_weights), samples
the animation at --frames instants, and plots each method's enclosed volume
relative to the rest volume. Linear blend skinning is known to lose volume at
bent joints (the "candy wrapper"); dual quaternion skinning much less.

The volume is the divergence theorem's sum over triangles of
det(a - o, b - o, c - o) / 6. It is independent of the origin o only for a
closed mesh (every undirected edge in exactly two triangles, oriented
consistently), which the script checks: for a closed mesh o is the world
origin; otherwise o is the deformed mesh's vertex centroid of each frame, and
the plot's title says so.

    PYTHONPATH=build/python python3 docs/examples/python/compare_lbs_dqs_volume.py \\
        [DATASET] [--out docs/figures/python_volume_hand.png] [--frames 60]

DATASET defaults to $SKINNING_SHARED_DATA/hand, else ../shared/data/hand next
to the repository.
"""
import argparse
import os
import sys
from pathlib import Path

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the backend)

import skinning  # noqa: E402

REPO = Path(__file__).resolve().parents[3]


def default_dataset():
    shared = os.environ.get("SKINNING_SHARED_DATA")
    return Path(shared) / "hand" if shared else REPO.parent / "shared" / "data" / "hand"


def closedness(F):
    """(closed, boundary_or_nonmanifold_edges, inconsistent_edges) of triangles F."""
    directed = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]).astype(np.int64)
    undirected = np.sort(directed, axis=1)
    _, uses = np.unique(undirected, axis=0, return_counts=True)
    bad_edges = int(np.count_nonzero(uses != 2))
    # Consistent orientation: no directed edge appears twice.
    _, directed_uses = np.unique(directed, axis=0, return_counts=True)
    inconsistent = int(np.count_nonzero(directed_uses > 1))
    return bad_edges == 0 and inconsistent == 0, bad_edges, inconsistent


def signed_volume(V, F, origin):
    a, b, c = (V[F[:, i]] - origin for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", nargs="?", type=Path, default=default_dataset(),
                        help="dataset folder or model file (default: hand)")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "figures" / "python_volume_hand.png",
                        help="output PNG (default: docs/figures/python_volume_hand.png)")
    parser.add_argument("--frames", type=int, default=60, help="instants sampled over the animation (default 60)")
    args = parser.parse_args(argv)
    if args.frames < 2:
        parser.error("--frames must be at least 2")

    character = skinning.load(args.dataset)
    F = np.asarray(character.F)
    closed, bad_edges, inconsistent = closedness(F)

    lbs = skinning.Session(character)
    lbs.select_handles()  # default_handle_selector: "file" for a dataset folder with handles.dmat
    lbs.solve_weights("harmonic")
    lbs.bind("lbs")
    dqs = skinning.Session(character)
    dqs.set_weights(lbs.weights)  # the same weights, solved once
    dqs.bind("dqs")

    duration = character.default_duration
    times = np.linspace(0.0, duration, args.frames)
    frames = {"LBS": lbs.deform_frames(times), "DQS": dqs.deform_frames(times)}

    def volume(V):
        return signed_volume(V, F, np.zeros(3) if closed else V.mean(axis=0))

    rest = volume(np.asarray(character.V))
    ratios = {name: np.array([volume(V) for V in shapes]) / rest for name, shapes in frames.items()}

    if closed:
        how = "closed mesh: divergence theorem about the origin"
    else:
        how = (f"open mesh ({bad_edges} boundary/non-manifold edges, {inconsistent} inconsistent): "
               "divergence theorem about each frame's vertex centroid")
    name = Path(character.path).name
    print(f"{name}: {character.vertex_count} vertices, {character.face_count} faces, {character.bone_count} bones; "
          f"{args.frames} instants over {duration:g} s")
    print(how)
    print(f"rest volume: {rest:.6g}")
    for method, r in ratios.items():
        print(f"{method}: volume ratio min {r.min():.6f} (t = {times[r.argmin()]:.3f} s), "
              f"max {r.max():.6f} (t = {times[r.argmax()]:.3f} s)")

    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.axhline(1.0, color="0.6", linewidth=1, linestyle=":", label="rest volume")
    styles = {"LBS": dict(color="tab:red", linestyle="-"), "DQS": dict(color="tab:blue", linestyle="--")}
    for method, r in ratios.items():
        ax.plot(times, r, marker="o", markersize=2.5, linewidth=1.6,
                label=f"{method} (min {r.min():.4f}, max {r.max():.4f})", **styles[method])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("volume / rest volume")
    ax.set_title(f"{name}: enclosed volume along the animation, harmonic weights, {args.frames} instants\n"
                 f"({how})", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
