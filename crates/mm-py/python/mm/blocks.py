"""The blocks of the controller pipeline (thesis Fig. 4.6), given by keyword arguments.

Each class stands for one table of a scenario file: ``Resolver("qp", band=True)`` is the
table ``[controller.resolver]`` with ``kind = "qp"`` and ``band = true``. The keyword
overloads of each class are generated from the scenario schema (``mm-sim schema``) by
``cargo run -p mm-cli --example regenerate``, so a kind registered in the workspace appears
here with its keys and docs and no hand-written change. A spec is only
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
    5.1). The kinds and their keys are those of the scenario files (``kinds("resolver")``;
    the overloads below are generated from the scenario schema)."""

    KEY = "controller.resolver"

    # kinds of [controller.resolver]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["analytic"],
        *,
        band: bool | None = None,
        delta: float | None = None,
        heading: Heading | None = None,
        margin: float | None = None,
        measured_base: bool | None = None,
        rho_min: float | None = None,
    ) -> None:
        """The thesis' resolver, Eq. (4.7) with its sign typo fixed: ρ = clamp(x_WE − d − x̄_b,
        band); `band = false` uses only the workspace limits (Fig. 5.10 "without");
        `measured_base` measures base motion from the measured base instead of the last planned
        one. band: Keep ρ in the manipulability band (true, the thesis' choice) or only in the
        workspace limits (false; Fig. 5.10 "without"). delta: Manipulability half-band Δ, m
        (planar default 1.5, spatial 0.2). heading: Spatial models: the base heading (default
        `"initial"`). margin: Distance of ρ_max inside the workspace boundary, m (default 0.01).
        measured_base: Measure base motion from the measured base (true) or the last planned one
        (false). rho_min: ρ_min, m (planar default 1, spatial 0.3)."""

    @overload
    def __init__(
        self,
        kind: Literal["smooth"],
        *,
        band: bool | None = None,
        delta: float | None = None,
        heading: Heading | None = None,
        margin: float | None = None,
        rho_min: float | None = None,
        v_eps: float | None = None,
        width: float | None = None,
    ) -> None:
        """Smooth base/arm handover (beyond the thesis, §7.1): within `width` of a band edge the
        base takes over gradually; `v_eps` is the speed scale of the outward/inward blend. band:
        Keep ρ1 in the manipulability band (default true). delta: Manipulability half-band Δ, m.
        heading: Spatial models: the base heading (default `"initial"`). margin: Distance of
        ρ_max inside the workspace boundary, m. rho_min: ρ_min, m. v_eps: Speed scale of the
        outward/inward blend, m/s (default 0.01). width: Handover zone inside each band edge, m
        (default 0.05)."""

    @overload
    def __init__(
        self,
        kind: Literal["qp"],
        *,
        band: bool | None = None,
        constraints: Sequence[dict[str, Any]] | None = None,
        delta: float | None = None,
        heading: Heading | None = None,
        margin: float | None = None,
        measured_base: bool | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        rho_min: float | None = None,
    ) -> None:
        """Listing 5.1, the split as a QP on ρ (planar) or the horizontal reach vector r (spatial)
        with weighted objectives and constraints, solved exactly; with only `base_motion` it
        equals `analytic`. band: Keep ρ in the manipulability band (default true). constraints:
        Extra linear constraints (default none). delta: Manipulability half-band Δ, m. heading:
        Spatial models: the base heading (default `"initial"`). margin: Distance of ρ_max inside
        the workspace boundary, m. measured_base: Measure base motion from the measured base
        (default false: last planned). objectives: The weighted objective terms (default: `[{
        kind = "base_motion" }]`, Listing 5.1). rho_min: ρ_min, m."""

    @overload
    def __init__(
        self,
        kind: Literal["weighted_pinv"],
        *,
        damping: float | None = None,
        gain: float | None = None,
        weights: Sequence[float] | None = None,
    ) -> None:
        """Weighted pseudo-inverse, Eq. (2.5)-(2.6) (`damping > 0`: damped least squares),
        integrated by closed-loop IK. damping: Damping λ of the least squares (default 0: the
        exact weighted pseudo-inverse). gain: CLIK gain K, 1/s (default 10). weights: Joint
        weights W per coordinate (default all 1)."""

    @overload
    def __init__(
        self,
        kind: Literal["projected_gradient"],
        *,
        damping: float | None = None,
        gain: float | None = None,
        k0: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        weights: Sequence[float] | None = None,
    ) -> None:
        """Gradient projection on the null space, Eq. (2.7)-(2.9), integrated by closed-loop IK.
        damping: Damping (default 0). gain: CLIK gain, 1/s (default 10). k0: Gradient gain k0 ≥
        0 (default 1). objectives: Secondary objectives (default: manipulability). weights:
        Joint weights (default all 1)."""

    @overload
    def __init__(
        self,
        kind: Literal["reduced_gradient"],
        *,
        arm: Sequence[int] | None = None,
        gain: float | None = None,
        k0: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
    ) -> None:
        """Reduced gradient, Eq. (2.10) (its sign typo fixed), integrated by closed-loop IK. arm:
        The "arm" coordinates forming the non-singular task minor (default: the arm's first
        joints, one per task row). gain: CLIK gain, 1/s (default 10). k0: Gradient gain k0 ≥ 0
        (default 1). objectives: Secondary objectives (default: manipulability)."""

    @overload
    def __init__(
        self,
        kind: Literal["acceleration"],
        *,
        damping: float | None = None,
        k0: float | None = None,
        k_d: float | None = None,
        k_p: float | None = None,
        null_damping: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        weights: Sequence[float] | None = None,
    ) -> None:
        """Acceleration-level resolution, Eq. (2.11)-(2.13) (null-space term projected), integrated
        by second-order closed-loop IK `ẍ = p̈_d + k_d (ṗ_d − ṗ) + k_p (p_d − p)`; the split
        carries accelerations. damping: Damping of the least squares (default 0). k0: Gradient
        gain k0 ≥ 0 (default 1). k_d: CLIK damping K_D, 1/s (default 20). k_p: CLIK stiffness
        K_P, 1/s² (default 100). null_damping: Null-space velocity damping K_D of Eq. 2.13, 1/s
        (default 1). objectives: Secondary objectives (default: manipulability). weights: Joint
        weights (default all 1)."""

    @overload
    def __init__(
        self,
        kind: Literal["velocity_qp"],
        *,
        acceleration_limits: Sequence[float] | None = None,
        backend: Literal["clarabel", "active_set"] | None = None,
        gain: float | None = None,
        joint_weights: Sequence[float] | None = None,
        k0: float | None = None,
        objectives: Sequence[dict[str, Any]] | None = None,
        task_weight: float | None = None,
        velocity_limits: Sequence[float] | None = None,
    ) -> None:
        """Velocity-level QP with joint velocity and acceleration limits, integrated by closed-loop
        IK. acceleration_limits: Joint acceleration limits, rad/s² or m/s² (default 100).
        backend: `"clarabel"` (default) or `"active_set"` (allocation-free). gain: CLIK gain,
        1/s (default 10). joint_weights: Joint regularisation weights (default all 1). k0:
        Gradient gain k0 ≥ 0 on the objectives (default 0). objectives: Secondary objectives
        (default none). task_weight: Task weight (default 1e4). velocity_limits: Joint velocity
        limits, rad/s or m/s (default: the model's, else 10)."""

    @overload
    def __init__(
        self,
        kind: Literal["bypass"],
        *,
        base: dict[str, Any],
    ) -> None:
        """Resolver bypass (§4.4): the base follows `base`, the top-level `[trajectory]` is the arm
        target p_AE in the arm frame; the EE reference recorded is their composition `p_WA(base)
        + R_z(θ) p_AE`. base: The base pose reference (x_b, y_b, θ as the trajectory's x, y, z;
        m, m, rad)."""

    # end of generated kinds

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Observer(Block):
    """``[controller.observer]``: the contact observer (thesis Eq. 4.11, §7.1); kinds:
    ``kinds("observer")``."""

    KEY = "controller.observer"

    # kinds of [controller.observer]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["none"],
    ) -> None:
        """No force control: no contact is ever reported; the measured force is passed on for the
        Jᵀ f feed-forward."""

    @overload
    def __init__(
        self,
        kind: Literal["threshold"],
        *,
        f_desired: Axes,
        position_error: Axes | None = None,
        threshold: Axes | None = None,
    ) -> None:
        """Eq. (4.11): `f_d,i = f_desired,i` while `|f_i| > threshold_i` (and, with
        `position_error`, while the EE position error `|p_d,i − p_WE,i|` exceeds it: both
        conditions of Eq. 4.11). f_desired: Desired contact force per axis while in contact, N
        (signed: the direction the EE pushes). The thesis never states it; the shipped scenarios
        use 10 N. position_error: Eq. (4.11)'s second condition: an axis may be in contact only
        while the EE position error |p_d,i − p_WE,i| exceeds this, m (scalar or per axis;
        default none: the force condition alone). threshold: Per-axis threshold on |f|, N
        (default 0: the thesis' ideal `f > 0`)."""

    @overload
    def __init__(
        self,
        kind: Literal["robust"],
        *,
        f_desired: Axes,
        bias_time_constant: float | None = None,
        cutoff_hz: float | None = None,
        debounce: float | None = None,
        off_threshold: float | None = None,
        on_threshold: float | None = None,
    ) -> None:
        """Hysteresis, debounce, bias zeroing (10 initial samples, then tracked in free space),
        low-pass; the force passed on is zero on axes not in contact, so a drifting free-space
        reading moves nothing. f_desired: Desired contact force per axis while in contact, N
        (signed). bias_time_constant: Bias-tracking time constant in free space, s (default 2).
        cutoff_hz: Low-pass cut-off, Hz (default 5). debounce: Debounce time, s (default 0.05).
        off_threshold: Contact-off threshold, N (default 1.5). on_threshold: Contact-on
        threshold, N (default 3)."""

    # end of generated kinds

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class ForceLaw(Block):
    """``[controller.force_law]``: the force law (thesis §2.3, §4.3), per axis of W; kinds:
    ``kinds("force_law")``."""

    KEY = "controller.force_law"

    # kinds of [controller.force_law]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["none"],
    ) -> None:
        """No force law: p_f = 0."""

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
        """PI with integral decay, Eq. (4.10)/(4.12) as a leaky integrator: `I_k = I_{k−1} + Δf dt
        − K_d I_{k−1}`, `p_f = K_P Δf + K_I I_k`. k_p: K_P, m/N. k_i: K_I, m/(N·s). k_d: Decay
        K_d per control step, in [0, 1] (default 0). limit: |p_f| limit per axis, m (default
        none)."""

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
        """Eq. (2.29) `K_A p̈_f + K_V ṗ_f + K_S p_f = Δf`, exact zero-order-hold discretisation;
        against a wall of stiffness k_s with the reference d0 inside it, the steady force is f_d
        (`K_S = 0`) or `k_s (K_S d0 + f_d) / (K_S + k_s)`. k_a: Virtual mass K_A, N·s²/m (> 0).
        k_v: Virtual damping K_V, N·s/m (≥ 0). k_s: Virtual spring K_S, N/m (≥ 0; default 0: Eq.
        2.29 exactly). limit: |p_f| limit per axis, m (default none)."""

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
        """Eq. (2.22)-(2.23) `K_M p̈_f + K_D ṗ_f + K_P p_f = −f`; the steady force against a wall
        of stiffness k_s is `k_s K_P d0 / (K_P + k_s)`; f_d is not used. k_m: Desired inertia
        K_M, kg (> 0). k_d: Desired damping K_D, N·s/m (≥ 0). k_p: Desired stiffness K_P, N/m (>
        0). limit: |p_f| limit per axis, m (default none)."""

    @overload
    def __init__(
        self,
        kind: Literal["hybrid"],
        *,
        selection: Sequence[bool],
        inner: ForceLaw | dict[str, Any],
    ) -> None:
        """Hybrid position/force selection, Eq. (2.24): the inner law acts on the axes with
        `selection = true`; the others are position-controlled (p_f = 0). selection:
        Force-controlled axes of W (true: force-controlled). inner: The inner force law (an
        inline table with its own `kind`: any registered force law but another hybrid)."""

    @overload
    def __init__(
        self,
        kind: Literal["adaptive_integral"],
        *,
        forgetting: float | None = None,
        k_initial: float | None = None,
        k_max: float | None = None,
        k_min: float | None = None,
        lag: float | None = None,
        limit: float | None = None,
        rate: float | None = None,
    ) -> None:
        """Parameters of [`AdaptiveIntegral`] (also the keys of `kind = "adaptive_integral"` in a
        scenario's `[controller.force_law]`). forgetting: Forgetting factor of the estimator per
        update, in (0, 1] (default 0.98). k_initial: Stiffness estimate before any data, N/m (>
        0; default 1e4). k_max: Upper bound of the estimate, N/m (≥ k_min; default 1e6). k_min:
        Lower bound of the estimate, N/m (> 0; default 10). lag: Delay from an offset to the
        end-effector's motion compensated by the estimator, s (≥ 0; default 0.07; at most 62
        control periods). limit: |p_f| limit per axis, m (> 0; default none). rate: Desired
        decay rate of the force error, 1/s (> 0; default 1: settled to 2 % in ≈ 4 s)."""

    # end of generated kinds

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Composer(Block):
    """``[controller.composer]``: joining the split with the force offset (thesis Eq.
    4.13-4.15, §7.1); kinds: ``kinds("composer")``."""

    KEY = "controller.composer"

    # kinds of [controller.composer]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["parallel"],
    ) -> None:
        """Eq. 4.13-4.15: the arm absorbs p_f, with both ρ limits (the thesis implemented only the
        lower one)."""

    @overload
    def __init__(
        self,
        kind: Literal["pre_resolution"],
    ) -> None:
        """§7.1: p_f shifts the EE reference before the resolver, which distributes it between arm
        and base (the base takes it where the arm is at its band edge)."""

    # end of generated kinds

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Motion(Block):
    """``[controller.motion]``: the motion controller (thesis §4.2, §6); kinds:
    ``kinds("motion")``."""

    KEY = "controller.motion"

    # kinds of [controller.motion]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["inverse_dynamics"],
        *,
        base_k_d: float | None = None,
        base_k_p: float | None = None,
        damping: float | None = None,
        k_d: float | None = None,
        k_p: float | None = None,
    ) -> None:
        """Task-space inverse dynamics, Eq. (4.8), (2.11), (4.2) on the split task (torque
        commands); the thesis' gains. base_k_d: K_D of the base rows, 1/s (default `k_d`).
        base_k_p: K_P of the base rows, 1/s² (default `k_p`). damping: Damping of the
        least-squares fallback near singularities (default 1e-3). k_d: K_D of the arm rows, 1/s
        (default 70). k_p: K_P of the arm rows, 1/s² (default 1200, thesis §5)."""

    @overload
    def __init__(
        self,
        kind: Literal["joint_pd"],
        *,
        damping: float | None = None,
        k_d: PerCoordinate | None = None,
        k_p: PerCoordinate | None = None,
    ) -> None:
        """The joint-space PD law of Eq. (2.20), `α = q̈_d + K_P (q_d − q) + K_D (q̇_d − q̇)`, with
        the torque of Eq. (2.18) `τ = M α + C + G + Jᵀ f`; the joint targets solve the split
        task by Newton steps from the previous target. damping: Damping of the least-squares
        fallback of the target solve (default 1e-3). k_d: K_D per coordinate (or one for all),
        1/s (default 40: critically damped). k_p: K_P per coordinate (or one for all), 1/s²
        (default 400)."""

    @overload
    def __init__(
        self,
        kind: Literal["inverse_kinematics"],
        *,
        a_max: Sequence[float] | None = None,
        damping: float | None = None,
        gain: float | None = None,
        v_max: Sequence[float] | None = None,
    ) -> None:
        """Closed-loop IK with velocity/acceleration limits (thesis §6, Fig. 6.2):
        position/velocity commands for the servo plant. a_max: Acceleration limits per
        coordinate (default: the plant's). damping: Damping of the least-squares fallback
        (default 1e-3). gain: Task-error gain, 1/s (default 10). v_max: Velocity limits per
        coordinate (default: the plant's)."""

    # end of generated kinds

    def __init__(self, kind: str, **params: Any) -> None:
        super().__init__(kind, **params)


