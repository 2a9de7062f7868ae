"""A stack of setups of one car as one assembly with a leading setup axis.

``SetupStack`` is an ``Assembly`` whose parameters carry a leading axis of N
setups: a state array of shape (N, B, STATE.size) is evaluated by the same
model chain (``Assembly.evaluate``) in one call, every parameter broadcasting
as (N, 1) for a per-setup scalar, (N, 1, 2) per axle pair and (N, 1, 4) per
corner. The kinematics and tyre blocks are called once per group of setups
that share them (one group when only springs, bars, stops, masses, aero,
chassis or pressures vary).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..kinematics.base import AxleChannels
from ..solver.assembly import Assembly, TireGroup, group_tire_forces
from ..solver.state import STATE
from ..springs import ElasticConstants
from ..vehicle.model import Aero


def _stack(values, trailing: int) -> np.ndarray:
    """Per-setup values stacked to (N, 1) (scalars) or (N, 1, k) (vectors of k)."""
    a = np.array(values, dtype=float)  # one call for the N scalars or N equal-shaped arrays
    return a.reshape(a.shape[0], 1, *a.shape[1:]) if trailing else a.reshape(-1, 1)


class _GroupedAxleKinematics:
    """One axle's kinematics over a stack: each group of setups evaluated by its own object."""

    def __init__(self, groups: list[tuple[object, np.ndarray]], n: int) -> None:
        self.groups = groups
        self.n = n

    def evaluate_channels(self, travel_left, travel_right) -> AxleChannels:
        return self._gathered("evaluate_channels", travel_left, travel_right)

    def evaluate_channels_at_road_wheel_angle(self, travel_left, travel_right,
                                              delta_rad) -> AxleChannels:
        """Each group's steered channels (linkage steer) at its setups' road-wheel angles."""
        delta = np.broadcast_to(delta_rad, travel_left.shape)
        return self._gathered("evaluate_channels_at_road_wheel_angle", travel_left,
                              travel_right, delta)

    def rack_travel_m(self, delta_rad) -> np.ndarray:
        """Rack travel [m] (N, B) at the setups' road-wheel angles (linkage steer); NaN where
        an angle is beyond what a setup's rack range gives (only unconverged points)."""
        out = np.full(np.shape(delta_rad), np.nan)
        for kin, members in self.groups:
            d = np.asarray(delta_rad)[members]
            lo, hi = kin.road_wheel_range_rad
            ok = (d >= lo) & (d <= hi)
            out[members] = np.where(ok, kin.rack_for_road_wheel_angle(np.clip(d, lo, hi)), np.nan)
        return out

    def _gathered(self, method: str, travel_left, travel_right, *more) -> AxleChannels:
        if len(self.groups) == 1:
            return getattr(self.groups[0][0], method)(travel_left, travel_right, *more)
        parts = [(members, getattr(kin, method)(travel_left[members], travel_right[members],
                                                *(m[members] for m in more)))
                 for kin, members in self.groups]
        first = parts[0][1]
        shape = travel_left.shape

        def gather(name):
            if getattr(first, name) is None:
                return None
            out = np.empty(shape + getattr(first, name).shape[len(shape) :])
            for members, ch in parts:
                out[members] = np.broadcast_to(getattr(ch, name),
                                               (members.size,) + out.shape[1:])
            return out

        return AxleChannels(values=gather("values"), spring_jacobian=gather("spring_jacobian"),
                            bar_jacobian=gather("bar_jacobian"),
                            jacking_matrix=gather("jacking_matrix"),
                            roll_centre_height_m=gather("roll_centre_height_m"),
                            roll_centre_lateral_m=gather("roll_centre_lateral_m"))


def _stack_elastic(cs: list[ElasticConstants]) -> ElasticConstants:
    has_stop = any(c.stop_rate_N_per_m is not None for c in cs)

    def stop(c, name):
        v = getattr(c, name)
        return np.zeros(2) if v is None else v

    E = ElasticConstants
    return E(**{f: _stack([getattr(c, f) for c in cs], True) for f in E.PER_SIDE},
             **{f: _stack([getattr(c, f) for c in cs], False) for f in E.PER_AXLE},
             **{f: _stack([stop(c, f) for c in cs], True) if has_stop else None
                for f in E.STOPS},
             has_bar=any(c.has_bar for c in cs))


