#!/usr/bin/env python3
"""Run a `skinning evaluate` grid on a Dask distributed cluster: one task per
cell, gathered into the same results.csv the single-process command writes.

    # a local cluster of 2 worker processes (what CI runs):
    PYTHONPATH=build/python python3 docs/examples/python/evaluate_on_dask.py \
        data/default --deformer lbs,dqs,context --poses stress,examples --out results.csv
    # a real cluster: start `dask scheduler` and `dask worker tcp://HOST:8786` on the
    # machines (each with the skinning module importable and the data at the same
    # path), then pass the scheduler's address:
    ... evaluate_on_dask.py ... --scheduler tcp://HOST:8786
    # the grid from an experiment file (what `skinning evaluate` saves as experiment.json):
    ... evaluate_on_dask.py --config report/experiment.json --out results.csv

Nothing here is home-made scheduling: distributed.Client.map submits the cells,
Client.gather collects them, in the order of skinning.evaluation_cells(plan).
"""
import argparse
import os
import sys
import tempfile


def evaluate(cell, plan):
    """One task: runs on a worker, which imports the module itself."""
    import skinning
    character, method, _ = cell
    return skinning.evaluate_cell(plan, character, method)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("characters", nargs="*")
    parser.add_argument("--config", help="an experiment file (skinning evaluate --config); other flags are ignored")
    parser.add_argument("--deformer", default="lbs,dqs", help="e.g. lbs,dqs,lbs(max-influences=4)")
    parser.add_argument("--poses", default="animation,stress,examples")
    parser.add_argument("--handles", default="")
    parser.add_argument("--solver", default="harmonic")
    parser.add_argument("--stress-bones", default="all")
    parser.add_argument("--stress-steps", type=int, default=7)
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes of the LocalCluster")
    parser.add_argument("--out", required=True, help="results.csv to write")
    args = parser.parse_args()

    import skinning
    from distributed import Client, LocalCluster

    if args.config:
        plan = skinning.read_experiment(args.config)
    else:
        if not args.characters:
            parser.error("name the characters or an experiment file (--config)")
        plan = {"characters": [os.path.abspath(c) for c in args.characters],
                "deformers": args.deformer,  # a method list, parsed as `skinning evaluate --deformer` parses it
                "poses": [p for p in args.poses.split(",") if p],
                "solver": args.solver, "stress_steps": args.stress_steps}
        if args.handles:
            plan["handles"] = args.handles
        if args.stress_bones != "all":
            plan["stress_bones"] = [int(b) for b in args.stress_bones.split(",")]
    cells = skinning.evaluation_cells(plan)

    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(evaluate, cells, plan=plan, pure=False)
        parts = client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    text = skinning.evaluation_csv_header() + "".join(parts)
    # All or nothing: written beside the target, then renamed into place.
    folder = os.path.dirname(os.path.abspath(args.out))
    with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".partial") as out:
        out.write(text)
        partial = out.name
    os.replace(partial, args.out)
    print(f"{len(cells)} cells on {'the scheduler ' + args.scheduler if args.scheduler else str(args.workers) + ' local workers'}: "
          f"wrote {text.count(chr(10)) - 1} rows to {args.out}")


if __name__ == "__main__":
    sys.exit(main())