class Plant(Block):
    """``[plant]``: what the controller drives; kinds: ``kinds("plant")``. For a stepped
    ``mm.Controller`` it sets the gravity of the models' dynamics and the default limits
    of the inverse-kinematics controller."""

    KEY = "plant"

    # kinds of [plant]: generated from the schema by `cargo run -p mm-cli --example regenerate`
    @overload
    def __init__(
        self,
        kind: Literal["dynamic"],
        *,
        effort_max: Sequence[float] | None = None,
        enforce_limits: bool | None = None,
        gravity: float | None = None,
        q_max: Sequence[float] | None = None,
        q_min: Sequence[float] | None = None,
        v_max: Sequence[float] | None = None,
    ) -> None:
        """Rigid-body dynamics with contact, `M q̈ + C + G = τ − J_WEᵀ f` (thesis Eq. 2.17 / 5.1),
        gravity along −y (planar) or −z; planar3: Eq. 3.7-3.11 with `[planar]`; spatial6:
        `models/spatial6.urdf`; URDF robots: the tree. Needs a torque controller
        (`inverse_dynamics`, `joint_pd`). effort_max: Effort limits per coordinate, N·m or N
        (default: the model's). enforce_limits: Enforce the joint limits (default true).
        gravity: Gravity magnitude, m/s² (planar: along −y, spatial: along −z; default 9.81).
        q_max: Upper position limits per coordinate (default: the model's). q_min: Lower
        position limits per coordinate (default: the model's). v_max: Velocity limits per
        coordinate (default: the model's)."""

    @overload
    def __init__(
        self,
        kind: Literal["servo"],
        *,
        a_max: Sequence[float] | None = None,
        enforce_limits: bool | None = None,
        position_gain: PerCoordinate | None = None,
        q_max: Sequence[float] | None = None,
        q_min: Sequence[float] | None = None,
        time_constant: PerCoordinate | None = None,
        v_max: Sequence[float] | None = None,
    ) -> None:
        """Kinematic servo plant of position-controlled joints and a velocity-commanded base
        (thesis §6, Fig. 6.2): each coordinate follows `v_ref = v_cmd + k_p (q_cmd − q)` through
        a first-order lag with velocity and acceleration limits. Needs `inverse_kinematics`.
        a_max: Acceleration limits per coordinate (default as `v_max`; none for other URDFs).
        enforce_limits: Enforce the position limits (default true). position_gain:
        Position-error gain k_p, 1/s, scalar or per coordinate (default 0). q_max: Upper
        position limits per coordinate (default: the model's). q_min: Lower position limits per
        coordinate (default: the model's). time_constant: First-order lag time constant T, s,
        scalar or per coordinate (default 0.02). v_max: Velocity limits per coordinate (default:
        the UR10/Ridgeback limits for spatial6 and the built-in layout, the URDF's for other
        robots, none for planar3)."""

    # end of generated kinds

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
    """The keys (besides ``kind``) the scenario parser accepts for ``block`` of ``kind``
    (from the scenario schema)."""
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
