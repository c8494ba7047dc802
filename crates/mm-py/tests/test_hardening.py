"""Reliability of the bindings under hostile or unlucky use: values nested without end,
sweeps in processes started by fork/forkserver/spawn, Ctrl-C during runs and sweeps.

Each case runs in a child interpreter where a crash (SIGSEGV) or a hang would otherwise
take the test session with it; every child has a timeout."""

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import mm
import conftest
from conftest import SCENARIOS

FIG = str(SCENARIOS / "fig5_14_kd001.toml")
# ~10 µs per control step: a run of 300 s (150,000 steps) takes ~1.5 s.
SLOW = str(SCENARIOS / "ridgeback_ur10_wall_dynamic.toml")


def _child(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


# --- nesting: a clear error naming the key, never a stack overflow ------------------------


def _deep_list(n):
    v = 1.0
    for _ in range(n):
        v = [v]
    return v


@pytest.mark.parametrize("depth", [40, 7000])
def test_an_override_nested_thousands_deep_is_a_type_error_naming_the_key(depth):
    with pytest.raises(TypeError, match=r"trajectory\.speed.*nested more than 32 levels"):
        mm.load_scenario(FIG, {"trajectory.speed": _deep_list(depth)})


def test_a_dict_that_contains_itself_is_a_type_error_not_a_crash():
    d = {"k_i": 0.01}
    d["self"] = d
    with pytest.raises(TypeError, match=r"controller\.force_law\.self\.self.*contains itself"):
        mm.load_scenario(FIG, {"controller.force_law": d})


def test_a_list_that_contains_itself_in_a_sweep_grid_is_a_type_error():
    a = [0.01]
    a.append(a)
    with pytest.raises(TypeError, match=r"grid\[.*k_i.*nested more than"):
        mm.sweep(FIG, {"controller.force_law.k_i": a})


def test_a_block_spec_nested_without_end_is_a_type_error_naming_the_table():
    spec = {"kind": "pi_decay", "k_i": _deep_list(7000)}
    with pytest.raises(TypeError, match=r"force_law.*k_i.*nested more than"):
        mm.load_scenario(FIG).run(force_law=spec)


def test_a_complex_value_is_a_type_error_naming_its_place():
    with pytest.raises(TypeError, match=r"trajectory\.points\[1\]\[0\]: cannot put a complex"):
        mm.load_scenario(FIG, {"trajectory.points": [[0.0, 1.0, 0.0], [1j, 1.0, 0.0]]})


def test_nesting_is_checked_in_a_child_interpreter_too():
    # The case that killed the interpreter (SIGSEGV) before the depth bound.
    r = _child(
        f"""
        import mm
        v = 1.0
        for _ in range(100_000):
            v = [v]
        try:
            mm.load_scenario({FIG!r}, {{"trajectory.speed": v}})
        except TypeError as e:
            print("TypeError", e)
        """
    )
    assert r.returncode == 0, r.stderr
    assert "nested more than 32 levels" in r.stdout


# --- fork safety: a sweep after a sweep, in a child of every start method ------------------


def _sweep_rows(_=None):
    s = mm.load_scenario(FIG, {"duration": 0.5})
    return [r[:3] for r in mm.sweep(s, {"controller.force_law.k_i": [0.01, 0.02]}).records]


@pytest.mark.parametrize("method", ["fork", "forkserver", "spawn"])
def test_a_sweep_in_a_child_process_after_one_in_the_parent_finishes(method):
    before = _sweep_rows()  # the parent's sweep starts its thread pool
    ctx = mp.get_context(method)
    with ctx.Pool(1) as pool:
        res = pool.apply_async(_sweep_rows)
        rows = res.get(timeout=120)  # hung forever with rayon's global pool after fork
    assert rows == before


# --- Ctrl-C: stops a run or a sweep within 0.1 s, KeyboardInterrupt with the partial result -


def _interrupted(code: str, after: float) -> tuple[subprocess.CompletedProcess, float]:
    p = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # Wait for the child to say it is running, then interrupt it.
    assert p.stdout.readline().strip() == "started"
    time.sleep(after)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    return subprocess.CompletedProcess(p.args, p.returncode, out, err), t0


def test_ctrl_c_stops_a_long_run_and_raises_keyboard_interrupt_with_the_partial_result():
    code = f"""
        import sys, time
        import mm
        s = mm.load_scenario({SLOW!r}, {{"duration": 300.0}})
        print("started", flush=True)
        try:
            s.run()
        except KeyboardInterrupt as e:
            t1 = time.monotonic()
            r = e.partial
            t = r.trajectory["t"]
            print("interrupted", len(t), t[-1], r.summary["status"], repr(t1), flush=True)
        """
    r, t0 = _interrupted(code, 0.5)
    assert r.returncode == 0, r.stderr
    assert "PanicException" not in r.stderr
    word, n, t_last, status, t1 = r.stdout.split()
    assert word == "interrupted"
    assert int(n) > 1000 and 0.0 < float(t_last) < 300.0
    assert status == "cancelled"
    assert float(t1) - t0 < 0.1 + 0.05  # stopped within 0.1 s (+ the child's wake-up)


def test_ctrl_c_stops_a_sweep_and_keeps_the_variants_that_finished():
    code = f"""
        import time
        import mm
        s = mm.load_scenario({FIG!r}, {{"duration": 20000.0}})
        print("started", flush=True)
        try:
            mm.sweep(s, {{"controller.force_law.k_i": [0.01, 0.02, 0.03, 0.04]}})
        except KeyboardInterrupt as e:
            t1 = time.monotonic()
            print("interrupted", len(e.partial.records), repr(t1), flush=True)
        """
    r, t0 = _interrupted(code, 1.0)
    assert r.returncode == 0, r.stderr
    assert "PanicException" not in r.stderr
    word, n, t1 = r.stdout.split()
    assert word == "interrupted" and int(n) == 0  # none of the 20000 s runs had finished
    assert float(t1) - t0 < 0.1 + 0.05


def test_a_run_after_an_interrupted_one_runs_normally():
    r = _child(
        f"""
        import os, signal, threading, mm
        s = mm.load_scenario({SLOW!r}, {{"duration": 300.0}})
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            s.run()
        except KeyboardInterrupt:
            pass
        r = mm.load_scenario({FIG!r}, {{"duration": 1.0}}).run()
        print(r.summary["status"], len(r.trajectory["t"]))
        """
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["ok", "100"]


# --- the session-wide panic counter (conftest.py) ------------------------------------------
def test_the_panic_counter_sees_a_panic_on_stderr():
    # The counter's own check: a report whose stderr has the hook's message is counted.
    class Report:
        capstderr = "thread 'main' panicked at src/lib.rs:1:1:\nboom"
        failed = False
        nodeid = "self-check"
        when = "call"

    before = len(conftest._PANICKED)
    conftest.pytest_runtest_logreport(Report())
    assert len(conftest._PANICKED) == before + 1
    conftest._PANICKED.pop()


# --- outputs checked like inputs; no silent coercions ---------------------------------------

import numpy as np  # noqa: E402


def _ur10():
    m = mm.Model.built_in("ur10")
    return m, mm.Data(m), np.zeros(6)


def test_rnea_whose_products_overflow_is_a_value_error_naming_the_function_and_the_input():
    m, d, z = _ur10()
    v = z.copy()
    v[0] = 1e160
    with pytest.raises(ValueError, match=r"rnea: the result is not finite .*v\[0\] = 1e160"):
        mm.rnea(m, d, z, v, z)


def test_aba_of_a_huge_torque_is_a_value_error_not_a_nan_array():
    m, d, z = _ur10()
    tau = np.full(6, 1e308)
    with pytest.raises(ValueError, match=r"aba: the result is not finite"):
        mm.aba(m, d, z, z, tau)
    # And the Data is usable afterwards.
    assert np.all(np.isfinite(mm.aba(m, d, z, z, z)))


@pytest.mark.parametrize(
    "q, what",
    [
        (np.zeros(6, dtype=complex), "complex"),
        (["0.1", "0", "0", "0", "0", "0"], "strings"),
        ([True, False, False, False, False, False], "booleans"),
        (np.array([None] * 6), "dtype object"),
    ],
)
def test_an_array_input_that_numpy_would_coerce_is_a_type_error(q, what):
    m, d, z = _ur10()
    with pytest.raises(TypeError, match=rf"q: expected real numbers, got .*{what.split()[-1]}"):
        mm.crba(m, d, q)


def test_integer_and_float32_inputs_are_numbers():
    m, d, z = _ur10()
    ref = mm.crba(m, d, z)
    assert np.array_equal(mm.crba(m, d, [0, 0, 0, 0, 0, 0]), ref)
    assert np.array_equal(mm.crba(m, d, np.zeros(6, dtype=np.float32)), ref)


@pytest.mark.parametrize("q", [(True, 0.0, 0.0), (0.1, "0.2", 0.0), (0.1, 0.2j, 0.0)])
def test_a_tuple_of_three_with_a_bool_str_or_complex_is_a_type_error_naming_the_entry(q):
    with pytest.raises(TypeError, match=r"q\[\d\]: expected a real number"):
        mm.PlanarModel().rho_of_q(q)


def test_numpy_scalars_are_real_numbers_in_a_tuple():
    p = mm.PlanarModel()
    assert p.rho_of_q((np.float32(0.5), np.int64(1), 0.0)) == p.rho_of_q((0.5, 1.0, 0.0))


# --- threads: a Controller moves between threads ------------------------------------------

import threading  # noqa: E402


def test_a_controller_steps_and_prints_from_another_thread_like_in_its_own():
    from mm.blocks import Motion, Resolver

    q0 = np.array([0.3, 1.2, 0.0])

    def make():
        return mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), q0=q0)

    p = mm.PlanarModel().ee_position(q0) + [0.01, 0.0, 0.0]
    here = make()
    expected = [here.step(0.01 * k, q0, np.zeros(3), np.zeros(3), p).copy() for k in range(5)]
    there = make()
    got, errors = [], []

    def work():
        try:
            got.extend(there.step(0.01 * k, q0, np.zeros(3), np.zeros(3), p).copy() for k in range(5))
            got.append(repr(there))
        except BaseException as e:  # a PanicException is a BaseException
            errors.append(e)

    t = threading.Thread(target=work)
    t.start()
    t.join(timeout=60)
    assert not errors, errors
    assert all(np.array_equal(a, b) for a, b in zip(got[:5], expected))
    assert "Controller" in got[5]


