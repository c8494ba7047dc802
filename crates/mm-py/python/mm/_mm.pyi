"""Type stubs of the native module mm._mm (SI units; world frame W; tree coordinate order)."""

from os import PathLike
from typing import Any, Callable, Literal, Sequence

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Frame = int | str

class ScenarioError(ValueError):
    """A scenario error with the message mm-sim prints (file, line:column or dotted key)."""

class Model:
    """A kinematic tree with inertials (immutable)."""
    @staticmethod
    def from_urdf(path: str) -> Model: ...
    @staticmethod
    def from_urdf_string(text: str, source: str = "<string>") -> Model: ...
    @staticmethod
    def built_in(name: str) -> Model:
        """`ur10`, `ridgeback_ur10`, `planar3`, `spatial6` (tree order)."""
    @staticmethod
    def built_ins() -> list[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]: ...
    @property
    def default_ee(self) -> int | None: ...
    @property
    def total_mass(self) -> float:
        """kg"""
    def frame_id(self, name: str) -> int: ...
    def joint_id(self, name: str) -> int: ...
    def joint_index(self, name: str) -> int:
        """Velocity coordinate of joint `name`."""

class Data:
    """Buffers of every algorithm for one model; made once, calls do not allocate."""
    def __init__(self, model: Model, gravity: Sequence[float] | None = None) -> None:
        """`gravity`: free-fall acceleration in W, m/s² (default (0, 0, -9.81))."""
    gravity: tuple[float, float, float] | list[float]

