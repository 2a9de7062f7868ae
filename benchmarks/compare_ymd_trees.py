"""The 41 x 41 yaw moment diagram's cost per point in two source trees, alternating.

Each round runs one fresh process per tree (the order alternating between rounds); each
process loads every car from its own tree's ``examples/``, draws each diagram once (warm-up:
the assembly and the compiled kernels), then times it ``--repeats`` times and keeps the best.
The figures are CPU time (``time.process_time``: on a shared machine a process waiting for a
core is not charged) per grid point, the best over the rounds, and the ratio of the second
tree to the first. For example, against a detached worktree of an older commit::

    git worktree add --detach /tmp/old <commit>
    .venv/bin/python benchmarks/compare_ymd_trees.py /tmp/old/src src \\
        --cars formula_ford_a@40,minimal@40,formula_ford_a@16.7,minimal@16.7 --rounds 5
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path


def _child(reps: int, configs: list[str]) -> None:
    """In the tree's own process: the best CPU time of each configuration's diagram."""
    import fourdof
    from fourdof.analyses.ymd import ymd
    from fourdof.vehicle.loader import load_vehicle

    root = Path(fourdof.__file__).resolve().parents[2] / "examples"
    out = {}
    for cfg in configs:
        car, speed = cfg.split("@")
        v = load_vehicle(root / car / "vehicle.toml")
        d = ymd(v, float(speed), n=41)
        best = float("inf")
        for _ in range(reps):
            t = time.process_time()
            d = ymd(v, float(speed), n=41)
            best = min(best, time.process_time() - t)
        out[cfg] = {"us_per_point": best / d.converged.size * 1e6, "failed": int(d.n_failed),
                    "iterations": int(d.iterations.sum())}
    print(json.dumps(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("first", help="the first tree's src directory (the reference)")
    ap.add_argument("second", help="the second tree's src directory")
    ap.add_argument("--cars", default="formula_ford_a@40,minimal@40",
                    help="car@speed[m/s], comma-separated (each tree's examples/<car>)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    cfgs = a.cars.split(",")
    trees = {"first": a.first, "second": a.second}
    times: dict = {k: {c: [] for c in cfgs} for k in trees}
    last: dict = {}
    for rnd in range(a.rounds):
        for k in (list(trees) if rnd % 2 == 0 else list(trees)[::-1]):
            env = dict(os.environ, PYTHONPATH=str(Path(trees[k]).resolve()))
            run = subprocess.run([sys.executable, __file__, "--child", str(a.repeats), *cfgs],
                                 env=env, capture_output=True, text=True, check=False)
            if run.returncode:
                sys.exit(f"{trees[k]}: {run.stderr.strip().splitlines()[-1]}")
            res = json.loads(run.stdout.strip().splitlines()[-1])
            for c in cfgs:
                times[k][c].append(res[c]["us_per_point"])
                last[(k, c)] = res[c]
    for c in cfgs:
        f, s = min(times["first"][c]), min(times["second"][c])
        print(f"{c}: first {f:.0f} µs a point ({last[('first', c)]['failed']} failed, "
              f"{last[('first', c)]['iterations']} iterations), second {s:.0f} µs "
              f"({last[('second', c)]['failed']} failed, {last[('second', c)]['iterations']} "
              f"iterations): second/first {s / f:.3f}")
    for k in trees:
        print(f"{k} every round:", {c: [round(x) for x in v] for c, v in times[k].items()})


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        _child(int(sys.argv[2]), sys.argv[3:])
    else:
        main()
