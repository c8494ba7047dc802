"""The blocks of the controller pipeline (thesis Fig. 4.6), given by keyword arguments.

Each class stands for one table of a scenario file: ``Resolver("qp", band=True)`` is the
table ``[controller.resolver]`` with ``kind = "qp"`` and ``band = true``. A spec is only
data (``spec.table``); it is parsed, validated and built by the scenario code of ``mm-sim``
when a ``mm.Controller`` or a run is made from it, so every key, default, unit and error
message is that of the scenario files (``docs/scenarios.md``; ``kinds()`` and ``fields()``
list what the parser accepts). ``None`` values are left out (the key's default applies);
a spec given as a value (``Hybrid``'s ``inner``) becomes its table.

Force laws and redundancy resolvers may also be written in Python: any object with the
methods of ``UserForceLaw`` or ``UserResolver`` can stand where a ``ForceLaw`` or
``Resolver`` spec does; the Rust pipeline then calls it at every control step.

Example::

    import mm
    from mm.blocks import Resolver, Observer, ForceLaw, Motion

    ctrl = mm.Controller(
        "planar3",
        resolver=Resolver("analytic", rho_min=1.0, delta=1.5),
        observer=Observer("threshold", f_desired=[0.0, 10.0, 0.0]),
        force_law=ForceLaw("pi_decay", k_p=0.0, k_i=0.01, k_d=0.01),
        motion=Motion("inverse_dynamics", k_p=1200.0, k_d=70.0),
        control_dt=0.01,
        q0=[0.99, -1.57, 1.15],
    )
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal, Protocol, Sequence, overload, runtime_checkable

import numpy as np

from . import _mm

Axes = float | Sequence[float]
"""A scalar for the three axes of W, or one value per axis."""
PerCoordinate = float | Sequence[float]
"""A scalar for every coordinate, or one value per coordinate."""
Heading = float | Literal["initial", "free"]
"""The base heading of the spatial resolvers: an angle (rad), ``"initial"`` or ``"free"``."""


def _table_value(v: Any) -> Any:
    if isinstance(v, Block):
        return dict(v.table)
    if isinstance(v, (list, tuple)):
        return [_table_value(x) for x in v]
    if isinstance(v, dict):
        return {k: _table_value(x) for k, x in v.items() if x is not None}
    return v


class Block:
    """A scenario table: ``kind`` and its keys (see the subclasses)."""

    KEY: ClassVar[str] = ""
    """The table's dotted key in a scenario file."""

    def __init__(self, kind: str, **params: Any) -> None:
        if not isinstance(kind, str):
            raise TypeError(f"{self.KEY}: kind must be a str, got {type(kind).__name__}")
        self.table: dict[str, Any] = {"kind": kind}
        """The table as the scenario parser reads it."""
        self.table.update({k: _table_value(v) for k, v in params.items() if v is not None})

    @property
    def kind(self) -> str:
        """The block kind (``kind`` key)."""
        return self.table["kind"]

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.table == self.table  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        args = ", ".join([repr(self.kind)] + [f"{k}={v!r}" for k, v in self.table.items() if k != "kind"])
        return f"{type(self).__name__}({args})"


