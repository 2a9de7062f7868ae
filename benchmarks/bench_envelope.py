"""Benchmark of the g-g envelope (``fourdof.analyses.envelope``): a g-g at one speed with 72
directions and a g-g-V of 17 speeds (10:90:5 m/s), on Formula Ford A and CART Indy.

Each run is timed once (the machine is shared; these runs are long), as a ratio to the
overhead unit (``calibration.py``, timed in this process just before) with the absolute time
beside it, and with where the time goes: how many solves, how many of them held and how
many failed (a point past the limit), and the time of each kind (the single solves,
``limits.solve_held``, wrapped for the count: the confirmations of the batched search, or
every point of the sequential one; the batched rounds themselves are not counted).

Run ``.venv/bin/python benchmarks/bench_envelope.py`` for the issue's sizes (slow today: the
72-direction g-g takes one to two minutes a car, the 17-speed g-g-V far longer), or smaller
ones, e.g. ``benchmarks/bench_envelope.py --directions 12 --speeds 20,40,60 --cars
formula_ford_a`` (the g-g-V's directions are a multiple of 4); ``--setups N``: setups x the
g-g by explore, in this process and on 2 local workers. Not in ``make bench`` (``run.py``):
at the issue's sizes it runs for a long time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from calibration import calibrate

REPO = Path(__file__).resolve().parents[1]
CARS = ("formula_ford_a", "cart_indy")
SPEED_M_S = 40.0
SPEEDS = "10:90:5"
DIRECTIONS = 72


class _Counter:
    """Counts and times the search's solves, held and failed."""

    def __init__(self, module) -> None:
        from fourdof.analyses.limits import PointFailedError

        self.module, self.inner, self.failed_type = module, module.solve_held, PointFailedError
        self.reset()
        module.solve_held = self

    def reset(self) -> None:
        self.held = self.failed = 0
        self.held_s = self.failed_s = 0.0

    def __call__(self, *args, **kw):
        t0 = time.perf_counter()
        try:
            res = self.inner(*args, **kw)
        except self.failed_type:
            self.failed += 1
            self.failed_s += time.perf_counter() - t0
            raise
        self.held += 1
        self.held_s += time.perf_counter() - t0
        return res

    def where(self, cal) -> str:
        n = self.held + self.failed
        return (f"{n} solves: {self.held} held ({cal.figure(self.held_s / max(self.held, 1))} "
                f"each), {self.failed} failed ({cal.figure(self.failed_s / max(self.failed, 1))} "
                "each)")

    def close(self) -> None:
        self.module.solve_held = self.inner


def main(argv: list[str] | None = None) -> dict:
    from fourdof.analyses import envelope
    from fourdof.envelope_ranges import parse_speeds
    from fourdof.vehicle.loader import load_vehicle

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--directions", type=int, default=DIRECTIONS)
    ap.add_argument("--speed", type=float, default=SPEED_M_S)
    ap.add_argument("--speeds", default=SPEEDS)
    ap.add_argument("--cars", default=",".join(CARS))
    ap.add_argument("--skip-ggv", action="store_true")
    ap.add_argument("--setups", type=int, default=0, metavar="N",
                    help="instead: N brake-balance setups x the g-g (FF B, 8 directions, "
                         "30 m/s) by explore, in this process and on 2 local workers")
    args = ap.parse_args(argv)
    if args.setups:
        return setups_x_envelope(args.setups)
    speeds = parse_speeds(args.speeds)
    cal = calibrate(refresh=True)
    print(cal.describe())
    count = _Counter(envelope)
    out = {}
    try:
        for name in args.cars.split(","):
            v = load_vehicle(REPO / "examples" / name / "vehicle.toml")
            envelope.direction_limit(v, args.speed, 0.0)  # warm-up: builds the assembly
            count.reset()
            env = envelope.gg_envelope(v, args.speed, args.directions)
            t_gg = env.wall_time_s
            row = {"gg_s": t_gg, "gg_units": cal.ratio(t_gg), "gg_solves": env.solves}
            print(f"{name}: g-g at {args.speed:g} m/s, {args.directions} directions: "
                  f"{cal.figure(t_gg)}; {count.where(cal)}; causes {env.cause_counts()}")
            print(f"  ax_max {env.at(90.0).ax_g:.3f} g, ax_min {env.at(-90.0).ax_g:.3f} g, "
                  f"ay_max {env.at(0.0).ay_g:.3f} g" if args.directions % 4 == 0 else "")
            if not args.skip_ggv:
                count.reset()
                ggv = envelope.ggv_envelope(v, speeds, args.directions)
                row.update(ggv_s=ggv.wall_time_s, ggv_units=cal.ratio(ggv.wall_time_s),
                           ggv_solves=ggv.solves)
                print(f"  g-g-V, {len(speeds)} speeds x {args.directions} directions: "
                      f"{cal.figure(ggv.wall_time_s)}; {count.where(cal)}")
            out[name] = row
    finally:
        count.close()
    return out


def setups_x_envelope(n: int) -> dict:
    """``n`` setups (the brake balance from 0.5 to 0.8) x the g-g of Formula Ford B at 30 m/s
    over 8 directions, as ``fourdof explore`` runs the envelope analysis: in this process and
    on explore's own LocalCluster of 2 workers (started beforehand, as a long run amortises
    it), one setup a chunk."""
    from dask.distributed import Client

    from fourdof.explore.execute import local_cluster, run_plan
    from fourdof.explore.plan import parse_plan

    car = REPO / "examples" / "formula_ford_b" / "vehicle.toml"
    plan = parse_plan({"design": {"type": "full_factorial", "levels": n},
                       "analysis": {"type": "envelope", "speed_m_s": 30, "directions": 8,
                                    "chunk_size": 1},
                       "parameter": [{"key": "brakes.front_share", "range": [0.5, 0.8]}]})
    cal = calibrate(refresh=True)
    print(cal.describe())
    t = time.perf_counter()
    rows = run_plan(plan, car, workers=1)
    t1 = time.perf_counter() - t
    cluster = local_cluster(2)
    try:
        with Client(cluster) as client:
            run_plan(plan, car, client=client)  # warm the workers (imports, compiled kernels)
            t = time.perf_counter()
            rows2 = run_plan(plan, car, client=client)
            t2 = time.perf_counter() - t
    finally:
        cluster.close()
    assert len(rows.frame) == len(rows2.frame) == n and rows2.frame["converged"].all()
    print(f"{n} setups x the g-g (FF B, 30 m/s, 8 directions): in this process "
          f"{cal.figure(t1)} ({cal.ratio(t1) / n:.0f} units a setup); on 2 local workers "
          f"{cal.figure(t2)}: {t1 / t2:.2f}x")
    return {"in_process_s": t1, "two_workers_s": t2, "setups": n}


if __name__ == "__main__":
    main()
