"""Type stubs of the native module mm._mm (SI units; world frame W; tree coordinate order)."""

from os import PathLike
from typing import Any, Callable, Sequence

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
    def run(self, progress: Callable[[int, int], Any] | None = None) -> Any:
        """Returns an mm.RunResult."""
    def run_raw(self, progress: Callable[[int, int], Any] | None = None) -> tuple[list[str], np.ndarray, dict[str, Any]]: ...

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