class Resolver(Block):
    """``[controller.resolver]``: redundancy resolution (thesis §2.1.2, §4.1, §4.4, Listing
    5.1). ρ-level kinds on the thesis' ρ maps: ``analytic`` (Eq. 4.7), ``smooth``
    (handover, §7.1), ``qp`` (Listing 5.1); joint-space kinds integrated by closed-loop IK:
    ``weighted_pinv`` (Eq. 2.5-2.6), ``projected_gradient`` (Eq. 2.7-2.9),
    ``reduced_gradient`` (Eq. 2.10), ``acceleration`` (Eq. 2.11-2.13), ``velocity_qp``;
    ``bypass`` (§4.4: arm and base references given separately)."""

    KEY = "controller.resolver"

    @overload
    def __init__(
        self,
        kind: Literal["analytic"],
        *,
        band: bool | None = None,
        measured_base: bool | None = None,
        rho_min: float | None = None,
        delta: float | None = None,
        margin: float | None = None,
        heading: Heading | None = None,
    ) -> None:
        """band: keep ρ in the manipulability band (default true) or only in the limits;
        measured_base: minimal base motion from the measured (true) or the last planned base
        (default false); rho_min, delta, margin: the ρ limits, m (planar 1, 1.5, 0.01;
        spatial 0.3, 0.2, 0.01); heading (spatial): default "initial"."""

    @overload
    def __init__(
        self,
        kind: Literal["smooth"],
        *,
        band: bool | None = None,
        width: float | None = None,
        v_eps: float | None = None,
        rho_min: float | None = None,
        delta: float | None = None,
        margin: float | None = None,
        heading: Heading | None = None,
    ) -> None:
        """width: handover zone inside each band edge, m (default 0.05); v_eps: speed scale
        of the blend, m/s (default 0.01)."""

    @overload
    def __init__(
        self,
        kind: Literal["qp"],
        *,
        band: bool | None = None,
        measured_base: bool | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        constraints: Sequence[dict[str, Any]] | None = None,
        rho_min: float | None = None,
        delta: float | None = None,
        margin: float | None = None,
        heading: Heading | None = None,
    ) -> None:
        """objectives: weighted terms ``{"kind": "base_motion" | "manipulability_optimum" |
        "manipulability_measure" | "reach_centring" | "pan_centring" | "quadratic",
        "weight": w, ...}`` (default base motion); constraints: ``{"a": [a0, a1], "lo": lo,
        "hi": hi}``."""

    @overload
    def __init__(
        self,
        kind: Literal["weighted_pinv"],
        *,
        gain: float | None = None,
        weights: Sequence[float] | None = None,
        damping: float | None = None,
    ) -> None:
        """gain: CLIK gain, 1/s (default 10); weights: joint weights (default 1); damping:
        damped least squares λ (default 0)."""

    @overload
    def __init__(
        self,
        kind: Literal["projected_gradient"],
        *,
        gain: float | None = None,
        weights: Sequence[float] | None = None,
        damping: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        k0: float | None = None,
    ) -> None:
        """objectives: ``{"kind": "manipulability" | "joint_range" | "obstacle_clearance",
        "weight": w, ...}`` (default manipulability); k0: gradient gain (default 1)."""

    @overload
    def __init__(
        self,
        kind: Literal["reduced_gradient"],
        *,
        gain: float | None = None,
        arm: Sequence[int] | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        k0: float | None = None,
    ) -> None:
        """arm: the coordinates of the non-singular task minor (default the arm's first)."""

    @overload
    def __init__(
        self,
        kind: Literal["acceleration"],
        *,
        k_p: float | None = None,
        k_d: float | None = None,
        weights: Sequence[float] | None = None,
        damping: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        k0: float | None = None,
        null_damping: float | None = None,
    ) -> None:
        """k_p: CLIK stiffness, 1/s² (default 100); k_d: CLIK damping, 1/s (default 20);
        null_damping: null-space velocity damping of Eq. 2.13, 1/s (default 1)."""

    @overload
    def __init__(
        self,
        kind: Literal["velocity_qp"],
        *,
        gain: float | None = None,
        backend: Literal["clarabel", "active_set"] | None = None,
        task_weight: float | None = None,
        joint_weights: Sequence[float] | None = None,
        velocity_limits: Sequence[float] | None = None,
        acceleration_limits: Sequence[float] | None = None,
        k0: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
    ) -> None:
        """backend: "clarabel" (default) or "active_set" (allocation-free); task_weight
        (default 1e4); limits in rad/s (m/s) and rad/s² (m/s²)."""

    @overload
    def __init__(self, kind: Literal["bypass"], *, base: dict[str, Any] | None = None) -> None:
        """base: the base pose trajectory table (x_b, y_b, θ as x, y, z) of a scenario run;
        a stepped ``mm.Controller`` takes the base reference from ``step(base_p=...)``."""

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Observer(Block):
    """``[controller.observer]``: the contact observer (thesis Eq. 4.11, §7.1): ``none``,
    ``threshold``, ``robust``."""

    KEY = "controller.observer"

    @overload
    def __init__(self, kind: Literal["none"]) -> None: ...

    @overload
    def __init__(
        self,
        kind: Literal["threshold"],
        *,
        f_desired: Axes,
        threshold: Axes | None = None,
        position_error: Axes | None = None,
    ) -> None:
        """f_desired: desired contact force per axis in contact, N (signed); threshold: on
        |f|, N (default 0); position_error: Eq. 4.11's position condition, m (default none)."""

    @overload
    def __init__(
        self,
        kind: Literal["robust"],
        *,
        f_desired: Axes,
        on_threshold: float | None = None,
        off_threshold: float | None = None,
        debounce: float | None = None,
        cutoff_hz: float | None = None,
        bias_time_constant: float | None = None,
    ) -> None:
        """Hysteresis (on 3 N, off 1.5 N), debounce (0.05 s), low-pass (5 Hz) and bias
        tracking in free space (time constant 2 s)."""

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class ForceLaw(Block):
    """``[controller.force_law]``: the force law (thesis §2.3, §4.3), per axis of W:
    ``none``, ``pi_decay`` (Eq. 4.10/4.12, leaky integrator), ``admittance`` (Eq. 2.29),
    ``impedance`` (Eq. 2.22-2.23), ``hybrid`` (Eq. 2.24)."""

    KEY = "controller.force_law"

    @overload
    def __init__(self, kind: Literal["none"]) -> None: ...

    @overload
    def __init__(
        self,
        kind: Literal["pi_decay"],
        *,
        k_p: Axes,
        k_i: Axes,
        k_d: Axes | None = None,
        limit: Axes | None = None,
    ) -> None:
        """k_p: m/N; k_i: m/(N·s); k_d: decay per control step in [0, 1] (default 0);
        limit: |p_f| per axis, m (default none)."""

    @overload
    def __init__(
        self,
        kind: Literal["admittance"],
        *,
        k_a: Axes,
        k_v: Axes,
        k_s: Axes | None = None,
        limit: Axes | None = None,
    ) -> None:
        """K_A p̈_f + K_V ṗ_f + K_S p_f = Δf: k_a N·s²/m (> 0), k_v N·s/m, k_s N/m (default 0)."""

    @overload
    def __init__(
        self,
        kind: Literal["impedance"],
        *,
        k_m: Axes,
        k_d: Axes,
        k_p: Axes,
        limit: Axes | None = None,
    ) -> None:
        """K_M p̈_f + K_D ṗ_f + K_P p_f = −f: k_m kg, k_d N·s/m, k_p N/m."""

    @overload
    def __init__(
        self,
        kind: Literal["hybrid"],
        *,
        selection: Sequence[bool],
        inner: ForceLaw | dict[str, Any],
    ) -> None:
        """selection: force-controlled axes of W; inner: the law on those axes."""

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Composer(Block):
    """``[controller.composer]``: joining the split with the force offset (thesis Eq.
    4.13-4.15, §7.1): ``parallel`` (the arm absorbs p_f within the ρ limits) or
    ``pre_resolution`` (p_f shifts the reference before the resolver)."""

    KEY = "controller.composer"

    def __init__(self, kind: Literal["parallel", "pre_resolution"]) -> None:
        super().__init__(kind)


