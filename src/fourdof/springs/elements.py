"""The elastic-element interface of an axle: one class per element, found by registration.

An axle's elastic elements turn the wheel travels (and the kinematics block's named
channels, ``fourdof.kinematics.base.CH``) into generalised forces on the wheels, and the
reaction on the body. Each element is one class in one module, registered here with
``@register``; everything that lists an axle's elements (the loader's tables, the bounds,
the static rates, the assembly's chain, a stack of setups, the summary and ``check``, the
HTML report, the workbench's keys, the result's corner forces) iterates ``ELEMENTS``
instead of naming them.

An element class gives:

* ``key`` (its table under ``[front]``/``[rear]``), ``label``, ``setup_group`` (the
  workbench's group), ``bounds`` (its file keys' physical ranges, SI);
* ``from_section(sec)``: the element read from its table (``fourdof.config.Section``), or,
  for a linkage element, ``read_table(axle_section, ir_required=...)``: its table(s) read
  under the axle's, giving the loader a ``LinkageTable`` (the axle's fields and the
  kinematics context, its installation ratios, it fills);
* ``wheel_forces(travel_left_m, travel_right_m, channels)``: its generalised wheel forces'
  change from static [N] (left, right), positive pushing the wheel down and the body up,
  from the wheel travels [m] and the axle's kinematic channels (``AxleChannels``, read by
  name: ``channels.values[..., CH.spring_travel]``) for an element that acts through the
  linkage;
* ``heave_rate_N_per_m()`` and ``roll_stiffness_N_m_per_rad(track_m)``: its static
  contribution to the axle's heave rate (both wheels together) and roll stiffness;
* ``summary()``: its data for ``check`` (JSON-ready), and ``check_line(summary)``: one line.

The element's numbers may each be one per setup ((N, 1) arrays, ``fourdof.setups``): its
equations broadcast over that axis, and ``over``/``stacked`` lay a batch out generically.

The corner springs (``corner_spring``), the anti-roll bar (``anti_roll_bar``) and the bump
stops (``bump_stop``) are elements of this interface too, registered with
``through_linkage``: each reads its own table(s) with the axle (``read_table``, in
``in_read_order``; their ratios feed its kinematics build), is built from the axle by
``from_axle`` (``LINKAGE_ELEMENTS``), and their forces are computed by the
springs block's compiled row loop (``fourdof.springs.kernels.elastic_rows``), which inlines
their modules' equations; their ``wheel_forces`` is the same equation on arrays (checked
against the loop on every example car). The other elements (``ELEMENTS``) act on the
axle's travels and are added to the same elastic force, one loop in
``fourdof.solver.assembly.Assembly.evaluate``. The static rates of an axle
(``fourdof.springs.static_rates``) are the sums of every element's.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

REGISTERED: dict[str, type[AxleElement]] = {}
"""Every registered axle element: vehicle-file table name -> class (registration order)."""

ELEMENTS: dict[str, type[AxleElement]] = {}
"""The registered elements an axle carries in ``Axle.elements``, each read from its own table
(``from_section``) and added to the chain by the assembly (the third spring...)."""

LINKAGE_ELEMENTS: dict[str, type[AxleElement]] = {}
"""The registered elements built from the axle's own springs, bar and stops (``from_axle``),
whose forces the compiled row loop ``fourdof.springs.kernels.elastic_rows`` computes from
their modules' equations (``through_linkage``): the corner springs, the bar, the stops."""


def register(cls: type[AxleElement]) -> type[AxleElement]:
    """Class decorator: make ``cls`` an axle element that the loader and reports discover."""
    if cls.key in REGISTERED:
        raise RuntimeError(f"elastic element '{cls.key}' registered twice")
    REGISTERED[cls.key] = cls
    (LINKAGE_ELEMENTS if cls.through_linkage else ELEMENTS)[cls.key] = cls
    return cls


