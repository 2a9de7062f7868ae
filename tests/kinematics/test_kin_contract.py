"""The kinematics contract, run against every registered kinematics type.

The fixture is parametrised over ``KINEMATICS_TYPES.names()`` (the types fourdof registers):
a newly registered type is in the contract automatically, and fails it until a case builder
for it is added to ``CASES``.
Every case is built through the registry's own builder from the project's own files (the
example hardpoint files and vehicle files, a kinematic table CSV, a table written from
hardpoints), with the axle context read from the example car that uses it.

What each case declares (``Case``) is written here from its source data, independently of
the code under test: the static alignment and contact patches, the static roll centre, whether
the axle is mirror-symmetric (or which axle is its mirror image), and whether its roll centre
moves with roll.

Independent axles evaluate each corner from its own travel only; the solid axle's two wheels
are on one beam, so each side's camber and spring travel depend on both travels (axle roll
relative to the body), and the contract checks that coupling against its closed form instead.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from kinhelpers import TABLE_CSV

from fourdof.config import Section
from fourdof.errors import KinematicsError
from fourdof.kinematics import builders  # noqa: F401  (registers the builders)
from fourdof.kinematics.base import RAW_CHANNELS, AxleContext, AxleKinematics, IndependentAxle
from fourdof.kinematics.table import TableCorner, pair_raw, read_table_csv, write_table_csv
from fourdof.registry import KINEMATICS_TYPES

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
HARDPOINTS = EXAMPLES / "hardpoints"
D = math.pi / 180.0
CH = {name: k for k, name in enumerate(RAW_CHANNELS)}
#: channels that change sign under the mirror y -> -y (steer about z, lateral positions, slopes)
ODD = ("steer_rad", "cp_y_m", "force_line_tan")



@dataclass
class Case:
    """One built axle and what its source data declare (SI, radians)."""

    axle: AxleKinematics
    track_m: float
    camber_rad: tuple[float, float]
    toe_in_rad: tuple[float, float]
    rc_height_m: float
    rc_lateral_m: float
    cp_tol_m: float = 1e-12
    mirror: AxleKinematics | None = None
    """The axle reflected y -> -y (the same axle where it is symmetric)."""
    rc_moves_with_roll: bool = True


# -- reading the project's files ---------------------------------------------------------------
def _toml(path: Path) -> dict:
    return tomllib.loads(path.read_text(encoding="utf-8"))


def _sides(v) -> tuple:
    if isinstance(v, dict):
        return (v["left"], v["right"])
    return (v, v)


def _context(car: str, axle: str, *, swap: bool = False, **kw) -> AxleContext:
    """The AxleContext of ``axle`` of example car ``car`` (``swap``: left and right exchanged)."""
    sec = _toml(EXAMPLES / car / "vehicle.toml")[axle]
    flip = (lambda t: t[::-1]) if swap else (lambda t: t)

    def rad(key):
        return flip(tuple(None if v is None else v * D for v in _sides(sec.get(key))))

    spring = sec.get("spring", {})
    sp_ir = flip(_sides(spring.get("installation_ratio")))
    bar = sec.get("bar")
    args = dict(axle=axle, track_m=float(sec["track_m"]), x_m=0.0,
                loaded_radius_m=flip(tuple(float(r) for r in _sides(sec.get("loaded_radius_m", 0.3)))),
                static_camber_rad=rad("static_camber_deg"),
                static_toe_in_rad=rad("static_toe_in_deg"),
                spring_installation_ratio=sp_ir,
                bar_installation_ratio=None if bar is None else bar.get("installation_ratio"),
                has_bar=bar is not None)
    args.update(kw)
    return AxleContext(**args)


def _build(kind: str, data: dict, ctx: AxleContext, file: Path) -> AxleKinematics:
    sec = Section(dict(data, type=kind), file=str(file), path=f"{ctx.axle}.kinematics")
    return KINEMATICS_TYPES.get(kind)(sec, context=ctx)


def _lines_meet(y_l, m_l, y_r, m_r) -> tuple[float, float]:
    """Where z = m_l (y - y_l) meets z = m_r (y - y_r): (height, lateral) [m]."""
    y = (m_l * y_l - m_r * y_r) / (m_l - m_r)
    return m_l * (y - y_l), y


def _declared(ctx: AxleContext) -> dict:
    return dict(track_m=ctx.track_m, camber_rad=tuple(c or 0.0 for c in ctx.static_camber_rad),
                toe_in_rad=tuple(t or 0.0 for t in ctx.static_toe_in_rad))


# -- case builders: one list per registered type ---------------------------------------------
def _linear_minimal(axle: str) -> Callable[[Path], Case]:
    def make(_tmp: Path) -> Case:
        car = EXAMPLES / "minimal" / "vehicle.toml"
        data = _toml(car)[axle]["kinematics"]
        ctx = _context("minimal", axle)
        ax = _build("linear", {k: v for k, v in data.items() if k != "type"}, ctx, car)
        return Case(ax, **_declared(ctx), rc_height_m=data["roll_centre_height_m"],
                    rc_lateral_m=data["roll_centre_lateral_m"], rc_moves_with_roll=False)
    return make


def _linear_offset(_tmp: Path) -> Case:
    """The minimal car's front with its roll centre 40 mm left of centre and bump steer:
    not symmetric; its mirror image has the roll centre 40 mm right."""
    car = EXAMPLES / "minimal" / "vehicle.toml"
    data = {k: v for k, v in _toml(car)["front"]["kinematics"].items() if k != "type"}
    ctx = _context("minimal", "front", static_camber_rad=(-1.0 * D, -1.0 * D),
                   static_toe_in_rad=(0.1 * D, 0.1 * D))
    data.update(roll_centre_lateral_m=0.04, bump_steer_deg_per_m=0.5)
    ax = _build("linear", data, ctx, car)
    mirror = _build("linear", dict(data, roll_centre_lateral_m=-0.04), ctx, car)
    return Case(ax, **_declared(ctx), rc_height_m=data["roll_centre_height_m"],
                rc_lateral_m=0.04, mirror=mirror, rc_moves_with_roll=False)


def _table_csv(extrapolate: str) -> Callable[[Path], Case]:
    def make(tmp: Path) -> Case:
        path = tmp / "table.csv"
        path.write_text(TABLE_CSV)
        ctx = _context("formula_ford_a", "rear", spring_installation_ratio=(None, None))
        ax = _build("table", {"file": str(path), "mirror_from": "left",
                              "extrapolate": extrapolate}, ctx, path)
        # static row: jacking angle 3 deg rising inboard on both sides, contact patches at +-t/2
        m = math.tan(3.0 * D)
        h, y = _lines_meet(0.5 * ctx.track_m, -m, -0.5 * ctx.track_m, m)
        return Case(ax, **_declared(ctx), rc_height_m=h, rc_lateral_m=y)
    return make


def _table_from_hardpoints(tmp: Path) -> Case:
    """Both sides of the Formula Ford front, written as tables (file_left / file_right)."""
    ctx = _context("formula_ford_a", "front", bar_installation_ratio=None, has_bar=False)
    dw = _build("double_wishbone", {"hardpoints": str(HARDPOINTS / "ff_front_outboard.toml"),
                                    "travel_range_mm": [-50, 50]}, ctx,
                HARDPOINTS / "car.toml")
    for name, c in (("left", dw.left), ("right", dw.right)):
        write_table_csv(tmp / f"ff_{name}.csv", c.curves, side=c.side)
    ax = _build("table", {"file_left": str(tmp / "ff_left.csv"),
                          "file_right": str(tmp / "ff_right.csv")}, ctx, tmp / "car.toml")
    stat = []
    for name, side in (("left", 1.0), ("right", -1.0)):  # the static row of each file
        cur = read_table_csv(tmp / f"ff_{name}.csv", side=side)
        i = int(np.argmin(np.abs(cur.travel_m)))
        stat += [float(cur.cp_y_m[i]), float(cur.force_line_tan[i])]
    h, y = _lines_meet(*stat)
    return Case(ax, **_declared(ctx), rc_height_m=h, rc_lateral_m=y, cp_tol_m=0.01)


def _wishbone(car: str, axle: str, *, steered: bool = False) -> Callable[[Path], Case]:
    def make(_tmp: Path) -> Case:
        vfile = EXAMPLES / car / "vehicle.toml"
        data = dict(_toml(vfile)[axle]["kinematics"])
        data.pop("type")
        data["hardpoints"] = str((vfile.parent / data["hardpoints"]).resolve())
        ctx = _context(car, axle, steered=steered)
        ax = _build("double_wishbone", data, ctx, vfile)
        mirror = ax
        if ctx.static_camber_rad[0] != ctx.static_camber_rad[1] \
                or ctx.loaded_radius_m[0] != ctx.loaded_radius_m[1]:
            mirror = _build("double_wishbone", data, _context(car, axle, swap=True,
                                                              steered=steered), vfile)
        # the static roll centre from the instant centres: line contact patch -> IC per side
        st = ax.evaluate(0.0, 0.0)
        lines = []
        for c in (st.left, st.right):
            cp_y, ic_y, ic_z = float(c.cp_y_m), float(c.ic_y_m), float(c.ic_z_m)
            lines += [cp_y, ic_z / (ic_y - cp_y)]
        h, y = _lines_meet(*lines)
        return Case(ax, **_declared(ctx), rc_height_m=h, rc_lateral_m=y, cp_tol_m=0.01,
                    mirror=mirror)
    return make


def _solid_axle(locating: str) -> Callable[[Path], Case]:
    def make(_tmp: Path) -> Case:
        vfile = EXAMPLES / "winston_cup" / "vehicle.toml"
        data = dict(_toml(vfile)["rear"]["kinematics"])
        data.pop("type")
        ctx = _context("winston_cup", "rear")
        if locating == "watts":  # the same axle on a Watt's link pivoting on the axle at 250 mm
            for k in [k for k in data if k.startswith("panhard_")]:
                data.pop(k)
            data.update(locating="watts", watts_pivot_height_m=0.25)
            ax = _build("solid_axle", data, ctx, vfile)
            return Case(ax, **_declared(ctx), rc_height_m=0.25, rc_lateral_m=0.0, mirror=ax,
                        rc_moves_with_roll=False)
        ax = _build("solid_axle", data, ctx, vfile)
        other = "left" if data["panhard_body_side"] == "right" else "right"
        mirror = _build("solid_axle", dict(data, panhard_body_side=other),
                        _context("winston_cup", "rear", swap=True), vfile)
        # a Panhard bar from y = +-L/2 to -+L/2 crosses the centreline at its mean height
        h = 0.5 * (data["panhard_body_end_height_m"] + data["panhard_axle_end_height_m"])
        return Case(ax, **_declared(ctx), rc_height_m=h, rc_lateral_m=0.0, mirror=mirror)
    return make


CASES: dict[str, dict[str, Callable[[Path], Case]]] = {
    "linear": {"minimal_front": _linear_minimal("front"), "minimal_rear": _linear_minimal("rear"),
               "offset_rc": _linear_offset},
    "table": {"csv_mirrored": _table_csv("error"), "csv_extrapolated": _table_csv("linear"),
              "from_hardpoints": _table_from_hardpoints},
    "double_wishbone": {"ff_rear": _wishbone("formula_ford_a", "rear"),
                        "indy_front_rocker": _wishbone("cart_indy", "front"),
                        "cup_front": _wishbone("winston_cup", "front"),
                        "ff_front_steered": _wishbone("formula_ford_a", "front", steered=True)},
    "solid_axle": {"cup_panhard": _solid_axle("panhard"), "watts": _solid_axle("watts")},
}
"""Case builders per registered type name: every registered type must have at least one."""

def package_types() -> list[str]:
    """The kinematics types fourdof itself registers (other test modules register test-only
    builders of their own in the same registry; those are not kinematics types)."""
    # the stored builders, not ``get`` (which returns a wrapper inside ``reusing_builds``)
    return [k for k in KINEMATICS_TYPES.names()
            if KINEMATICS_TYPES._builders[k].__module__.startswith("fourdof.")]


PARAMS = [(kind, variant) for kind in package_types()
          for variant in (CASES.get(kind) or {"<no case builder>": None})]


@pytest.fixture(scope="module", params=PARAMS, ids=[f"{k}:{v}" for k, v in PARAMS])
def case(request, tmp_path_factory) -> tuple[str, Case]:
    kind, variant = request.param
    make = CASES.get(kind, {}).get(variant)
    if make is None:
        pytest.fail(f"kinematics type '{kind}' is registered but has no contract case builder "
                    "in tests/kinematics/test_kin_contract.py CASES")
    return kind, make(tmp_path_factory.mktemp("kin_contract"))


def test_every_registered_type_has_a_case_builder():
    types = package_types()
    assert {"linear", "table", "double_wishbone", "solid_axle"} <= set(types)
    missing = [k for k in types if not CASES.get(k)]
    assert not missing, f"registered kinematics types without a contract case: {missing}"
    assert set(CASES) <= set(types), "a case for a type no longer registered"


# -- helpers -----------------------------------------------------------------------------------
def _grid(ax: AxleKinematics, n: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """Left and right travels [m] on an n x n grid over 90 % of the travel range."""
    lo, hi = ax.travel_range_m
    lo, hi = max(lo, -0.05), min(hi, 0.05)
    s = np.linspace(0.9 * lo, 0.9 * hi, n)
    return np.meshgrid(s, s, indexing="ij")


def _channels(st, side: str) -> np.ndarray:
    c = getattr(st, side)
    return np.stack(np.broadcast_arrays(*[np.asarray(getattr(c, n), float)
                                          for n in RAW_CHANNELS]), -1)


def _frozen_variant_exists(ax: AxleKinematics) -> bool:
    return ax.frozen_motion_ratio() is not ax


# -- the contract ------------------------------------------------------------------------------
def test_static_evaluation_is_finite_and_matches_the_declared_alignment(case):
    _kind, c = case
    st = c.axle.evaluate(0.0, 0.0)
    for side in ("left", "right"):
        assert np.all(np.isfinite(_channels(st, side))), side
    for m in (st.spring_jacobian, st.bar_jacobian, st.jacking_matrix):
        assert np.all(np.isfinite(m)) and np.shape(m)[-2:] == (2, 2)
    for i, (side, sgn) in enumerate((("left", 1.0), ("right", -1.0))):
        cs = getattr(st, side)
        assert float(cs.camber_rad) == pytest.approx(c.camber_rad[i], abs=1e-12)
        # steer about +z: a left wheel toed in points right (negative), a right wheel left
        assert float(cs.steer_rad) == pytest.approx(-sgn * c.toe_in_rad[i], abs=1e-12)
        assert float(cs.cp_y_m) == pytest.approx(sgn * 0.5 * c.track_m, abs=c.cp_tol_m)
        assert float(cs.spring_travel_m) == pytest.approx(0.0, abs=1e-12)
        assert float(cs.bar_travel_m) == pytest.approx(0.0, abs=1e-12)
        assert float(cs.spring_ir) > 0
    assert float(st.roll_centre_height_m) == pytest.approx(c.rc_height_m, abs=1e-9)
    assert float(st.roll_centre_lateral_m) == pytest.approx(c.rc_lateral_m, abs=1e-9)


def test_evaluate_and_packed_channels_agree_on_every_channel(case):
    _kind, c = case
    sl, sr = _grid(c.axle)
    st = c.axle.evaluate(sl, sr)
    ch = c.axle.evaluate_channels(sl, sr)
    assert ch.values.shape == sl.shape + (2, len(RAW_CHANNELS))
    for j, side in enumerate(("left", "right")):
        np.testing.assert_allclose(ch.values[..., j, :], _channels(st, side), rtol=0, atol=1e-12)
    for name, diag in (("spring_jacobian", "spring_ir"), ("bar_jacobian", "bar_ir"),
                       ("jacking_matrix", "force_line_tan")):
        full = getattr(st, name)
        packed = getattr(ch, name)
        if packed is None:  # declared diagonal: the corners' own channel on the diagonal
            want = np.zeros(sl.shape + (2, 2))
            want[..., 0, 0] = ch.values[..., 0, CH[diag]]
            want[..., 1, 1] = ch.values[..., 1, CH[diag]]
            np.testing.assert_allclose(full, want, rtol=0, atol=1e-12, err_msg=name)
        else:
            np.testing.assert_allclose(packed, full, rtol=0, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(ch.roll_centre_height_m, st.roll_centre_height_m, atol=1e-12)
    np.testing.assert_allclose(ch.roll_centre_lateral_m, st.roll_centre_lateral_m, atol=1e-12)
    # a scalar travel on one side broadcasts against an array on the other
    one = c.axle.evaluate_channels(sl[:, 0], 0.0)
    assert one.values.shape == (sl.shape[0], 2, len(RAW_CHANNELS))
    np.testing.assert_array_equal(one.values,
                                  c.axle.evaluate_channels(sl[:, 0], 0.0 * sl[:, 0]).values)


@pytest.mark.parametrize("frozen", [False, True], ids=["active", "frozen"])
def test_installation_ratios_are_the_derivative_of_spring_and_bar_travel(case, frozen):
    _kind, c = case
    ax = c.axle.frozen_motion_ratio() if frozen else c.axle
    sl, sr = _grid(ax, 5)
    h = 1e-6
    st = ax.evaluate(sl, sr)
    for kind in ("spring", "bar"):
        jac = getattr(st, f"{kind}_jacobian")
        for j in range(2):  # d(travel_i)/d(wheel travel_j) by central difference
            e = np.zeros(2)
            e[j] = h
            up, dn = ax.evaluate(sl + e[0], sr + e[1]), ax.evaluate(sl - e[0], sr - e[1])
            for i, side in enumerate(("left", "right")):
                fd = (np.asarray(getattr(getattr(up, side), f"{kind}_travel_m"))
                      - np.asarray(getattr(getattr(dn, side), f"{kind}_travel_m"))) / (2 * h)
                np.testing.assert_allclose(jac[..., i, j], fd, rtol=0, atol=2e-7,
                                           err_msg=f"{kind} {i}{j}")
        for i, side in enumerate(("left", "right")):  # the corner's IR is its own diagonal
            np.testing.assert_allclose(getattr(getattr(st, side), f"{kind}_ir"),
                                       jac[..., i, i], rtol=0, atol=1e-12)


def test_each_side_from_its_own_travel_or_the_declared_beam_coupling(case):
    kind, c = case
    ax = c.axle
    s = np.linspace(-0.02, 0.02, 5)
    a = ax.evaluate_channels(s, 0.0 * s)
    b = ax.evaluate_channels(s, 0.0 * s - 0.015)
    assert ax.solid == bool(KINEMATICS_TYPES.trait(kind, "solid", False))
    if not ax.solid:
        assert isinstance(ax, IndependentAxle)
        # the right travel changes nothing at the left corner, and the corner alone agrees
        np.testing.assert_array_equal(a.values[..., 0, :], b.values[..., 0, :])
        st = ax.evaluate(s, 0.0 * s - 0.015)
        assert np.all(st.spring_jacobian[..., 0, 1] == 0) and np.all(st.bar_jacobian[..., 1, 0] == 0)
        # the roll centre comes from the pair: the two corners' force lines
        h, y = _lines_meet(b.values[..., 0, CH["cp_y_m"]], b.values[..., 0, CH["force_line_tan"]],
                           b.values[..., 1, CH["cp_y_m"]], b.values[..., 1, CH["force_line_tan"]])
        np.testing.assert_allclose(b.roll_centre_height_m, h, atol=1e-10)
        np.testing.assert_allclose(b.roll_centre_lateral_m, y, atol=1e-10)
        return
    # a beam axle: both wheels on one axle. Axle roll relative to the body psi = (sL - sR)/t
    # and camber_L = c0_L - psi: a right travel d changes psi by -d/t, so camber_L by +d/t;
    # the left spring (on the axle at the spring base) moves with it by the Jacobian's
    # off-diagonal term. The contact patches stay at +-t/2.
    d = -0.015
    t = c.track_m
    dc = b.values[..., 0, CH["camber_rad"]] - a.values[..., 0, CH["camber_rad"]]
    np.testing.assert_allclose(dc, d / t, rtol=1e-12)
    np.testing.assert_array_equal(b.values[..., 0, CH["cp_y_m"]], a.values[..., 0, CH["cp_y_m"]])
    st = ax.evaluate(s, 0.0 * s)
    assert np.all(np.abs(st.spring_jacobian[..., 0, 1]) > 1e-3)
    dsp = b.values[..., 0, CH["spring_travel_m"]] - a.values[..., 0, CH["spring_travel_m"]]
    np.testing.assert_allclose(dsp, st.spring_jacobian[..., 0, 1] * d, rtol=1e-12)


def test_mirror_image_at_exchanged_travels(case):
    _kind, c = case
    m = c.mirror if c.mirror is not None else c.axle
    sl, sr = _grid(c.axle)
    a = c.axle.evaluate(sl, sr)
    b = m.evaluate(sr, sl)
    for side, other in (("left", "right"), ("right", "left")):
        va, vb = _channels(a, side), _channels(b, other)
        for name in RAW_CHANNELS:
            k = CH[name]
            sgn = -1.0 if name in ODD else 1.0
            np.testing.assert_allclose(vb[..., k], sgn * va[..., k], rtol=0, atol=1e-9,
                                       err_msg=f"{side} {name}")
    perm = [1, 0]
    for name, sgn in (("spring_jacobian", 1.0), ("bar_jacobian", 1.0), ("jacking_matrix", -1.0)):
        ma = getattr(a, name)
        mb = getattr(b, name)[..., perm, :][..., :, perm]
        np.testing.assert_allclose(mb, sgn * ma, rtol=0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(b.roll_centre_height_m, a.roll_centre_height_m, atol=1e-9)
    np.testing.assert_allclose(b.roll_centre_lateral_m, -a.roll_centre_lateral_m, atol=1e-9)


def test_roll_centre_moves_as_the_type_declares(case):
    _kind, c = case
    ax = c.axle
    fixed = ax.roll_centre_method == "fixed"
    assert fixed == (not c.rc_moves_with_roll and _kind == "linear")
    s = np.linspace(-0.02, 0.02, 9)
    roll = ax.evaluate(-s, s)  # body roll: one wheel droops, the other bumps
    heave = ax.evaluate(s, s)
    for st in (roll, heave):
        assert np.all(np.isfinite(st.roll_centre_height_m))
    if fixed:
        for st in (roll, heave):
            np.testing.assert_allclose(st.roll_centre_height_m, c.rc_height_m, atol=1e-12)
            np.testing.assert_allclose(st.roll_centre_lateral_m, c.rc_lateral_m, atol=1e-12)
        return
    assert np.ptp(heave.roll_centre_height_m) > 1e-4  # every non-fixed centre moves in heave
    moved = (np.ptp(roll.roll_centre_height_m) + np.ptp(roll.roll_centre_lateral_m))
    if c.rc_moves_with_roll:
        assert moved > 1e-4
    else:
        assert moved < 1e-12


def test_outside_the_travel_range_raises_or_extrapolates_as_declared(case):
    _kind, c = case
    ax = c.axle
    lo, hi = ax.travel_range_m
    if not (math.isfinite(lo) and math.isfinite(hi)):  # no range declared: the type extrapolates
        st = ax.evaluate(np.array([-10.0, 10.0]), np.array([10.0, -10.0]))
        assert np.all(np.isfinite(_channels(st, "left")))
        return
    corners = [ax.left, ax.right] if isinstance(ax, IndependentAxle) else []
    modes = {getattr(k, "extrapolate", "error") for k in corners} or {
        getattr(ax, "extrapolate", "error")}
    assert len(modes) == 1
    mode = modes.pop()
    for sl, sr in ((hi + 0.005, 0.0), (0.0, lo - 0.005), (0.0, hi + 0.005), (lo - 0.005, 0.0)):
        if mode == "error":
            with pytest.raises(KinematicsError):
                ax.evaluate(sl, sr)
            with pytest.raises(KinematicsError):
                ax.evaluate_channels(np.array([0.0, sl]), np.array([0.0, sr]))
        else:  # linear: along the end tangent, installation ratios held at the end values
            out = ax.evaluate_channels(sl, sr).values
            end = ax.evaluate_channels(np.clip(sl, lo, hi), np.clip(sr, lo, hi)).values
            assert np.all(np.isfinite(out))
            np.testing.assert_allclose(out[..., CH["spring_ir"]], end[..., CH["spring_ir"]],
                                       atol=1e-12)
    inside = ax.evaluate(0.9 * hi, 0.9 * lo)
    assert np.all(np.isfinite(_channels(inside, "left")))


def test_frozen_motion_ratio_holds_the_ratios_and_changes_nothing_else(case):
    _kind, c = case
    ax = c.axle
    fz = ax.frozen_motion_ratio()
    sl, sr = _grid(ax)
    st, sf = ax.evaluate(sl, sr), fz.evaluate(sl, sr)
    s0, f0 = ax.evaluate(0.0, 0.0), fz.evaluate(0.0, 0.0)
    for side in ("left", "right"):  # at static the frozen axle is the same axle
        np.testing.assert_array_equal(_channels(f0, side), _channels(s0, side))
    others = [CH[n] for n in ("camber_rad", "steer_rad", "cp_y_m", "force_line_tan")]
    for side in ("left", "right"):
        np.testing.assert_array_equal(_channels(sf, side)[..., others],
                                      _channels(st, side)[..., others])
    np.testing.assert_array_equal(sf.roll_centre_height_m, st.roll_centre_height_m)
    np.testing.assert_array_equal(sf.roll_centre_lateral_m, st.roll_centre_lateral_m)
    for m in ("spring_jacobian", "bar_jacobian"):  # installation held at static over travel
        np.testing.assert_allclose(getattr(sf, m), np.broadcast_to(getattr(s0, m),
                                                                   getattr(sf, m).shape),
                                   rtol=0, atol=1e-12, err_msg=m)
    if ax.solid:  # a beam's installation is constant already: no separate frozen variant
        assert fz is ax
        return
    for j, side in enumerate(("left", "right")):
        corner, frozen = getattr(ax, side), getattr(fz, side)
        vf, v0 = _channels(sf, side), _channels(s0, side)
        for kind in ("spring", "bar"):
            ir0 = v0[CH[f"{kind}_ir"]]
            np.testing.assert_allclose(vf[..., CH[f"{kind}_travel_m"]], ir0 * (sl, sr)[j],
                                       rtol=0, atol=1e-12)
        if frozen is corner:  # no frozen variant: the corner's ratios must be constant
            assert not corner.motion_ratio_frozen
            cols = [CH["spring_ir"], CH["bar_ir"]]
            v = _channels(st, side)[..., cols]
            np.testing.assert_allclose(v, np.broadcast_to(v0[cols], v.shape), rtol=0, atol=1e-12)
        else:  # the variant says it is frozen, the original that it is not
            assert frozen.motion_ratio_frozen and not corner.motion_ratio_frozen
    assert type(fz) is type(ax)


def test_declared_capabilities_match_behaviour(case):
    _kind, c = case
    ax = c.axle
    sl, sr = _grid(ax, 5)
    base = ax.evaluate_channels(sl, sr).values
    if isinstance(ax, IndependentAxle):
        for corner in (ax.left, ax.right):
            assert corner.pairable_table == isinstance(corner, TableCorner)
        if ax.left.pairable_table and ax.right.pairable_table:
            v = pair_raw(ax.left, ax.right, sl, sr)  # one polynomial evaluation for the pair
            assert v is not None
            one = np.stack([ax.left.raw(sl), ax.right.raw(sr)], -2)
            np.testing.assert_allclose(v, one, rtol=0, atol=1e-12)
    if ax.steers_through_linkage:
        at0 = ax.evaluate_channels_at_rack(sl, sr, 0.0).values
        np.testing.assert_allclose(at0, base, rtol=0, atol=1e-9)
        rack = 0.5 * ax.rack_range_m[1]
        v = ax.evaluate_channels_at_rack(sl, sr, rack).values
        d_steer = v[..., :, CH["steer_rad"]] - at0[..., :, CH["steer_rad"]]
        assert np.all(np.abs(d_steer) > 1e-3)  # both wheels steer...
        assert np.all(np.sign(d_steer[..., 0]) == np.sign(d_steer[..., 1]))  # ...the same way
        st = ax.evaluate(sl, sr, rack)
        for j, side in enumerate(("left", "right")):
            np.testing.assert_allclose(_channels(st, side), v[..., j, :], rtol=0, atol=1e-12)
        delta = ax.road_wheel_angle(rack)
        assert float(ax.rack_for_road_wheel_angle(delta)) == pytest.approx(rack, abs=1e-9)
    else:  # the steer is the solver's parametric form: rack travel changes nothing here
        for j, side in enumerate(("left", "right")):
            np.testing.assert_array_equal(_channels(ax.evaluate(sl, sr, 0.01), side),
                                          base[..., j, :])