class _StackedMembers:
    """The members' constants as the attributes of one assembly built with per-setup values
    (what ``SetupStack._build`` reads): each stacked over the members, per setup (N, 1), per
    side or corner (N, 1, k)."""

    def __init__(self, members: list[Assembly]) -> None:
        for name in _PER_SETUP:
            setattr(self, name, _stack([getattr(a, name) for a in members], False))
        for name in (*_PER_SIDE_OR_CORNER, ):
            setattr(self, name, _stack([getattr(a, name) for a in members], True))
        self.x_cg = _stack([a.x_cg for a in members], False)
        self.y_cg = _stack([a.y_cg for a in members], False)
        self.aero = Aero(**{f: _stack([getattr(a.aero, f) for a in members], False)
                            for f in _AERO})
        self.elastic = [_stack_elastic([a.elastic[i] for a in members]) for i in range(2)]
        self.axle_elements = [[type(els[0]).stacked(list(els)) for els in
                               zip(*(a.axle_elements[i] for a in members), strict=True)]
                              for i in range(2)]


class SetupStack(Assembly):
    """N setups' assemblies as one, for state arrays of shape (N, B, STATE.size).

    members : the setups' own (single) assemblies, same options, same structure
    kinematics_groups : per axle, a list of (member index array) that share kinematics
    tyre_groups : a list of member index arrays that share tyre models
    """

    def __init__(self, members: list[Assembly], kinematics_groups, tyre_groups) -> None:
        # deliberately not Assembly.__init__: every parameter is the members' own, stacked
        # (``_StackedMembers``) and laid out by the one build (``_build``)
        m0 = members[0]
        n = len(members)
        self._common(m0, n)
        self.members = members
        self.h_u = _stack([a.h_u for a in members], True)
        self.shares_longitudinal_data = all(_same_longitudinal(members[0], a) for a in members)
        tyres = []
        for g in tyre_groups:
            rep = members[int(g[0])]
            tg = []
            for k, grp in enumerate(rep.tire_groups):
                ps = [a.tire_groups[k].pressure for a in (members[int(i)] for i in g)]
                p = None if grp.pressure is None else _stack(ps, True)
                tg.append(TireGroup(grp.tire, grp.idx, grp.sign, p, grp.scalar))
            tyres.append((g, tg))
        self._build(_StackedMembers(members), n,
                    [[(members[int(g[0])].kin[i], g) for g in kinematics_groups[i]]
                     for i in range(2)], tyres)

    def _build(self, src, n: int, kin, tyres) -> None:
        """The stack's constants from ``src``, an assembly's constants (an ``Assembly`` built
        with per-setup values, or ``_StackedMembers``): a per-setup value, (N, 1) or (N, 1, k),
        as it is, a shared one repeated over the N setups (``_over``). ``kin``: per axle the
        (kinematics, member index array) groups; ``tyres``: the (member index array, tyre
        groups) groups, each group's pressures per its setups or shared. Raises
        ``NotStackableError`` where a constant has neither layout."""
        for name in _PER_SETUP:
            setattr(self, name, _over(getattr(src, name), n, (), name))
        for name in _PER_SIDE_OR_CORNER:
            v = getattr(src, name)
            setattr(self, name, _over(v, n, np.shape(v)[-1:], name))
        self.x_cg = _over(src.x_cg, n, (), "x_cg").reshape(n, 1, 1)
        self.y_cg = _over(src.y_cg, n, (), "y_cg").reshape(n, 1, 1)
        self.aero = Aero(**{f: _over(getattr(src.aero, f), n, (), f) for f in _AERO})
        self.elastic = [_over_elastic(c, n) for c in src.elastic]
        self.axle_elements = [[el.over(n, lambda v, n, name: _over(v, n, (), name))
                               for el in els] for els in src.axle_elements]
        self.kin = tuple(_GroupedAxleKinematics(groups, n) for groups in kin)
        self._tyre_member_groups = [
            (g, [TireGroup(t.tire, t.idx, t.sign, None if t.pressure is None else
                           _over(t.pressure, g.size, t.idx.shape, "tire_pressure_kPa"),
                           t.scalar) for t in tg]) for g, tg in tyres]
        self.tire_groups = self._tyre_member_groups[0][1] if len(tyres) == 1 else None

    def _common(self, m0: Assembly, n: int) -> None:
        self.n = n
        self.vehicle = m0.vehicle
        self.options = m0.options
        self.rigid = m0.rigid
        self.steered = m0.steered
        self.linkage_steer, self.parametric_steer = m0.linkage_steer, m0.parametric_steer
        self._lon = None  # the longitudinal plane's constants, built on first use
        self._corner_tyres = m0._corner_tyres
        if m0.options.aero != "constant":
            raise InputError("aero = 'map' is solved one setup at a time, not as a stack",
                             key="aero")
        self._aero_map = None
        self.axles = m0.axles
        self.alignment_offset = m0.alignment_offset  # a stack of members: (None, None)

    @classmethod
    def from_assembly(cls, asm: Assembly, n: int) -> SetupStack:
        """The stack of ``asm``, an assembly built once from a car whose overridden values are
        one per setup (``fourdof.config.Section.number`` gives them as (N, 1) arrays): its
        per-setup constants are already in the stack's layout, (N, 1) or (N, 1, k), and its
        shared ones are repeated over the N setups. Every setup shares the kinematics and
        tyre models. Raises ``NotStackableError`` where a constant has neither layout."""
        self = cls.__new__(cls)
        self._common(asm, n)
        self.members = None
        b = asm.vehicle.brakes
        self.shares_longitudinal_data = b is None or np.ndim(b.front_share) == 0
        every = np.arange(n)
        self._build(asm, n, [[(asm.kin[i], every)] for i in range(2)],
                    [(every, asm.tire_groups)])
        # the start estimate's constants (``initial_states``): the assembly's own, per setup
        self.static_kin = asm.static_kin
        self.h_u = asm.h_u
        self._tyre_roll_stiffness = asm._tyre_roll_stiffness
        self._static_cornering_stiffness = _over(asm._static_cornering_stiffness, n, (4,),
                                                 "cornering stiffness")
        self._static_heave_rate = _over(asm._static_heave_rate, n, (2,), "heave rate")
        self._static_roll = (_over(asm._static_roll[0], n, (2,), "roll stiffness"),
                             _over(asm._static_roll[1], n, (2,), "roll centre height"))
        self._corner_tyres = asm._corner_tyres
        return self

    def initial_states(self, A, V, R) -> np.ndarray:
        """Start estimates (N, M, STATE.size) of every setup at the M points: the single
        start elementwise (``Assembly.initial_states``), so each member starts exactly where
        its single solve starts. Only for a stack built ``from_assembly``."""
        if self.members is not None:
            raise NotImplementedError("a stack of members starts from each member's own "
                                      "initial_state")
        return np.broadcast_to(super().initial_states(A, V, R),
                               (self.n, np.size(A), STATE.size)).copy()

    def tire_forces(self, alpha, gamma, fz):
        """Fy and Mz (N, B, 4): each group of setups through its own tyre models."""
        am = self.options.aligning_moment
        if len(self._tyre_member_groups) == 1:
            return group_tire_forces(self._tyre_member_groups[0][1], alpha, gamma, fz, am)
        fy = np.empty(np.broadcast(alpha, gamma, fz).shape)
        mz = np.zeros_like(fy)
        for members, groups in self._tyre_member_groups:
            fy[members], mz[members] = group_tire_forces(groups, alpha[members], gamma[members],
                                                         fz[members], am)
        return fy, mz

    def _downforce(self, V):
        return self.aero.downforce_N(V)

    def initial_state(self, op):  # pragma: no cover - ``initial_states`` for a stack
        raise NotImplementedError("a stack's starts are ``initial_states``")