class AxleElement(ABC):
    """One elastic element of an axle (a frozen dataclass in each subclass; SI)."""

    key: ClassVar[str]
    label: ClassVar[str]
    setup_group: ClassVar[str] = "springs"
    bounds: ClassVar[dict[str, tuple[float, float, str]]] = {}
    #: True: built from the axle (``from_axle``) and evaluated by the compiled row loop
    #: ``fourdof.springs.kernels.elastic_rows``, which inlines this element's equations
    through_linkage: ClassVar[bool] = False

    @classmethod
    @abstractmethod
    def from_section(cls, sec) -> AxleElement:
        """The element from its vehicle-file table ``sec`` (unknown keys refused)."""

    @abstractmethod
    def wheel_forces(self, travel_left_m, travel_right_m, channels=None) -> tuple[Any, Any]:
        """Generalised wheel forces, change from static [N] (left, right)."""

    @classmethod
    def from_axle(cls, axle, preload_N, static_generalised_N) -> AxleElement | None:
        """A linkage element from the axle's own data and its springs' static preloads and
        generalised forces [N] (None where the axle has none of it)."""
        raise NotImplementedError(f"{cls.label} is read from its own table")

    @abstractmethod
    def heave_rate_N_per_m(self, static=None):
        """Static heave rate added to the axle, both wheels together [N/m]; ``static``: the
        axle's kinematic channels at static (``AxleChannels``), for an element through the
        linkage."""

    @abstractmethod
    def roll_stiffness_N_m_per_rad(self, track_m, static=None):
        """Static roll stiffness added to the axle [N m/rad] (``static`` as above)."""

    @abstractmethod
    def summary(self) -> dict:
        """The element's data for ``check`` (SI, JSON-ready)."""

    @staticmethod
    def check_line(summary: dict) -> str:
        """One line of ``fourdof check`` from ``summary()``."""
        return ", ".join(f"{k} {v:.4g}" for k, v in summary.items())

    # -- a linkage element's rows in the vehicle summary, ``check`` and the HTML report ------
    # (discovered by ``fourdof.vehicle.summary``, ``fourdof.commands.check`` and
    # ``fourdof.report.html`` from ``LINKAGE_ELEMENTS``, in registration order)
    #: the corner table's rows of ``fourdof check``: (label, corner-record key, scale, format)
    check_rows: ClassVar[tuple[tuple[str, str, float, str], ...]] = ()
    #: the corner table's rows of the HTML report: (label, corner-record key, scale, format)
    report_rows: ClassVar[tuple[tuple[str, str, float, str], ...]] = ()
    #: True: the element's corner-record keys close the record (after the tyre's), else they
    #: follow the corner's loads and masses
    corner_record_last: ClassVar[bool] = False
    #: the element's place among the linkage elements' rows (``in_summary_order``)
    summary_order: ClassVar[int] = 100

    @classmethod
    def corner_record(cls, axle, side: int, rates: dict, preload_N) -> dict:
        """The element's entries in corner ``side`` (0 left, 1 right)'s summary record (SI,
        JSON-ready), from the axle, its static rates (``springs.static_rates``) and its
        springs' static preloads [N]."""
        return {}

    @classmethod
    def axle_record(cls, axle, rates: dict) -> dict:
        """The element's entries in the axle's summary record (SI, JSON-ready)."""
        return {}

    @staticmethod
    def check_corner_lines(corner: str, record: dict) -> list[str]:
        """Lines of ``fourdof check`` for one corner's record (after the corner table)."""
        return []

    @staticmethod
    def check_axle_lines(axle_name: str, record: dict) -> list[str]:
        """Lines of ``fourdof check`` for one axle's record (after the roll stiffness)."""
        return []

    # -- a batch of setups: every number field laid out with a leading setup axis ----------
    def over(self, n: int, layout) -> AxleElement:
        """This element with each number field in a stack's layout (``layout(value, n,
        name)``: a shared value repeated over n setups, a per-setup one as it is)."""
        return dataclasses.replace(self, **{f.name: layout(getattr(self, f.name), n, f.name)
                                            for f in dataclasses.fields(self)})

    @classmethod
    def stacked(cls, members: list[AxleElement]) -> AxleElement:
        """One element whose number fields are the members' stacked as (N, 1)."""
        return dataclasses.replace(members[0], **{
            f.name: np.array([float(getattr(m, f.name)) for m in members]).reshape(-1, 1)
            for f in dataclasses.fields(members[0])})


@dataclasses.dataclass(frozen=True)
class LinkageTable:
    """What a linkage element's table(s) give the loader (``LinkageElement.read_table``).

    axle : the ``fourdof.vehicle.Axle`` fields it fills (``springs``, ``bar``, ``bump_stops``)
    context : the ``fourdof.kinematics.base.AxleContext`` fields it fills, read before the
        kinematics are built (the installation ratios, whether there is a bar)
    ratio_from_kinematics : what the kinematics must supply because the file left it out
        (``"spring installation ratio"``), for the loader's note; None if nothing
    """

    axle: dict[str, Any]
    context: dict[str, Any] = dataclasses.field(default_factory=dict)
    ratio_from_kinematics: str | None = None


