"""Reads a run's recording.rrd back with the Rerun Python SDK and compares it with the
run's trajectory.csv (scripts/test_rerun.sh runs it on the 9-DoF scenario).

MM_RRD_RUN names the run folder (OUT/NAME of `mm-sim run ... --rerun`).

* `world/ee` (Points3D, f32) equals `ee_x, ee_y, ee_z` of trajectory.csv rounded to f32,
  and `plots/ee_position/{x,y,z}` (Scalars, f64) equal them exactly: the CSV prints the
  shortest text that reads back as the same f64;
* the timeline `sim_time` holds the CSV's `t` (to the nanosecond of Rerun's durations),
  one row per control step (the shipped scenarios are below the decimation limit).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from rerun.experimental import RrdReader

RUN = Path(os.environ.get("MM_RRD_RUN", "target/rerun-test/ridgeback_ur10_wall_dynamic"))


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = np.array(body, dtype=np.float64).T
    return {name: cols[i] for i, name in enumerate(header)}


def timeline_and_values(chunks, entity: str, component: str):
    """(sim_time in ns, values) of every row of `entity`, sorted by time."""
    times, values = [], []
    for c in chunks:
        if c.entity_path != entity or c.is_static:
            continue
        rb = c.to_record_batch()
        if component not in rb.schema.names:
            continue
        t = rb.column("sim_time").cast(pa.int64()).to_numpy()
        times.append(t)
        values.extend(rb.column(component).to_pylist())
    t = np.concatenate(times)
    order = np.argsort(t, kind="stable")
    return t[order], [values[i] for i in order]


@pytest.fixture(scope="module")
def run():
    rrd = RUN / "recording.rrd"
    if not rrd.is_file():
        pytest.fail(f"{rrd} is missing: run `mm-sim run ... --rerun` first")
    chunks = RrdReader(rrd).stream().to_chunks()
    return read_csv(RUN / "trajectory.csv"), chunks


def test_timeline_is_the_csv_time_of_every_step(run):
    traj, chunks = run
    t_ns, _ = timeline_and_values(chunks, "/world/ee", "Points3D:positions")
    expected = np.round(traj["t"] * 1e9).astype(np.int64)
    assert len(t_ns) == len(expected)
    np.testing.assert_array_equal(t_ns, expected)


def test_ee_points_equal_the_csv_positions_rounded_to_f32(run):
    traj, chunks = run
    _, pos = timeline_and_values(chunks, "/world/ee", "Points3D:positions")
    got = np.array([p[0] for p in pos], dtype=np.float32)
    want = np.stack([traj["ee_x"], traj["ee_y"], traj["ee_z"]], axis=1).astype(np.float32)
    assert got.shape == want.shape
    np.testing.assert_array_equal(got, want)
    # The run moves: a recording of a constant point would pass the equality vacuously.
    assert np.ptp(want[:, 0]) > 0.01


def test_ee_position_series_equal_the_csv_exactly(run):
    traj, chunks = run
    for axis in "xyz":
        _, vals = timeline_and_values(chunks, f"/plots/ee_position/{axis}", "Scalars:scalars")
        got = np.array([v[0] for v in vals])
        np.testing.assert_array_equal(got, traj[f"ee_{axis}"])


def test_force_series_is_the_norm_of_the_csv_force(run):
    traj, chunks = run
    _, vals = timeline_and_values(chunks, "/plots/force/f_true", "Scalars:scalars")
    got = np.array([v[0] for v in vals])
    want = np.sqrt(traj["f_true_x"] ** 2 + traj["f_true_y"] ** 2 + traj["f_true_z"] ** 2)
    np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-12)
    assert got.max() > 5.0  # the 9-DoF scenario pushes 10 N on its wall


def test_the_robots_end_effector_frame_is_at_the_recorded_end_effector(run):
    """The robot is drawn from the model's FK: one displayed frame (the end-effector's)
    has the CSV's end-effector position at every step (both f32)."""
    traj, chunks = run
    want = np.stack([traj["ee_x"], traj["ee_y"], traj["ee_z"]], axis=1).astype(np.float32)
    frames = sorted(
        {c.entity_path for c in chunks if c.entity_path.startswith("/world/robot/frames/")}
    )
    assert len(frames) >= 5, frames  # base, mount, arm joints, tool
    best = np.inf
    for f in frames:
        try:
            _, tr = timeline_and_values(chunks, f, "Transform3D:translation")
        except ValueError:  # a visual's static child: no timeline
            continue
        got = np.array([t[0] if isinstance(t, list) and len(t) == 1 else t for t in tr], dtype=np.float32)
        if got.shape == want.shape:
            best = min(best, float(np.abs(got - want).max()))
    assert best <= 1e-6, best