class Motion(Block):
    """``[controller.motion]``: the motion controller (thesis §4.2, §6):
    ``inverse_dynamics`` (Eq. 4.8, 2.11, 4.2; torques), ``joint_pd`` (Eq. 2.20 with
    Eq. 2.18; torques), ``inverse_kinematics`` (CLIK, Fig. 6.2; position/velocity)."""

    KEY = "controller.motion"

    @overload
    def __init__(
        self,
        kind: Literal["inverse_dynamics"],
        *,
        k_p: float | None = None,
        k_d: float | None = None,
        base_k_p: float | None = None,
        base_k_d: float | None = None,
        damping: float | None = None,
    ) -> None:
        """k_p: 1/s² (default 1200, thesis §5); k_d: 1/s (default 70); base_k_p, base_k_d:
        the base rows (default k_p, k_d); damping: least-squares fallback (default 1e-3)."""

    @overload
    def __init__(
        self,
        kind: Literal["joint_pd"],
        *,
        k_p: PerCoordinate | None = None,
        k_d: PerCoordinate | None = None,
        damping: float | None = None,
    ) -> None:
        """k_p: 1/s² (default 400); k_d: 1/s (default 40)."""

    @overload
    def __init__(
        self,
        kind: Literal["inverse_kinematics"],
        *,
        gain: float | None = None,
        v_max: Sequence[float] | None = None,
        a_max: Sequence[float] | None = None,
        damping: float | None = None,
    ) -> None:
        """gain: task-error gain, 1/s (default 10); v_max, a_max: per coordinate (default:
        the plant's)."""

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Plant(Block):
    """``[plant]``: ``dynamic`` (rigid-body dynamics with contact, Eq. 5.1; torque
    commands) or ``servo`` (kinematic servo, position/velocity commands). For a stepped
    ``mm.Controller`` it sets the gravity of the models' dynamics and the default limits
    of the inverse-kinematics controller."""

    KEY = "plant"

    @overload
    def __init__(
        self,
        kind: Literal["dynamic"],
        *,
        gravity: float | None = None,
        enforce_limits: bool | None = None,
        q_min: Sequence[float] | None = None,
        q_max: Sequence[float] | None = None,
        v_max: Sequence[float] | None = None,
        effort_max: Sequence[float] | None = None,
    ) -> None:
        """gravity: m/s² (default 9.81)."""

    @overload
    def __init__(
        self,
        kind: Literal["servo"],
        *,
        v_max: Sequence[float] | None = None,
        a_max: Sequence[float] | None = None,
        time_constant: PerCoordinate | None = None,
        position_gain: PerCoordinate | None = None,
        enforce_limits: bool | None = None,
        q_min: Sequence[float] | None = None,
        q_max: Sequence[float] | None = None,
    ) -> None:
        """time_constant: first-order lag T, s (default 0.02); position_gain: 1/s (default 0)."""

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