class LinkageElement(AxleElement):
    """An element read with its axle (``read_table``: its ratios feed the axle's kinematics
    build, before any element exists; built by ``from_axle``) and evaluated by the compiled
    row loop ``fourdof.springs.kernels.elastic_rows``, which inlines its equations: the
    corner springs, the bar, the bump stops."""

    through_linkage: ClassVar[bool] = True

    @classmethod
    @abstractmethod
    def read_table(cls, axle_section, *, ir_required: bool) -> LinkageTable:
        """Read the element's table(s) under the axle's table ``axle_section``
        (``fourdof.config.Section``; unknown keys refused, every error one sentence naming
        the file and key): the axle's fields and the kinematics context it fills.
        ``ir_required``: the axle's kinematics type needs the installation ratios from the
        file (its registry trait ``ir_from_file``)."""

    @classmethod
    def from_section(cls, sec):
        raise NotImplementedError(f"{cls.label}: read with the axle (read_table), "
                                  "their ratios feeding its kinematics")


def axle_elements(axle) -> tuple:
    """The registered elements an axle carries (``Axle.elements``), in registration order."""
    return tuple(getattr(axle, "elements", ()))


def linkage_elements(axle, preload_N, static_generalised_N) -> dict:
    """The axle's linkage elements (corner springs, bar, stops): {key: element or None}."""
    return {key: cls.from_axle(axle, preload_N, static_generalised_N)
            for key, cls in LINKAGE_ELEMENTS.items()}


def square_jacobian(J) -> np.ndarray:
    """An installation Jacobian as (2, 2), or (..., 2, 2) where it is one per setup of a
    batch (a 4-element array, or a (..., 4) one, reads as 2 x 2)."""
    J = np.asarray(J, float)
    if J.size == 4:
        return J.reshape(2, 2)
    return J.reshape(J.shape[:-1] + (2, 2)) if J.shape[-1] == 4 else J


def transposed_times(p, J) -> np.ndarray:
    """``p @ J`` [N] of a pair ``p`` (2,) or (..., 2) and a Jacobian ``J`` (2, 2) or
    (..., 2, 2) (``square_jacobian``): the generalised forces of element forces ``p``."""
    p, J = np.asarray(p, float), square_jacobian(J)
    if J.ndim == 2:
        return p @ J
    return (p[..., None, :] @ J)[..., 0, :]


def in_summary_order() -> list[type[AxleElement]]:
    """The linkage element classes in the order their rows are printed (``summary_order``,
    then registration): the corner springs, the bar, the bump stops, then any new one."""
    return sorted(LINKAGE_ELEMENTS.values(), key=lambda cls: cls.summary_order)


def in_read_order() -> list[type[AxleElement]]:
    """The linkage element classes in the order the loader reads their tables (that of their
    rows, ``in_summary_order``: the corner springs, the bar, the bump stops, then any new
    one), which is the order their errors are found in."""
    return in_summary_order()


def matvec(J, y) -> np.ndarray:
    """``J @ y`` over any leading axes: J (..., 2, 2) (a 4-element array reads as 2 x 2),
    y (..., 2)."""
    J = np.asarray(J, float)
    J = J.reshape(J.shape[:-1] + (2, 2)) if J.shape[-1] == 4 else J
    return (J @ y[..., None])[..., 0]


def virtual_work(force_N, ratio, jacobian=None) -> np.ndarray:
    """Generalised wheel forces [N] (..., 2) of two element forces ``force_N`` (..., 2):
    ``Q_j = Σ_i F_i J_ij`` through the 2x2 Jacobian ``J_ij = dx_i/ds_j`` where the sides are
    coupled, else ``Q = F IR`` with each side's ratio ``ratio`` (..., 2)."""
    if jacobian is None:
        return force_N * ratio
    J = np.asarray(jacobian, float)
    J = J.reshape(J.shape[:-1] + (2, 2)) if J.shape[-1] == 4 else J
    return force_N[..., 0, None] * J[..., 0, :] + force_N[..., 1, None] * J[..., 1, :]