def fk(
    model: Model, data: Data, q: ArrayLike, frame: Frame, out: tuple[np.ndarray, np.ndarray] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """World pose of `frame`: (p_WF (3,) m, R_WF (3, 3))."""
def frame_jacobian(model: Model, data: Data, q: ArrayLike, frame: Frame, out: np.ndarray | None = None) -> np.ndarray:
    """J_WF (6, nv): rows 0-2 linear velocity of the frame origin, rows 3-5 angular velocity, in W (Eq. 2.1)."""
def frame_jdot_v(
    model: Model, data: Data, q: ArrayLike, v: ArrayLike, frame: Frame, out: np.ndarray | None = None
) -> np.ndarray:
    """J̇_WF v (6,): classical linear (m/s²) and angular (rad/s²) acceleration at q̈ = 0, in W (Eq. 2.11)."""
def rnea(
    model: Model, data: Data, q: ArrayLike, v: ArrayLike, a: ArrayLike, out: np.ndarray | None = None
) -> np.ndarray:
    """τ = M a + C v + G (nv,), N·m / N (Eq. 2.17)."""
def nonlinear_effects(model: Model, data: Data, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
    """C(q, v) v + G(q) (nv,)."""
def crba(model: Model, data: Data, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
    """M(q) (nv, nv)."""
def aba(
    model: Model, data: Data, q: ArrayLike, v: ArrayLike, tau: ArrayLike, out: np.ndarray | None = None
) -> np.ndarray:
    """q̈ = M⁻¹ (τ − C v − G) (nv,)."""
def gravity(model: Model, data: Data, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
    """G(q) (nv,)."""
def coriolis_vector(model: Model, data: Data, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
    """C(q, v) v (nv,)."""
def coriolis_matrix(model: Model, data: Data, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
    """C(q, v) (nv, nv), Ṁ − 2C skew-symmetric."""

class Scenario:
    """A validated scenario: file path, TOML text with overrides applied."""
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> PathLike[str]: ...
    @property
    def text(self) -> str: ...
    @property
    def duration(self) -> float:
        """s"""
    @property
    def control_dt(self) -> float:
        """s"""
    @property
    def seed(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...
    def with_overrides(self, overrides: dict[str, Any]) -> Scenario: ...
    def run(
        self,
        progress: Callable[[int, int], Any] | None = None,
        *,
        keep: Literal["trace", "summary"] = "trace",
        resolver: Any = None,
        observer: Any = None,
        force_law: Any = None,
        composer: Any = None,
        motion: Any = None,
    ) -> Any:
        """Returns an mm.RunResult; a block argument replaces that block (see mm.run);
        `keep="summary"`: the summary only, in memory independent of the duration."""
    def run_raw(
        self,
        progress: Callable[[int, int], Any] | None = None,
        *,
        keep: Literal["trace", "summary"] = "trace",
        resolver: Any = None,
        observer: Any = None,
        force_law: Any = None,
        composer: Any = None,
        motion: Any = None,
    ) -> tuple[list[str], np.ndarray, dict[str, Any]]: ...

def load_scenario(path: str, overrides: dict[str, Any] | None = None) -> Scenario: ...
def scenario_from_dict(table: dict[str, Any], path: str | None = None, overrides: dict[str, Any] | None = None) -> Scenario: ...
def scenario_from_toml(text: str, path: str | None = None, overrides: dict[str, Any] | None = None) -> Scenario: ...
def apply_overrides(file: str, text: str, overrides: dict[str, Any]) -> str: ...
def sweep_plan(keys: list[str], values: list[list[Any]], seeds: list[int] | None = None) -> list[tuple[int, list[Any], int | None]]: ...
def sweep_record(
    path: str, text: str, keys: list[str], index: int, values: list[Any], seed: int | None = None, keep: str | None = None
) -> list[str]: ...
def sweep_local(
    path: str,
    text: str,
    keys: list[str],
    plan: list[tuple[int, list[Any], int | None]],
    keep: str | None = None,
    progress: Callable[[], Any] | None = None,
) -> list[list[str]]: ...
def sweep_header(keys: list[str]) -> list[str]: ...
def sweep_csv(header: list[str], records: list[list[str]]) -> str: ...

def block_kinds(key: str) -> list[str]:
    """The kinds the scenario parser accepts for the table `key` (e.g. "controller.resolver")."""
def block_fields(key: str, kind: str) -> list[str]:
    """The keys (besides `kind`) the scenario parser accepts for the table `key` of `kind`."""

class ThesisModel:
    """What PlanarModel and SpatialModel share: EE kinematics in W and the dynamics (SI units)."""
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def scenario(self) -> Scenario:
        """The scenario the keyword arguments stand for."""
    def ee_pose(self, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(p_WE (3,) m, R_WE (3, 3)) in W."""
    def ee_position(self, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """p_WE (3,), m, in W."""
    def ee_jacobian(self, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """J_WE (6, nv): rows 0-2 linear, 3-5 angular velocity of the EE, in W."""
    def ee_jdot_v(self, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """J̇_WE v (6,): classical acceleration at q̈ = 0, in W."""
    def mass_matrix(self, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """M(q) (nv, nv)."""
    def coriolis(self, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """C(q, v) v (nv,)."""
    def gravity(self, q: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """G(q) (nv,)."""
    def nonlinear_effects(self, q: ArrayLike, v: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """C(q, v) v + G(q) (nv,)."""

class PlanarModel(ThesisModel):
    """The thesis' planar model (§3.1), q = [q1, q2, x_b], with its ρ map (Eq. 3.4-3.6, 4.6)."""
    def __init__(
        self,
        *,
        path: str | None = None,
        l1: float | None = None,
        l2: float | None = None,
        d: float | None = None,
        h: float | None = None,
        m0: float | None = None,
        m1: float | None = None,
        m2: float | None = None,
        c1: float | None = None,
        c2: float | None = None,
        i1: float | None = None,
        i2: float | None = None,
        rho_min: float | None = None,
        delta: float | None = None,
        margin: float | None = None,
        gravity: float | None = None,
    ) -> None:
        """The keys of [planar] (m, kg, kg·m²), the ρ limits of [controller.resolver] (m) and
        the gravity of [plant] (m/s², along −y); errors as mm-sim's for those keys."""
    @property
    def lengths(self) -> tuple[float, float]:
        """(l1, l2), m."""
    @property
    def offset(self) -> tuple[float, float]:
        """(d, h), m."""
    @property
    def rho_limits(self) -> tuple[float, float, float]:
        """(rho_min, margin, delta), m."""
    @property
    def d_opt(self) -> float:
        """sqrt(l1² + l2²), m (Eq. 4.5)."""
    def arm_fk(self, q1: float, q2: float) -> tuple[float, float]:
        """p_AE (Eq. 3.1), m."""
    def manipulability(self, q2: float) -> float:
        """l1 l2 |sin q2| (Eq. 4.5), m²."""
    def rho_of_q(self, q: ArrayLike) -> tuple[tuple[float, float], float]:
        """((x_WE, y_WE), ρ) (Eq. 3.4)."""
    def rho_of_ee(self, x_we: float, x_b: float) -> float:
        """ρ = x_WE − (x_b + d)."""
    def base_of_rho(self, x_we: float, rho: float) -> float:
        """x_b = x_WE − ρ − d (Eq. 3.5)."""
    def arm_target(self, p_we: ArrayLike, rho: float) -> tuple[float, float]:
        """p_AE = (ρ, y_WE − h)."""
    def q_of_rho(self, p_we: ArrayLike, rho: float, elbow: str = "up") -> list[float]:
        """[q1, q2, x_b] for p_WE = (x, y) and ρ; elbow "up" (q2 ≤ 0) or "down"."""
    def rho_bounds(self, y: float) -> list[float]:
        """(ρ_lo, ρ_hi) at EE height y (Eq. 3.6), m."""
    def rho_opt(self, y: float) -> float | None:
        """ρ_opt at height y (Eq. 4.6), m."""
    def manipulability_band(self, y: float) -> list[float]:
        """The band (Eq. 4.6) at height y, m."""
    def rho_bounds_jet(self, y: float) -> list[tuple[float, float, float]]:
        """Each bound with its first two height derivatives."""
    def manipulability_band_jet(self, y: float) -> list[tuple[float, float, float]]:
        """Each band edge with its first two height derivatives."""

class SpatialModel(ThesisModel):
    """The thesis' spatial model (§3.2), q = [q1, q2, q3, x_b, y_b, θ], with its ρ maps."""
    def __init__(
        self,
        *,
        path: str | None = None,
        l1: float | None = None,
        l2: float | None = None,
        l3: float | None = None,
        d: float | None = None,
        rho_min: float | None = None,
        delta: float | None = None,
        margin: float | None = None,
        gravity: float | None = None,
    ) -> None:
        """The keys of [spatial] (m), the ρ1 limits (m) and the gravity (m/s², along −z)."""
    @property
    def lengths(self) -> tuple[float, float, float]:
        """(l1, l2, l3), m."""
    @property
    def offset(self) -> float:
        """d, m."""
    @property
    def rho_limits(self) -> tuple[float, float, float]: ...
    @property
    def d_opt(self) -> float: ...
    def arm_base(self, x_b: float, y_b: float, theta: float) -> list[float]:
        """p_WA (3,) in W, m."""
    def rho_of_q(self, q: ArrayLike) -> tuple[list[float], list[float]]:
        """(p_WE, [ρ1, ρ2, ρ3]) (Eq. 3.16)."""
    def rho_of_ee(self, p_we: ArrayLike, base: ArrayLike) -> list[float]: ...
    def base_of_rho(self, p_we: ArrayLike, rho1: float, rho2: float, theta: float) -> list[float]:
        """(x_b, y_b, θ) (Eq. 3.19)."""
    def arm_target(self, p_we: ArrayLike, rho1: float, rho2: float) -> list[float]:
        """p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z_WE)."""
    def q_of_rho(self, p_we: ArrayLike, rho1: float, rho2: float, theta: float, elbow: str = "up") -> list[float]: ...
    def rho_bounds(self, z: float) -> list[float]:
        """(ρ1_lo, ρ1_hi) at height z (Eq. 3.17), m."""
    def rho_opt(self, z: float) -> float | None: ...
    def manipulability_band(self, z: float) -> list[float]: ...
    def rho_bounds_jet(self, z: float) -> list[tuple[float, float, float]]: ...
    def manipulability_band_jet(self, z: float) -> list[tuple[float, float, float]]: ...

class Split:
    """A resolver's output: arm target in the arm frame, base pose in W, ρ and flags."""
    def __init__(
        self,
        *,
        arm_p: ArrayLike | None = None,
        arm_v: ArrayLike | None = None,
        arm_a: ArrayLike | None = None,
        base_p: ArrayLike | None = None,
        base_v: ArrayLike | None = None,
        base_a: ArrayLike | None = None,
        rho: ArrayLike | None = None,
        rho_limits: ArrayLike | None = None,
        rho_band: ArrayLike | None = None,
        best_effort: bool = False,
        saturated: bool = False,
    ) -> None: ...
    @property
    def arm_p(self) -> np.ndarray:
        """p_AE (3,), m, arm frame."""
    @property
    def arm_v(self) -> np.ndarray: ...
    @property
    def arm_a(self) -> np.ndarray: ...
    @property
    def base_p(self) -> np.ndarray:
        """(x_b, y_b, θ) (3,) in W."""
    @property
    def base_v(self) -> np.ndarray: ...
    @property
    def base_a(self) -> np.ndarray: ...
    @property
    def rho(self) -> np.ndarray:
        """[ρ1, ρ2, ρ3] (3,)."""
    @property
    def rho_limits(self) -> np.ndarray:
        """(2,), m."""
    @property
    def rho_band(self) -> np.ndarray:
        """(2,), m."""
    @property
    def best_effort(self) -> bool: ...
    @property
    def saturated(self) -> bool: ...

class Reference:
    """An EE reference in W, or (kind "separate") an arm target in the arm frame and a base pose."""
    def __init__(
        self,
        p: ArrayLike,
        v: ArrayLike | None = None,
        a: ArrayLike | None = None,
        *,
        base_p: ArrayLike | None = None,
        base_v: ArrayLike | None = None,
        base_a: ArrayLike | None = None,
    ) -> None: ...
    @property
    def kind(self) -> str:
        """"end_effector" or "separate"."""
    @property
    def p(self) -> np.ndarray: ...
    @property
    def v(self) -> np.ndarray: ...
    @property
    def a(self) -> np.ndarray: ...
    @property
    def base_p(self) -> np.ndarray | None: ...
    @property
    def base_v(self) -> np.ndarray | None: ...
    @property
    def base_a(self) -> np.ndarray | None: ...

class Measurement:
    """Joint state q, v, base pose (x_b, y_b, θ) in W and wrist force (N, in W)."""
    def __init__(self, q: ArrayLike, v: ArrayLike, base_pose: ArrayLike | None = None, force: ArrayLike | None = None) -> None: ...
    @property
    def q(self) -> np.ndarray: ...
    @property
    def v(self) -> np.ndarray: ...
    @property
    def base_pose(self) -> np.ndarray: ...
    @property
    def force(self) -> np.ndarray: ...

class Controller:
    """The whole-body controller of Fig. 4.6, built from block specs (mm.blocks) and Python blocks."""
    def __init__(
        self,
        model: str,
        *,
        resolver: Any,
        motion: Any,
        observer: Any = None,
        force_law: Any = None,
        composer: Any = None,
        plant: Any = None,
        planar: dict[str, Any] | None = None,
        spatial: dict[str, Any] | None = None,
        robot: dict[str, Any] | None = None,
        control_dt: float = 0.01,
        q0: Sequence[float] | None = None,
        path: str | None = None,
    ) -> None: ...
    @staticmethod
    def from_scenario(
        scenario: Scenario,
        *,
        resolver: Any = None,
        observer: Any = None,
        force_law: Any = None,
        composer: Any = None,
        motion: Any = None,
    ) -> Controller: ...
    def step(
        self,
        t: float,
        q: ArrayLike,
        v: ArrayLike,
        f: ArrayLike,
        p: ArrayLike,
        v_ref: ArrayLike | None = None,
        a_ref: ArrayLike | None = None,
        *,
        base_p: ArrayLike | None = None,
        base_v: ArrayLike | None = None,
        base_a: ArrayLike | None = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """One control period; returns τ (nv,) (torque controllers) or the velocity set-point."""
    def reset(self) -> None: ...
    def set_position_error(self, e: ArrayLike) -> None: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def control_dt(self) -> float: ...
    @property
    def command_kind(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def command_tau(self) -> np.ndarray: ...
    @property
    def command_q(self) -> np.ndarray: ...
    @property
    def command_v(self) -> np.ndarray: ...
    @property
    def p_f(self) -> np.ndarray: ...
    @property
    def f_desired(self) -> np.ndarray: ...
    @property
    def f_filtered(self) -> np.ndarray: ...
    @property
    def in_contact(self) -> list[bool]: ...
    @property
    def split_resolved(self) -> Split: ...
    @property
    def split(self) -> Split: ...
    @property
    def reference(self) -> Reference: ...
