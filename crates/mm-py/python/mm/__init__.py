"""mm: kinematics, dynamics, closed-loop scenarios and parameter sweeps of mobile
manipulators (position and force control with redundancy resolution).

Models and algorithms (SI units; world frame W; coordinates in the tree's order, see
``Model.joint_names``)::

    import numpy as np, mm
    model = mm.Model.built_in("ur10")          # or mm.Model.from_urdf("robot.urdf")
    data = mm.Data(model)                      # buffers, made once
    q, v, a = np.zeros(6), np.zeros(6), np.zeros(6)
    tau = mm.rnea(model, data, q, v, a)        # N·m, shape (6,)
    out = np.empty(6); mm.rnea(model, data, q, v, a, out=out)   # written in place

Scenarios and sweeps::

    sc = mm.load_scenario("scenarios/fig5_14_kd001.toml",
                          {"controller.force_law.k_i": 0.02})
    res = sc.run()                             # res.trajectory["ee_x"], res.summary["steps"]
    table = mm.sweep(sc, {"controller.force_law.k_d": [0.0, 0.01, 0.1]}, seeds=range(3))

The thesis models and the controller pipeline (Fig. 4.6), blocks by keyword arguments
(the scenario tables, ``mm.blocks``), stepped from Python::

    from mm.blocks import Resolver, Observer, ForceLaw, Motion
    planar = mm.PlanarModel(l1=3.5, l2=3.5)    # FK, Jacobian, ρ maps, dynamics
    ctrl = mm.Controller("planar3", resolver=Resolver("analytic"),
                         observer=Observer("threshold", f_desired=[0, 10, 0]),
                         force_law=ForceLaw("pi_decay", k_p=0.0, k_i=0.01, k_d=0.01),
                         motion=Motion("inverse_dynamics"), control_dt=0.01)
    tau = ctrl.step(t, q, v, f_meas, p_ref, v_ref, a_ref)

A force law or resolver written in Python (an object with ``update``/``resolve`` and
``reset``, see ``mm.blocks.UserForceLaw``) plugs in wherever a spec does:
``mm.Controller(..., force_law=MyLaw())``, ``mm.run(scenario, force_law=MyLaw())``.

Errors of the Rust library are ``ValueError`` with the same message; scenario errors are
``mm.ScenarioError`` (a ``ValueError``) with the message ``mm-sim`` prints.
"""

from __future__ import annotations

import collections.abc as _abc
import copyreg as _copyreg
import csv as _csv
import io as _io
import numbers as _numbers
import os as _os
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping

import numpy as _np

from . import _mm, blocks
from ._mm import (
    Controller,
    Data,
    Measurement,
    Model,
    PlanarModel,
    Reference,
    Scenario,
    ScenarioError,
    aba,
    apply_overrides,
    coriolis_matrix,
    coriolis_vector,
    crba,
    fk,
    frame_jacobian,
    frame_jdot_v,
    gravity,
    nonlinear_effects,
    rnea,
    scenario_from_dict,
    scenario_from_toml,
    SpatialModel,
    Split,
    ThesisModel,
)

__all__ = [
    "Controller",
    "Data",
    "Measurement",
    "Model",
    "PlanarModel",
    "Reference",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "SpatialModel",
    "Split",
    "SweepResult",
    "ThesisModel",
    "aba",
    "apply_overrides",
    "blocks",
    "coriolis_matrix",
    "coriolis_vector",
    "crba",
    "fk",
    "frame_jacobian",
    "frame_jdot_v",
    "gravity",
    "load_scenario",
    "nonlinear_effects",
    "rnea",
    "run",
    "scenario_from_dict",
    "scenario_from_toml",
    "sweep",
]


# --- pickling and deep copies of the value types (their fields are their constructor's) ---

_SPLIT_FIELDS = ("arm_p", "arm_v", "arm_a", "base_p", "base_v", "base_a", "rho", "rho_limits", "rho_band", "best_effort", "saturated")


def _split_of(fields: dict[str, Any]) -> Split:
    return Split(**fields)


def _reference_of(p: Any, v: Any, a: Any, base: dict[str, Any]) -> Reference:
    return Reference(p, v, a, **base)


def _measurement_of(q: Any, v: Any, base_pose: Any, force: Any) -> Measurement:
    return Measurement(q, v, base_pose, force)


_copyreg.pickle(Split, lambda s: (_split_of, ({k: getattr(s, k) for k in _SPLIT_FIELDS},)))
_copyreg.pickle(
    Reference,
    lambda r: (
        _reference_of,
        (r.p, r.v, r.a, {k: getattr(r, k) for k in ("base_p", "base_v", "base_a") if getattr(r, k) is not None}),
    ),
)
_copyreg.pickle(Measurement, lambda m: (_measurement_of, (m.q, m.v, m.base_pose, m.force)))


