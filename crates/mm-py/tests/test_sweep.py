"""Sweeps: the same table, byte for byte, from `mm-sim sweep`, the local (rayon) executor,
a process pool and a Dask LocalCluster with 2 worker processes; failures are rows."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import pytest

import mm
from conftest import short_scenario

GRID = {"controller.force_law.k_d": [0.0, 0.1], "controller.force_law.k_i": [-1.0, 0.01, 0.02]}
SEEDS = range(0, 2)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return short_scenario(tmp_path_factory.mktemp("sweep"), duration=2.0)


@pytest.fixture(scope="module")
def local(base):
    return mm.sweep(str(base), GRID, seeds=SEEDS)


def test_local_sweep_equals_mm_sim_sweep_csv(base, local, mm_sim, tmp_path):
    mm_sim(
        "sweep", base, "--vary", "controller.force_law.k_d=0.0,0.1",
        "--vary", "controller.force_law.k_i=-1.0,0.01,0.02", "--seeds", "0..2", "--out", tmp_path,
    )
    assert (tmp_path / "sweep.csv").read_text() == local.csv
    local.to_csv(tmp_path / "again.csv")
    assert mm.read_sweep_csv(tmp_path / "again.csv").records == local.records


def test_grid_order_seeds_and_failing_rows(local):
    assert len(local.rows) == 2 * 3 * 2
    assert [r["seed"] for r in local.rows] == [0, 1] * 6
    assert [r["controller.force_law.k_i"] for r in local.rows[:6]] == [-1.0, -1.0, 0.01, 0.01, 0.02, 0.02]
    failed = local.failed
    assert len(failed) == 4 and all("k_i = -1" in r["error"] for r in failed)
    ok = [r for r in local.rows if not r["error"]]
    assert all(r["steps"] == 200 for r in ok)

def test_each_row_equals_a_single_run_with_its_overrides(base, local):
    row = local.rows[9]
    assert (row["controller.force_law.k_d"], row["controller.force_law.k_i"], row["seed"]) == (0.1, 0.01, 1)
    s = mm.load_scenario(base, {"controller.force_law.k_d": 0.1, "controller.force_law.k_i": 0.01, "seed": 1}).run().summary
    for k, v in s.items():
        if k not in ("wall_time_s", "realtime_factor"):
            assert row[k] == v, k


def test_process_pool_gives_the_identical_table(base, local):
    with ProcessPoolExecutor(max_workers=2) as ex:
        pooled = mm.sweep(str(base), GRID, seeds=SEEDS, executor=ex)
    assert pooled.csv == local.csv
    with ThreadPoolExecutor(max_workers=2) as ex:
        assert mm.sweep(str(base), GRID, seeds=SEEDS, executor=ex).csv == local.csv


def test_dask_local_cluster_with_two_workers_gives_the_identical_table(base, local):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            dasked = mm.sweep(str(base), GRID, seeds=SEEDS, executor=client)
    assert dasked.csv == local.csv


def test_progress_counts_every_run(base):
    seen = []
    mm.sweep(str(base), {"seed": [1, 2, 3]}, progress=lambda d, n: seen.append((d, n)))
    assert sorted(seen) == [(1, 3), (2, 3), (3, 3)]


def test_a_grid_takes_sequences_of_values_and_seeds_take_integers(base):
    # A str would be read as its characters: it is an error that says how to pass one value.
    with pytest.raises(TypeError, match=r"grid\['name'\]: expected a sequence of values, got a str \(one value: \['run'\]\)"):
        mm.sweep(str(base), {"name": "run"})
    with pytest.raises(TypeError, match=r"grid\['seed'\]: expected a sequence of values, got int"):
        mm.sweep(str(base), {"seed": 3})
    with pytest.raises(TypeError, match=r"seeds\[0\]: expected an integer, got float 1.7"):
        mm.sweep(str(base), {"controller.force_law.k_i": [0.01]}, seeds=[1.7])
    with pytest.raises(TypeError, match=r"seeds\[1\]: expected an integer, got bool True"):
        mm.sweep(str(base), {"controller.force_law.k_i": [0.01]}, seeds=[0, True])
    with pytest.raises(TypeError, match=r"seeds: expected a sequence of integers, got str"):
        mm.sweep(str(base), {"controller.force_law.k_i": [0.01]}, seeds="12")
    # A tuple, a range and NumPy integers are sequences and integers.
    import numpy as np
    r = mm.sweep(str(base), {"controller.force_law.k_i": (0.01, 0.02)}, seeds=np.arange(1, 3))
    assert len(r.rows) == 4 and not r.failed
    assert [row["seed"] for row in r.rows] == [1, 2, 1, 2]


def test_a_grid_that_sets_a_table_and_a_key_inside_it_is_an_error(base):
    # Before, the key's values were dropped silently while the table still reported them.
    grid = {
        "controller.force_law": [{"kind": "pi_decay", "k_p": 0.0, "k_i": 0.01}],
        "controller.force_law.k_i": [0.02, 0.03],
    }
    with pytest.raises(ValueError, match=r"'controller.force_law' sets the whole table and 'controller.force_law.k_i' a key inside it"):
        mm.sweep(str(base), grid)