# --- Scenario.run(keep="summary"): the same summary in memory independent of the duration ---


def test_a_summary_only_run_has_the_summary_of_the_full_run():
    s = mm.load_scenario(FIG, {"duration": 3.0})
    full = s.run().summary
    only = s.run(keep="summary")
    assert only.trajectory == {} and only.columns == []
    for k in ("wall_time_s", "realtime_factor"):
        full.pop(k)
        only.summary.pop(k)
    assert only.summary == full
    assert mm.run(s, keep="summary").summary["steps"] == full["steps"]
    with pytest.raises(ValueError, match=r"keep: expected \"trace\" or \"summary\", got \"all\""):
        s.run(keep="all")


def test_a_summary_only_run_does_not_grow_with_the_duration():
    # 200,000 steps: the full trace would be ~60 MB; the summary-only run stays within a few.
    r = _child(
        f"""
        import resource, mm
        s = mm.load_scenario({FIG!r}, {{"duration": 2000.0}})
        s.run(keep="summary")  # warm-up: code, allocator pools
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        r = s.run(keep="summary")
        grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
        full = s.run()  # the measure sees a trace: the full run's peak is far higher
        grown_full = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
        print(r.summary["steps"], grown, grown_full, len(full.trajectory["t"]))
        """
    )
    assert r.returncode == 0, r.stderr
    steps, grown_kib, grown_full_kib, rows = map(int, r.stdout.split())
    assert steps == 200_000 and rows == steps
    assert grown_kib < 5 * 1024, f"max RSS grew {grown_kib} KiB"
    assert grown_full_kib > 30 * 1024, f"the full run grew only {grown_full_kib} KiB"