def _thesis_kwargs(model: ThesisModel, table: str) -> dict[str, Any]:
    """The keyword arguments a thesis model was made with, read back from its scenario."""
    d = model.scenario.to_dict()
    kwargs = dict(d.get(table, {}))
    resolver = d.get("controller", {}).get("resolver", {})
    kwargs.update({k: resolver[k] for k in ("rho_min", "delta", "margin") if k in resolver})
    if "gravity" in d.get("plant", {}):
        kwargs["gravity"] = d["plant"]["gravity"]
    return kwargs


def _planar_of(path: Any, kwargs: dict[str, Any]) -> PlanarModel:
    return PlanarModel(path=path, **kwargs)


def _spatial_of(path: Any, kwargs: dict[str, Any]) -> SpatialModel:
    return SpatialModel(path=path, **kwargs)


_copyreg.pickle(PlanarModel, lambda m: (_planar_of, (m.scenario.path, _thesis_kwargs(m, "planar"))))
_copyreg.pickle(SpatialModel, lambda m: (_spatial_of, (m.scenario.path, _thesis_kwargs(m, "spatial"))))


def load_scenario(path: str | _os.PathLike[str], overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Loads the scenario file ``path`` and applies ``overrides`` ({dotted.key: value},
    e.g. ``{"controller.force_law.k_i": 0.02, "walls.0.stiffness": 5e3}``).

    Raises ``mm.ScenarioError`` with the message of ``mm-sim run`` (file, line:column or
    dotted key)."""
    return _mm.load_scenario(_os.fspath(path), dict(overrides) if overrides else None)


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run: ``trajectory`` maps each ``trajectory.csv`` column name
    (``t`` in s, ``q0..`` rad/m, ``v0..``, ``tau0..`` or ``v_cmd0..``, ``ee_x..`` m in W,
    ``f_meas_x..`` N, ...) to a float64 array over the control steps; ``summary`` has the
    ``summary.json`` fields."""

    columns: list[str]
    trajectory: dict[str, _np.ndarray]
    summary: dict[str, Any]


def run(
    scenario: Scenario | str | _os.PathLike[str],
    progress: Callable[[int, int], Any] | None = None,
    *,
    keep: str = "trace",
    resolver: Any = None,
    observer: Any = None,
    force_law: Any = None,
    composer: Any = None,
    motion: Any = None,
) -> RunResult:
    """Runs a scenario (a ``Scenario`` or a file path); ``progress(step, steps)`` is called
    every 1000 control steps.

    A block argument replaces that block of the scenario: an ``mm.blocks`` spec (or a dict
    with ``kind``) replaces its table, exactly as the override ``{"controller.force_law":
    {...}}``; a Python object with ``update``/``reset`` (force law) or ``resolve``/``reset``
    (resolver) is called from the Rust loop at every control step. An exception raised in
    it propagates unchanged (with a note naming the step).

    ``keep="summary"`` returns only the summary (``trajectory`` empty), computed online in
    memory independent of the duration (over 200,000 steps the peak RSS grows < 5 MB:
    ``tests/test_hardening.py``).

    Ctrl-C stops the run within ~0.1 s and raises ``KeyboardInterrupt`` whose ``partial``
    attribute is the ``RunResult`` of the steps run (``summary["status"] == "cancelled"``)."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    return _run_result(
        *scenario.run_raw(
            progress, keep=keep, resolver=resolver, observer=observer, force_law=force_law, composer=composer, motion=motion
        )
    )


def _run_result(columns: list[str], data: _np.ndarray, summary: dict[str, Any]) -> RunResult:
    # Used by Scenario.run (native) too.
    return RunResult(columns=list(columns), trajectory={c: data[i] for i, c in enumerate(columns)}, summary=summary)


def _number(cell: str) -> Any:
    if cell == "":
        return None
    try:
        return int(cell)
    except ValueError:
        pass
    try:
        return float(cell)
    except ValueError:
        return cell


@dataclass
class SweepResult:
    """The table of a sweep, one record per run (exactly the rows of ``sweep.csv``):
    ``index``, the varied keys, ``seed``, ``error`` (empty if the run succeeded), then every
    summary field but the wall-clock ones."""

    header: list[str]
    records: list[list[str]]
    rows: list[dict[str, Any]] = field(init=False)

    def __post_init__(self) -> None:
        self.rows = [{h: (c if h == "error" else _number(c)) for h, c in zip(self.header, r)} for r in self.records]

    @property
    def csv(self) -> str:
        """The ``sweep.csv`` text, byte for byte as ``mm-sim sweep`` writes it."""
        return _mm.sweep_csv(self.header, self.records)

    def to_csv(self, path: str | _os.PathLike[str]) -> None:
        """Writes ``sweep.csv`` to ``path``."""
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(self.csv)

    def column(self, name: str) -> _np.ndarray:
        """A numeric column as float64 (NaN where a run failed)."""
        i = self.header.index(name)
        return _np.array([float(r[i]) if r[i] != "" else _np.nan for r in self.records])

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows of the runs that failed."""
        return [r for r in self.rows if r["error"]]


def _run_record(path: str, text: str, keys: list[str], index: int, values: list[Any], seed: int | None, keep: str | None) -> list[str]:
    # Top-level so that process pools and Dask workers can pickle it by name.
    from . import _mm as native

    return native.sweep_record(path, text, keys, index, values, seed, keep)


def sweep(
    scenario: Scenario | str | _os.PathLike[str],
    grid: Mapping[str, Iterable[Any]],
    seeds: Iterable[int] | None = None,
    executor: Any = None,
    keep_runs: str | _os.PathLike[str] | None = None,
    progress: Callable[[int, int], Any] | None = None,
) -> SweepResult:
    """Runs ``scenario`` for every combination of the ``grid`` values ({dotted.key:
    [values]}, first key slowest) and every seed (fastest), like ``mm-sim sweep``.

    ``executor``: ``None`` runs on all cores of this machine (rayon, in Rust); otherwise any
    object with ``submit(fn, *args)`` returning a future with ``result()``: a
    ``concurrent.futures`` executor or a ``dask.distributed.Client`` (the scenario's
    relative files must then be readable by the workers at the same path). Each run is a
    pure function of the scenario text, its overrides and its seed, so the table is the
    same, bit for bit, whichever executor ran it. A failing run is a row with its error.
    ``keep_runs``: a folder to write each run's own output to (``runs/INDEX/NAME/``).
    ``progress(done, total)`` is called after each run.

    Ctrl-C (with ``executor=None``) stops every run within ~0.1 s and raises
    ``KeyboardInterrupt`` whose ``partial`` attribute is the ``SweepResult`` of the runs
    that had finished. The runs use a thread pool of this process, made anew in a child
    process (``fork``, ``forkserver`` and ``spawn`` all work)."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    path, text = _os.fspath(scenario.path), scenario.text
    keys = list(grid.keys())
    values = [_grid_values(k, grid[k]) for k in keys]
    for a in keys:
        for b in keys:
            if b != a and b.startswith(a + "."):
                raise ValueError(
                    f"grid: {a!r} sets the whole table and {b!r} a key inside it; vary one of them"
                )
    seed_list = None if seeds is None else _seeds(seeds)
    plan = _mm.sweep_plan(keys, values, seed_list)
    keep = None if keep_runs is None else _os.fspath(keep_runs)
    total = len(plan)
    if executor is None:
        count = [0]

        def tick() -> None:
            count[0] += 1
            if progress is not None:
                progress(count[0], total)

        try:
            records = _mm.sweep_local(path, text, keys, plan, keep, tick if progress else None)
        except KeyboardInterrupt as e:
            # Ctrl-C: the runs stop within ~0.1 s; the ones that finished are kept.
            finished = getattr(e, "partial_records", None)
            if finished is not None:
                e.partial = SweepResult(header=_mm.sweep_header(keys), records=[list(r) for r in finished])
            raise
    else:
        futures = [executor.submit(_run_record, path, text, keys, i, vals, seed, keep) for i, vals, seed in plan]
        records = []
        for n, f in enumerate(futures, 1):
            records.append(list(f.result()))
            if progress is not None:
                progress(n, total)
    return SweepResult(header=_mm.sweep_header(keys), records=[list(r) for r in records])


def _grid_values(key: str, values: Any) -> list[Any]:
    """The values of one grid axis: a sequence (list, tuple, range, array), never a str (it
    would be read as its characters) and never a single number."""
    if isinstance(values, (str, bytes)):
        raise TypeError(
            f"grid[{key!r}]: expected a sequence of values, got a {type(values).__name__} "
            f"(one value: [{values!r}])"
        )
    if isinstance(values, _abc.Mapping) or not isinstance(values, _abc.Iterable):
        raise TypeError(f"grid[{key!r}]: expected a sequence of values, got {type(values).__name__}")
    return list(values)


def _seeds(seeds: Any) -> list[int]:
    """The seeds: integers (a bool, float or str is a TypeError, not truncated)."""
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, _abc.Iterable):
        raise TypeError(f"seeds: expected a sequence of integers, got {type(seeds).__name__}")
    out = []
    for i, s in enumerate(seeds):
        if isinstance(s, bool) or not isinstance(s, _numbers.Integral):
            raise TypeError(f"seeds[{i}]: expected an integer, got {type(s).__name__} {s!r}")
        out.append(int(s))
    return out


def read_sweep_csv(path: str | _os.PathLike[str]) -> SweepResult:
    """Reads a ``sweep.csv`` written by ``mm-sim sweep`` or ``SweepResult.to_csv``."""
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(_csv.reader(f))
    return SweepResult(header=rows[0], records=rows[1:])


__all__.append("read_sweep_csv")
del _io
