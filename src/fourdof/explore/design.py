"""Designs of experiments: the table of setups a plan asks for (one row per setup).

Each design maps points of the unit hypercube (or SALib's sample) to parameter values:
a range ``[lo, hi]`` linearly, a list of levels or an inventory by index
(``floor(u * k)``, so every item has an equal share of the cube). Registered designs:

* ``full_factorial``: every combination (a range contributes ``levels`` evenly spaced values);
* ``latin_hypercube``, ``sobol``, ``halton``: ``samples`` setups from ``scipy.stats.qmc``
  (seeded; scrambled by default; a power of 2 for ``sobol``);
* ``morris``: SALib's Morris trajectories (``samples`` trajectories of D + 1 setups,
  ``morris_levels`` grid levels) for elementary-effects screening;
* ``sobol_sa``: SALib's Saltelli/Sobol' sample (``samples`` base points, N (D + 2) setups)
  for first- and total-order Sobol' indices.

The same plan always gives the same table (seeded), so a resumed run and the summary
rebuild it instead of storing it; :func:`design_digest` is what the manifest checks.
"""

from __future__ import annotations

import hashlib
import itertools
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from .plan import Parameter, Plan

_DESIGNS: dict[str, Callable[[Plan], np.ndarray | pd.DataFrame]] = {}


def _register(name: str):
    def deco(fn):
        _DESIGNS[name] = fn
        return fn
    return deco


def salib_problem(plan: Plan) -> dict[str, Any]:
    """The SALib problem of a plan: a range's bounds, [0, k] for a discrete parameter of k items."""
    bounds = [[p.low, p.high] if not p.discrete else [0.0, float(len(p.values or ()))]
              for p in plan.parameters]
    return {"num_vars": len(plan.parameters), "names": plan.keys, "bounds": bounds}


def _from_unit(p: Parameter, u: np.ndarray) -> list[Any]:
    if p.discrete:
        vals = p.values or ()
        idx = np.minimum((u * len(vals)).astype(int), len(vals) - 1)
        return [vals[i] for i in idx]
    return list(p.low + u * (p.high - p.low))


def _from_problem(p: Parameter, x: np.ndarray) -> list[Any]:
    if p.discrete:
        vals = p.values or ()
        idx = np.clip(np.floor(x).astype(int), 0, len(vals) - 1)
        return [vals[i] for i in idx]
    return [float(v) for v in x]


@_register("full_factorial")
def _full_factorial(plan: Plan) -> pd.DataFrame:
    axes = [list(p.values or ()) if p.discrete else
            [float(v) for v in np.linspace(p.low, p.high, plan.design["levels"])]
            for p in plan.parameters]
    rows = list(itertools.product(*axes))
    return pd.DataFrame(rows, columns=plan.keys)


def _qmc(plan: Plan, engine) -> pd.DataFrame:
    n = plan.design["samples"]
    if engine == "sobol":  # n is a power of 2 (checked with the plan)
        from scipy.stats import qmc

        e = qmc.Sobol(len(plan.parameters), scramble=plan.design["scramble"],
                      seed=plan.design["seed"])
        u = e.random_base2(n.bit_length() - 1)
    else:
        from scipy.stats import qmc

        cls = {"halton": qmc.Halton, "latin_hypercube": qmc.LatinHypercube}[engine]
        kw = {"scramble": plan.design["scramble"]} if engine == "halton" else {}
        if engine == "latin_hypercube" and not plan.design["scramble"]:
            kw = {"scramble": False}
        u = cls(len(plan.parameters), seed=plan.design["seed"], **kw).random(n)
    return pd.DataFrame({p.key: _from_unit(p, u[:, j]) for j, p in enumerate(plan.parameters)},
                        columns=plan.keys)


for _name in ("latin_hypercube", "sobol", "halton"):
    _register(_name)(lambda plan, _e=_name: _qmc(plan, _e))


def salib_sample(plan: Plan) -> np.ndarray:
    """The SALib sample matrix (problem units) of a ``morris`` or ``sobol_sa`` plan."""
    import warnings

    problem = salib_problem(plan)
    kind = plan.design["type"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SALib's notes on sample sizes; the plan chose them
        if kind == "morris":
            from SALib.sample import morris

            return morris.sample(problem, plan.design["samples"],
                                 num_levels=plan.design["morris_levels"],
                                 seed=plan.design["seed"])
        from SALib.sample import sobol

        return sobol.sample(problem, plan.design["samples"], calc_second_order=False,
                            scramble=True, seed=plan.design["seed"])


def _salib(plan: Plan) -> pd.DataFrame:
    X = salib_sample(plan)
    return pd.DataFrame({p.key: _from_problem(p, X[:, j]) for j, p in enumerate(plan.parameters)},
                        columns=plan.keys)


_register("morris")(_salib)
_register("sobol_sa")(_salib)


def build_design(plan: Plan) -> pd.DataFrame:
    """The setups of a plan: ``setup_id`` (0..N-1, the design's order) and one column per key."""
    frame = _DESIGNS[plan.design["type"]](plan)
    if frame.empty:
        raise plan.error("the design has no setups", table="design")
    frame.insert(0, "setup_id", np.arange(len(frame), dtype=np.int64))
    return frame.reset_index(drop=True)


def design_digest(frame: pd.DataFrame) -> str:
    """A hash of the setup table (values and column names)."""
    h = hashlib.sha256(",".join(map(str, frame.columns)).encode())
    h.update(pd.util.hash_pandas_object(frame.astype(str), index=False).values.tobytes())
    return h.hexdigest()


__all__ = ["build_design", "design_digest", "salib_problem", "salib_sample"]