_CLASSES: dict[str, type[Block]] = {
    "resolver": Resolver,
    "observer": Observer,
    "force_law": ForceLaw,
    "composer": Composer,
    "motion": Motion,
    "plant": Plant,
}


def kinds(block: str) -> list[str]:
    """The kinds the scenario parser accepts for ``block`` (``"resolver"``, ``"observer"``,
    ``"force_law"``, ``"composer"``, ``"motion"``, ``"plant"``)."""
    return _mm.block_kinds(_CLASSES[block].KEY)


def fields(block: str, kind: str) -> list[str]:
    """The keys (besides ``kind``) the scenario parser accepts for ``block`` of ``kind``."""
    return _mm.block_fields(_CLASSES[block].KEY, kind)


@runtime_checkable
class UserForceLaw(Protocol):
    """A force law written in Python (the ``mm_core::ForceLaw`` trait): turns the force
    error into an end-effector position offset (thesis §4.3)."""

    def update(self, dt: float, f_desired: np.ndarray, f_measured: np.ndarray) -> Sequence[float] | np.ndarray:
        """Advances the law by ``dt`` (s) with the desired and measured force (3,) (N, in W;
        fresh arrays each call) and returns the offset p_f: 3 finite numbers, m in W."""
        ...

    def reset(self) -> None:
        """Forgets integrators and filters (called before a run and by ``Controller.reset``)."""
        ...


@runtime_checkable
class UserResolver(Protocol):
    """A redundancy resolver written in Python (the ``mm_core::RedundancyResolver`` trait):
    splits the end-effector reference between the mobile base and the arm (thesis §4.1)."""

    def resolve(self, t: float, dt: float, reference: _mm.Reference, measurement: _mm.Measurement) -> _mm.Split:
        """The split for ``reference`` at time ``t`` (s) with control period ``dt`` (s) given
        the latest ``measurement``; every field of the returned ``mm.Split`` is used (the
        contract of ``mm_core::RedundancyResolver``: base and arm compose to the reference)."""
        ...

    def reset(self) -> None:
        """Forgets everything that depends on earlier calls."""
        ...


__all__ = [
    "Axes",
    "Block",
    "Composer",
    "ForceLaw",
    "Heading",
    "Motion",
    "Observer",
    "PerCoordinate",
    "Plant",
    "Resolver",
    "UserForceLaw",
    "UserResolver",
    "fields",
    "kinds",
]