# --- pickling and deep copies ----------------------------------------------------------------

import copy  # noqa: E402
import pickle  # noqa: E402


@pytest.mark.parametrize("clone", [lambda x: pickle.loads(pickle.dumps(x)), copy.deepcopy])
def test_a_model_and_its_data_survive_pickling_as_a_pair_with_equal_results(clone):
    m = mm.Model.built_in("ridgeback_ur10")
    d = mm.Data(m, gravity=[0.0, 0.0, -3.7])
    q = np.linspace(-0.4, 0.5, m.nq)
    v = np.linspace(0.3, -0.2, m.nv)
    m2, d2 = clone((m, d))
    assert m2.name == m.name and m2.joint_names == m.joint_names
    assert list(d2.gravity) == [0.0, 0.0, -3.7]
    assert np.array_equal(mm.rnea(m2, d2, q, v, v), mm.rnea(m, d, q, v, v))
    assert np.array_equal(mm.crba(m2, d2, q), mm.crba(m, d, q))


def test_a_model_loaded_from_a_file_pickles_its_text_not_its_path(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(mm.Model.built_in("ur10").__reduce__()[1][0])
    m = mm.Model.from_urdf(str(urdf))
    blob = pickle.dumps(m)
    urdf.unlink()  # the copy does not need the file
    m2 = pickle.loads(blob)
    assert m2.joint_names == m.joint_names and m2.total_mass == m.total_mass


@pytest.mark.parametrize("clone", [lambda x: pickle.loads(pickle.dumps(x)), copy.deepcopy])
def test_a_scenario_with_overrides_survives_pickling_and_runs_the_same(clone):
    s = mm.load_scenario(FIG, {"duration": 1.0, "controller.force_law.k_i": 0.02})
    s2 = clone(s)
    assert s2.text == s.text and s2.path == s.path and s2.name == s.name
    a, b = s.run(keep="summary").summary, s2.run(keep="summary").summary
    for k in ("wall_time_s", "realtime_factor"):
        a.pop(k)
        b.pop(k)
    assert a == b


# --- the garbage collector frees a controller whose Python block references it --------------

import gc  # noqa: E402


def test_a_cycle_through_a_python_block_and_its_controller_is_collected():
    from mm.blocks import Motion, Resolver

    freed = []

    class KeepsItsController:
        """A force law that holds the controller it is plugged into (a cycle)."""

        def __init__(self):
            self.controller = None

        def update(self, dt, f_desired, f_measured):
            return (0.0, 0.0, 0.0)

        def reset(self):
            pass

        def __del__(self):
            freed.append(1)

    q0 = np.array([0.3, 1.2, 0.0])
    gc.collect()
    for _ in range(20):
        law = KeepsItsController()
        c = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), force_law=law, q0=q0)
        law.controller = c
        c.step(0.0, q0, np.zeros(3), np.zeros(3), mm.PlanarModel().ee_position(q0))
        del law, c
    gc.collect()
    assert len(freed) == 20, f"{len(freed)} of 20 cycles freed"