_PER_SETUP = ("L", "W", "m", "h_s", "cg_height", "ackermann", "k_ch")
_PER_SIDE_OR_CORNER = ("x", "y0", "Fz_static", "m_u", "compliance", "Q_static", "_unsprung_coef",
                       "m_half", "y_cg_half", "track", "scale")
_AERO = ("downforce_area_m2", "front_share", "drag_area_m2", "air_density_kg_per_m3")


def _same_longitudinal(a: Assembly, b: Assembly) -> bool:
    """The two setups share what the longitudinal plane reads once for a stack: brakes, drive,
    kinematics and tyres (the same objects or equal values)."""
    va, vb = a.vehicle, b.vehicle
    return (va.brakes == vb.brakes and (va.drive is vb.drive or repr(va.drive) == repr(vb.drive))
            and all(a.kin[i] is b.kin[i] for i in range(2))
            and all(x[0] is y[0] for x, y in zip(a._corner_tyres, b._corner_tyres, strict=True)))


class NotStackableError(Exception):
    """An assembly built with per-setup values has a constant in neither stack layout: the
    batch builds each setup on its own instead."""


def _over(value, n: int, tail: tuple, name: str) -> np.ndarray:
    """``value`` in the stack layout (n, 1, *tail): a shared value repeated over the setups,
    a per-setup one as it is."""
    a = np.asarray(value, float)
    if a.shape == tuple(tail):
        return np.array(np.broadcast_to(a, (n, 1, *tail)))
    if a.shape == (n, 1, *tail):
        return a
    raise NotStackableError(f"{name} has shape {a.shape}, expected {tuple(tail)} or "
                            f"{(n, 1, *tail)}")


def _over_elastic(c: ElasticConstants, n: int) -> ElasticConstants:
    """One axle's springs & bars constants in the stack layout (``_over`` of each field)."""
    def pair(v, name):
        return None if v is None else _over(v, n, (2,), name)

    E = ElasticConstants
    return E(**{f: pair(getattr(c, f), f) for f in (*E.PER_SIDE, *E.STOPS)},
             **{f: _over(getattr(c, f), n, (), f) for f in E.PER_AXLE}, has_bar=c.has_bar)
