"""Mutated .tir files (Hypothesis): every mutation of a good file is either refused with a
clean ``FourDofError`` naming the file, or loads into a tyre whose Fy, Fx, Mz and dFy/dalpha
are finite everywhere inside the file's own ranges (array and scalar paths).

The default run is small and derandomised (fixed seed) so ``make test`` stays fast and
repeatable; ``make fuzz`` runs the ``fuzz``-marked version with many more examples.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tire_paths import DATA_NAMES, DATA_TIRES, EXAMPLE_NAMES, EXAMPLE_TIRES

from fourdof.errors import FourDofError
from fourdof.tire import MagicFormula
from fourdof.tire.tir import parse_tir_text

BASES = {n: (DATA_TIRES / n).read_bytes().decode("utf-8") for n in DATA_NAMES}
BASES |= {n: (EXAMPLE_TIRES / n).read_text(encoding="utf-8") for n in EXAMPLE_NAMES}

NASTY_VALUES = ["0", "-0", "1e-300", "-1e-300", "1e300", "-1e300", "1e154", "-1", "1e16",
                "nan", "inf", "-inf", "abc", "''", "1e5", "-1e5", "3.5e-8", "1d3", ""]
GARBAGE_LINES = ["[X", "KEY", "= 1", "\ufeff[MODEL]", "[MODEL]", "[VERTICAL]", "FNOMIN = 1",
                 "A B = 1", "PDY1 = 'x'", "$ comment", "!", "[SHAPE]", "LMUY = 0"]


def _is_coefficient(line: str) -> bool:
    key, eq, rest = line.partition("=")
    key = key.strip()
    if not eq or key[:1] not in ("P", "Q", "R", "S", "L") or not key[1:2].isalpha():
        return False
    try:
        float(rest.split("$")[0].strip().replace("D", "E").replace("d", "e"))
    except ValueError:
        return False
    return True


def _value(draw) -> str:
    return draw(st.one_of(
        st.sampled_from(NASTY_VALUES),
        st.floats(allow_nan=False, allow_infinity=False).map(repr),
        st.floats(-100.0, 100.0).map(lambda x: f"{x:.6g}")))


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(BASES)))
    lines = BASES[name].splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["coeff", "coeff", "coeff", "value", "value", "drop",
                                     "dup", "garbage", "truncate"]))
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "coeff":  # a plausible-looking but arbitrary coefficient: most files load
            coeffs = [j for j, ln in enumerate(lines) if _is_coefficient(ln)]
            if coeffs:
                j = draw(st.sampled_from(coeffs))
                key, _, rest = lines[j].partition("=")
                old = float(rest.split("$")[0].strip().replace("D", "E").replace("d", "e"))
                new = draw(st.one_of(st.floats(-50.0, 50.0),
                                     st.floats(-10.0, 10.0).map(lambda f, o=old: f * o)))
                lines[j] = f"{key}= {new!r}"
        elif kind == "value":
            numeric = [j for j, ln in enumerate(lines)
                       if "=" in ln and not ln.lstrip().startswith(("$", "!", "["))]
            j = draw(st.sampled_from(numeric)) if numeric else i
            key = lines[j].split("=")[0]
            lines[j] = f"{key}= {_value(draw)}"
        elif kind == "drop":
            del lines[i]
        elif kind == "dup":
            lines.insert(i, lines[i])
        elif kind == "garbage":
            lines.insert(i, draw(st.sampled_from(GARBAGE_LINES)))
        else:
            cut = draw(st.integers(0, max(0, len(lines[i]) - 1)))
            lines = [*lines[:i], lines[i][:cut]]
    return name, "\n".join(lines) + "\n"


def _points(tire, u):
    c = tire.c
    a = c.ALPMIN + u[0] * (c.ALPMAX - c.ALPMIN)
    g = c.CAMMIN + u[1] * (c.CAMMAX - c.CAMMIN)
    fz = u[2] * max(c.FZMAX, 2.0 * c.FNOMIN)
    k = c.KPUMIN + u[3] * (c.KPUMAX - c.KPUMIN)
    p = None if tire.is_mf52 else c.PRESMIN + u[4] * (c.PRESMAX - c.PRESMIN)
    return a, g, fz, k, p


def _check(case, fractions):
    name, text = case
    try:
        tire = MagicFormula.from_tir(parse_tir_text(text, f"mutated_{name}"))
    except FourDofError as exc:
        msg = str(exc)
        assert f"mutated_{name}" in msg and "\n" not in msg, msg
        assert getattr(exc, "exit_code", 1) == 2
        return
    for u in fractions:
        a, g, fz, k, p = _points(tire, u)
        f = tire.forces(np.array([a]), g, fz, longitudinal_slip=k, pressure=p)
        for v in (f.fy, f.fx, f.mz, tire.cornering_stiffness(fz, g, pressure=p)):
            assert np.all(np.isfinite(v)), (name, a, g, fz, k, p)
        fy = tire.lateral_force(float(a), float(g), float(fz), longitudinal_slip=float(k),
                                pressure=None if p is None else float(p))
        assert np.isfinite(fy)


FRACTIONS = st.lists(st.tuples(*[st.floats(0.0, 1.0)] * 5), min_size=1, max_size=4)


@settings(max_examples=150, derandomize=True, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(case=mutated(), fractions=FRACTIONS)
def test_mutated_tir_refused_cleanly_or_finite(case, fractions):
    _check(case, fractions)


@pytest.mark.fuzz
@settings(max_examples=5000, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(case=mutated(), fractions=FRACTIONS)
def test_mutated_tir_refused_cleanly_or_finite_large(case, fractions):
    _check(case, fractions)