# --- no leak: RSS between iteration 10^3 and 10^4 of each looped case grows < 5 MB ----------

LEAK_CASES = {
    "rnea overflow error": """
        m = mm.Model.built_in("ur10"); d = mm.Data(m); z = np.zeros(6); v = z.copy(); v[0] = 1e160
        def case():
            try:
                mm.rnea(m, d, z, v, z)
            except ValueError:
                pass
    """,
    "nested override error": """
        deep = 1.0
        for _ in range(40):
            deep = [deep]
        def case():
            try:
                mm.load_scenario(FIG, {"trajectory.speed": deep})
            except TypeError:
                pass
    """,
    "coerced array error": """
        m = mm.Model.built_in("ur10"); d = mm.Data(m); q = ["0"] * 6
        def case():
            try:
                mm.crba(m, d, q)
            except TypeError:
                pass
    """,
    "controller step": """
        from mm.blocks import Motion, Resolver
        q0 = np.array([0.3, 1.2, 0.0])
        c = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), q0=q0)
        p = mm.PlanarModel().ee_position(q0); z = np.zeros(3); out = np.empty(3)
        def case():
            c.step(0.0, q0, z, z, p, out=out)
    """,
    "model pickle round trip": """
        import pickle
        blob = pickle.dumps(mm.Model.built_in("planar3"))
        def case():
            pickle.loads(blob)
    """,
}


@pytest.mark.parametrize("name", sorted(LEAK_CASES))
def test_a_looped_case_does_not_leak(name):
    setup = textwrap.indent(textwrap.dedent(LEAK_CASES[name]).strip(), "    ")
    program = "\n".join(
        [
            "import numpy as np, mm, os",
            f"FIG = {FIG!r}",
            "def rss_kib():",
            "    with open('/proc/self/statm') as f:",
            "        return int(f.read().split()[1]) * os.sysconf('SC_PAGE_SIZE') // 1024",
            "def main():",
            setup,
            "    for _ in range(1000):",
            "        case()",
            "    a = rss_kib()",
            "    for _ in range(9000):",
            "        case()",
            "    print(rss_kib() - a)",
            "main()",
        ]
    )
    r = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    grown = int(r.stdout.split()[-1])
    assert grown < 5 * 1024, f"{name}: RSS grew {grown} KiB from iteration 1000 to 10000"


