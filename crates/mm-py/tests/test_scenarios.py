"""Scenarios from Python: the same runs, numbers and errors as `mm-sim run` / `check`."""

import csv
import json

import numpy as np
import pytest

import mm
from conftest import short_scenario

TIMING = {"wall_time_s", "realtime_factor"}


def test_run_with_an_override_equals_mm_sim_run_of_the_edited_file(tmp_path, mm_sim):
    base = short_scenario(tmp_path)
    sc = mm.load_scenario(base, {"controller.force_law.k_i": 0.02})
    calls = []
    res = sc.run(progress=lambda k, n: calls.append((k, n)))
    assert calls == [(k, 300) for k in range(1000, 301, 1000)] or calls == []
    edited = tmp_path / "edited.toml"
    edited.write_text(base.read_text().replace("k_i = 0.01", "k_i = 0.02"))
    mm_sim("run", edited, "--out", tmp_path / "out")
    folder = tmp_path / "out" / "fig5_14_kd001_short"
    ref = json.loads((folder / "summary.json").read_text())
    assert {k: v for k, v in res.summary.items() if k not in TIMING} == {k: v for k, v in ref.items() if k not in TIMING}
    with open(folder / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    assert res.columns == rows[0]
    table = np.array(rows[1:], dtype=float)
    for i, c in enumerate(res.columns):
        np.testing.assert_allclose(res.trajectory[c], table[:, i], rtol=1e-12, atol=1e-12, err_msg=c)


def test_progress_is_called_every_1000_steps(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path, duration=25.0))
    calls = []
    sc.run(progress=lambda k, n: calls.append((k, n)))
    assert calls == [(1000, 2500), (2000, 2500)]


def test_a_scenario_from_its_own_dict_runs_the_same(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path))
    again = mm.scenario_from_dict(sc.to_dict(), path=str(tmp_path / "copy.toml"))
    a, b = sc.run(), again.run()
    for c in a.columns:
        assert np.array_equal(a.trajectory[c], b.trajectory[c]), c
    assert sc.with_overrides({"seed": 9}).seed == 9 and sc.seed == 1


def _cli_error(mm_sim, path):
    r = mm_sim("check", path, check=False)
    assert r.returncode == 2
    return r.stderr.strip().removeprefix("mm-sim: ")


def test_errors_are_the_cli_messages(tmp_path, mm_sim):
    bad = short_scenario(tmp_path, extra="\n[sensor]\nnoise_stdd = 1.0\n")
    with pytest.raises(mm.ScenarioError) as e:
        mm.load_scenario(bad)
    assert str(e.value) == _cli_error(mm_sim, bad)
    out_of_range = short_scenario(tmp_path, duration=-1.0)
    with pytest.raises(mm.ScenarioError) as e:
        mm.load_scenario(out_of_range)
    assert str(e.value) == _cli_error(mm_sim, out_of_range)
    with pytest.raises(ValueError, match="no_such.toml"):
        mm.load_scenario(tmp_path / "no_such.toml")


def test_bad_overrides_name_the_key(tmp_path):
    base = short_scenario(tmp_path)
    with pytest.raises(mm.ScenarioError, match=r"controller\.force_law\.k_x: unknown field `k_x`"):
        mm.load_scenario(base, {"controller.force_law.k_x": 1.0})
    with pytest.raises(mm.ScenarioError, match=r"duration\.x: `duration` is a float"):
        mm.load_scenario(base, {"duration.x": 1.0})
    with pytest.raises(mm.ScenarioError, match="k_i = -1"):
        mm.load_scenario(base, {"controller.force_law.k_i": -1.0})
    with pytest.raises(TypeError, match="cannot put a object"):
        mm.load_scenario(base, {"seed": object()})