@pytest.mark.parametrize("clone", [lambda x: pickle.loads(pickle.dumps(x)), copy.deepcopy])
def test_split_reference_and_measurement_pickle_with_every_field(clone):
    s = mm.Split(arm_p=[1, 2, 3], arm_v=[4, 5, 6], base_p=[0.1, 0.2, 0.3], rho=[0.5, 0.1, 0.2], rho_band=[0.3, 0.9], best_effort=True, saturated=True)
    s2 = clone(s)
    for k in ("arm_p", "arm_v", "arm_a", "base_p", "base_v", "base_a", "rho", "rho_limits", "rho_band"):
        assert np.array_equal(getattr(s2, k), getattr(s, k)), k
    assert (s2.best_effort, s2.saturated) == (True, True)
    for r in (mm.Reference([1, 2, 3], [0.1, 0, 0]), mm.Reference([1, 2, 3], base_p=[0.5, 0.0, 0.1])):
        r2 = clone(r)
        assert r2.kind == r.kind and np.array_equal(r2.p, r.p) and np.array_equal(r2.v, r.v)
        assert (r2.base_p is None) == (r.base_p is None)
    m = mm.Measurement(np.arange(3.0), np.ones(3), [0.1, 0.2, 0.3], [1.0, 2.0, 3.0])
    m2 = clone(m)
    for k in ("q", "v", "base_pose", "force"):
        assert np.array_equal(getattr(m2, k), getattr(m, k)), k


@pytest.mark.parametrize("clone", [lambda x: pickle.loads(pickle.dumps(x)), copy.deepcopy])
def test_the_thesis_models_pickle_with_their_parameters(clone):
    p = mm.PlanarModel(l1=3.0, l2=2.5, d=0.4, h=0.3, rho_min=0.5, delta=1.0, margin=0.02, gravity=3.7)
    p2 = clone(p)
    assert (p2.lengths, p2.offset, p2.rho_limits) == (p.lengths, p.offset, p.rho_limits)
    q = np.array([0.3, 1.1, 0.2])
    assert np.array_equal(p2.ee_position(q), p.ee_position(q))
    assert np.array_equal(p2.gravity(q), p.gravity(q))
    s = mm.SpatialModel(rho_min=0.4, delta=0.25, gravity=5.0)
    s2 = clone(s)
    q6 = np.array([0.1, -0.4, 0.9, 0.2, -0.1, 0.3])
    assert np.array_equal(s2.ee_position(q6), s.ee_position(q6))
    assert np.array_equal(s2.gravity(q6), s.gravity(q6))
    assert s2.scenario.text == s.scenario.text


def test_a_controller_pickles_its_configuration_as_a_fresh_controller():
    from mm.blocks import Motion, Resolver

    q0 = np.array([0.3, 1.2, 0.0])
    c = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), q0=q0)
    p = mm.PlanarModel().ee_position(q0) + [0.01, 0.0, 0.0]
    first = c.step(0.0, q0, np.zeros(3), np.zeros(3), p).copy()
    c.step(0.01, q0, np.zeros(3), np.zeros(3), p)
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.scenario.text == c.scenario.text
    assert np.array_equal(c2.step(0.0, q0, np.zeros(3), np.zeros(3), p), first)  # fresh state

    class Law:
        def update(self, dt, f_desired, f_measured):
            return (0.0, 0.0, 0.0)

        def reset(self):
            pass

    with_python = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), force_law=Law(), q0=q0)
    with pytest.raises(TypeError, match="Python blocks cannot be pickled"):
        pickle.dumps(with_python)


def test_a_thesis_model_with_its_own_gravity_scales_the_gravity_vector():
    # `gravity=` alone used to fail with "plant: missing field `kind`" (a table the user never wrote).
    q = np.array([0.3, 1.1, 0.2])
    g = mm.PlanarModel(gravity=3.7).gravity(q)
    np.testing.assert_allclose(g, mm.PlanarModel().gravity(q) * 3.7 / 9.81, rtol=1e-12, atol=1e-12)
