"""The thesis models, the blocks by keyword arguments, the stepped controller and blocks
written in Python, against the Rust results (`mm-sim inspect`, `check`, `sweep`, runs)."""

import csv
import inspect as pyinspect
import re
import typing

import numpy as np
import pytest

import mm
from conftest import SCENARIOS, short_scenario
from mm.blocks import Composer, ForceLaw, Motion, Observer, Plant, Resolver
from mm.python_blocks import PiDecay, PiDecayNumPy, PlanarAnalytic

RNG = np.random.default_rng(2026)


# ---------------------------------------------------------------------------------------
# Thesis models against `mm-sim inspect` (closed-form kinematics; planar dynamics in closed
# form against the tree, spatial dynamics the same tree).


@pytest.mark.parametrize("name, cls, dyn_rtol", [("planar3", mm.PlanarModel, 1e-12), ("spatial6", mm.SpatialModel, 1e-15)])
def test_thesis_models_equal_mm_sim_inspect(name, cls, dyn_rtol, inspect):
    m = cls()
    for _ in range(3):
        q = RNG.uniform(-1.5, 1.5, m.nq)
        v = RNG.uniform(-1.0, 1.0, m.nv)
        ref = inspect(name, q=q, v=v)
        p, r = m.ee_pose(q)
        np.testing.assert_allclose(p, ref["p_WE"], rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(r, ref["R_WE"], rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(m.ee_position(q), ref["p_WE"], rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(m.ee_jacobian(q), ref["J_WE"], rtol=1e-15, atol=1e-15)
        np.testing.assert_allclose(m.ee_jdot_v(q, v), ref["dJ_v"], rtol=1e-14, atol=1e-15)
        scale = max(np.abs(ref["M"]).max(), 1.0)
        np.testing.assert_allclose(m.mass_matrix(q), ref["M"], rtol=dyn_rtol, atol=dyn_rtol * scale)
        np.testing.assert_allclose(m.coriolis(q, v), ref["C"], rtol=dyn_rtol, atol=dyn_rtol * scale)
        np.testing.assert_allclose(m.gravity(q), ref["G"], rtol=dyn_rtol, atol=dyn_rtol * scale)
        np.testing.assert_allclose(m.nonlinear_effects(q, v), np.add(ref["C"], ref["G"]), rtol=dyn_rtol, atol=dyn_rtol * scale)


def test_planar_rho_map_follows_eq_3_4_to_3_6_and_4_6():
    m = mm.PlanarModel(l1=3.0, l2=2.5, d=0.4, h=0.3, rho_min=0.5, delta=1.0, margin=0.02)
    l1, l2 = m.lengths
    d, h = m.offset
    assert m.rho_limits == (0.5, 0.02, 1.0)
    for y in (0.5, 1.0, 2.0):
        lo, hi = m.rho_bounds(y)
        # Eq. 3.6: the outer bound is the workspace circle of radius l1 + l2 − margin.
        assert hi == pytest.approx(np.sqrt((l1 + l2 - 0.02) ** 2 - (y - h) ** 2), rel=1e-15)
        assert lo >= 0.5
        # Eq. 4.6: ρ_opt on the circle of radius d_opt, the band ±Δ around it inside the bounds.
        opt = m.rho_opt(y)
        assert opt == pytest.approx(np.sqrt(m.d_opt**2 - (y - h) ** 2), rel=1e-15)
        b_lo, b_hi = m.manipulability_band(y)
        assert lo <= b_lo <= b_hi <= hi
        assert b_lo == pytest.approx(max(opt - 1.0, lo)) and b_hi == pytest.approx(min(opt + 1.0, hi))
        (v0, d1, _), _ = m.rho_bounds_jet(y)
        assert v0 == lo
        # Eq. 3.4/3.5: the configuration of a reach ρ puts the EE at p with that ρ.
        for rho in (b_lo, 0.5 * (b_lo + b_hi), b_hi):
            q = m.q_of_rho((4.0, y), rho)
            (x_we, y_we), rho_q = m.rho_of_q(q)
            assert (x_we, y_we) == pytest.approx((4.0, y), abs=1e-12)
            assert rho_q == pytest.approx(rho, abs=1e-12)
            assert m.base_of_rho(4.0, rho) == pytest.approx(q[2], abs=1e-15)
            assert m.rho_of_ee(4.0, q[2]) == pytest.approx(rho, abs=1e-12)
            assert m.arm_target((4.0, y), rho) == pytest.approx((rho, y - h))
            assert q[1] <= 0.0 and m.q_of_rho((4.0, y), rho, elbow="down")[1] >= 0.0
    assert m.manipulability(-np.pi / 2) == pytest.approx(l1 * l2)
    assert m.arm_fk(0.0, 0.0) == pytest.approx((l1 + l2, 0.0))
    with pytest.raises(ValueError, match="target unreachable"):
        m.rho_bounds(10.0)
    with pytest.raises(ValueError, match="elbow"):
        m.q_of_rho((4.0, 1.0), 2.0, elbow="sideways")


def test_spatial_rho_maps_follow_eq_3_16_to_3_19():
    m = mm.SpatialModel()
    for _ in range(5):
        p = np.array([RNG.uniform(0, 2), RNG.uniform(-1, 1), RNG.uniform(0.6, 1.2)])
        lo, hi = m.manipulability_band(p[2])
        rho1, rho2, theta = RNG.uniform(lo, hi), RNG.uniform(-1, 1), RNG.uniform(-np.pi, np.pi)
        q = m.q_of_rho(p, rho1, rho2, theta)
        p_q, rho = m.rho_of_q(q)
        np.testing.assert_allclose(p_q, p, atol=1e-12)
        np.testing.assert_allclose(rho[:2], [rho1, rho2], atol=1e-12)
        assert rho[2] == pytest.approx(np.arctan2(np.sin(rho2 + theta), np.cos(rho2 + theta)), abs=1e-12)
        np.testing.assert_allclose(m.base_of_rho(p, rho1, rho2, theta), q[3:], atol=1e-12)
        # The arm base is ρ1 away from the EE horizontally (Eq. 3.19).
        a = m.arm_base(*q[3:])
        assert np.hypot(p[0] - a[0], p[1] - a[1]) == pytest.approx(rho1, abs=1e-12)
        np.testing.assert_allclose(m.rho_of_ee(p, q[3:]), rho, atol=1e-12)
        assert m.arm_target(p, rho1, rho2) == pytest.approx([rho1 * np.cos(rho2), rho1 * np.sin(rho2), p[2]])
        r_lo, r_hi = m.rho_bounds(p[2])
        assert r_lo <= lo <= hi <= r_hi
    with pytest.raises(ValueError, match="rigid-body dynamics only with the default geometry"):
        mm.SpatialModel(l2=0.7).mass_matrix(np.zeros(6))


def _cli_error(mm_sim, path):
    r = mm_sim("check", path, check=False)
    assert r.returncode == 2, r.stdout
    return r.stderr.strip().removeprefix("mm-sim: ")


def _sweep_error(mm_sim, path, vary, tmp_path):
    out = tmp_path / "sweep_err"
    mm_sim("sweep", path, "--vary", vary, "--out", out, check=False)
    with open(out / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    return rows[0]["error"]


def _location_to_key(cli_message, key):
    """`FILE:LINE:COL: message` → `FILE: key: message` (how an override's error reads)."""
    return re.sub(r"^(.*?):\d+:\d+: ", lambda m: f"{m.group(1)}: {key}: ", cli_message)


def test_model_keyword_errors_are_the_cli_messages(tmp_path, mm_sim):
    base = short_scenario(tmp_path)
    # A value out of range: the message of `mm-sim check` on the file with that table.
    bad = tmp_path / "bad_l1.toml"
    bad.write_text(base.read_text() + "\n[planar]\nl1 = -1.0\n")
    with pytest.raises(mm.ScenarioError) as e:
        mm.PlanarModel(l1=-1.0, path=str(bad))
    assert str(e.value) == _cli_error(mm_sim, bad)
    # An unknown key: the message of `mm-sim sweep --vary` for that override, and that of
    # `mm-sim check` with the location written as the key.
    typo = tmp_path / "typo.toml"
    typo.write_text(base.read_text() + "\n[planar]\nl11 = 3.0\n")
    with pytest.raises(mm.ScenarioError) as e:
        mm.PlanarModel(l11=3.0, path=str(base))
    assert str(e.value) == _sweep_error(mm_sim, base, "planar.l11=3.0", tmp_path)
    assert str(e.value) == _location_to_key(_cli_error(mm_sim, typo), "planar.l11").replace(str(typo), str(base))
    # A block's own check (ρ limits that close the workspace): `mm-sim check`'s message.
    rho = tmp_path / "rho.toml"
    rho.write_text(base.read_text().replace("rho_min = 1.0", "rho_min = 7.0"))
    with pytest.raises(mm.ScenarioError) as e:
        mm.PlanarModel(rho_min=7.0, path=str(rho))
    assert str(e.value) == _cli_error(mm_sim, rho)


# ---------------------------------------------------------------------------------------
# Block specs: the stubs list exactly what the parser accepts; errors are the CLI's.


def _overload_kinds(cls):
    """{kind: [keyword names]} of the typed overloads of `cls.__init__`."""
    out = {}
    sigs = [pyinspect.signature(f) for f in typing.get_overloads(cls.__init__)] or [pyinspect.signature(cls.__init__)]
    for sig in sigs:
        kinds = re.findall(r"[\"']([a-z_]+)[\"']", str(sig.parameters["kind"].annotation))
        names = [n for n in sig.parameters if n not in ("self", "kind")]
        for k in kinds:
            out[k] = sorted(names)
    return out


@pytest.mark.parametrize("block, cls", [("resolver", Resolver), ("observer", Observer), ("force_law", ForceLaw), ("composer", Composer), ("motion", Motion), ("plant", Plant)])
def test_typed_block_signatures_list_exactly_the_parsers_kinds_and_keys(block, cls):
    typed = _overload_kinds(cls)
    assert sorted(typed) == sorted(mm.blocks.kinds(block))
    for kind, names in typed.items():
        assert names == sorted(mm.blocks.fields(block, kind)), kind


def test_specs_are_their_tables():
    law = ForceLaw("hybrid", selection=[False, True, False], inner=ForceLaw("pi_decay", k_p=0.0, k_i=0.01, limit=None))
    assert law.table == {"kind": "hybrid", "selection": [False, True, False], "inner": {"kind": "pi_decay", "k_p": 0.0, "k_i": 0.01}}
    assert law == ForceLaw("hybrid", selection=[False, True, False], inner={"kind": "pi_decay", "k_p": 0.0, "k_i": 0.01})
    assert repr(Composer("parallel")) == "Composer('parallel')"
    with pytest.raises(TypeError, match="kind must be a str"):
        ForceLaw(3)  # type: ignore[call-overload]


FIG514_BLOCKS = dict(
    resolver=Resolver("analytic", band=True, rho_min=1.0, delta=1.5),
    observer=Observer("threshold", f_desired=[0.0, 10.0, 0.0], threshold=0.0),
    force_law=ForceLaw("pi_decay", k_p=0.0, k_i=0.01, k_d=0.01),
    composer=Composer("parallel"),
    motion=Motion("inverse_dynamics", k_p=1200.0, k_d=70.0),
)
Q0 = [0.988828903669, -1.570796326795, 1.152320142584]


def test_block_keyword_errors_are_the_cli_messages(tmp_path, mm_sim):
    base = short_scenario(tmp_path)
    text = base.read_text()
    # A value the force law rejects: exactly `mm-sim check`'s message for that file.
    bad = tmp_path / "bad_ki.toml"
    bad.write_text(text.replace("k_i = 0.01", "k_i = -1.0"))
    blocks = dict(FIG514_BLOCKS, force_law=ForceLaw("pi_decay", k_p=0.0, k_i=-1.0, k_d=0.01))
    with pytest.raises(mm.ScenarioError) as e:
        mm.Controller("planar3", **blocks, control_dt=0.01, q0=Q0, path=str(bad))
    assert str(e.value) == _cli_error(mm_sim, bad)
    # The same through a scenario with the block replaced.
    with pytest.raises(mm.ScenarioError) as e2:
        mm.Controller.from_scenario(mm.load_scenario(base), force_law=blocks["force_law"])
    assert str(e2.value) == str(e.value).replace(str(bad), str(base))
    # An unknown key: `mm-sim sweep --vary`'s message for that override; `mm-sim check`'s
    # message with the location written as the key.
    with pytest.raises(mm.ScenarioError) as e:
        mm.Controller("planar3", **dict(FIG514_BLOCKS, force_law=ForceLaw("pi_decay", k_p=0.0, k_ii=0.01)), q0=Q0, path=str(base))  # type: ignore[call-overload]
    assert str(e.value) == _sweep_error(mm_sim, base, "controller.force_law.k_ii=0.01", tmp_path)
    typo = tmp_path / "typo.toml"
    typo.write_text(text.replace("k_i = 0.01", "k_ii = 0.01"))
    assert str(e.value) == _location_to_key(_cli_error(mm_sim, typo), "controller.force_law.k_ii").replace(str(typo), str(base))
    # An unknown kind.
    with pytest.raises(mm.ScenarioError, match=r"controller\.observer\.kind: unknown kind `threshhold`, expected one of .*; did you mean `threshold`\?"):
        mm.Controller("planar3", resolver=Resolver("analytic"), observer=Observer("threshhold"), motion=Motion("inverse_dynamics"))  # type: ignore[call-overload]
    # Model-dependent checks happen when the blocks are built, as in a run.
    with pytest.raises(mm.ScenarioError, match="the planar model has no heading"):
        mm.Controller("planar3", resolver=Resolver("analytic", heading=0.5), motion=Motion("inverse_dynamics"))
    with pytest.raises(TypeError, match="observer: expected an mm.blocks spec"):
        mm.Controller("planar3", resolver=Resolver("analytic"), observer=object(), motion=Motion("inverse_dynamics"))
    with pytest.raises(ValueError, match="q0: needed"):
        mm.Controller("urdf", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"))


# ---------------------------------------------------------------------------------------
# The stepped controller.


def _contact_states(n, seed=7):
    """States near the Fig. 5.14 start with forces that switch the observer's contact."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        q = np.array(Q0) + rng.uniform(-0.05, 0.05, 3)
        v = rng.uniform(-0.2, 0.2, 3)
        f = np.array([0.0, rng.uniform(-2.0, 14.0), 0.0])
        p = np.array([6.0 + 0.01 * k, 1.0 + rng.uniform(-0.1, 0.1), 0.0])
        out.append((0.01 * k, q, v, f, p, rng.uniform(-0.1, 0.1, 3) * [1, 1, 0], rng.uniform(-0.1, 0.1, 3) * [1, 1, 0]))
    return out


def _step_all(ctrl, states):
    cmds, pfs = [], []
    for t, q, v, f, p, vr, ar in states:
        cmds.append(ctrl.step(t, q, v, f, p, vr, ar))
        pfs.append(ctrl.p_f)
    return np.array(cmds), np.array(pfs)


def test_controller_from_keywords_is_the_controller_of_the_equivalent_scenario(tmp_path):
    states = _contact_states(200)
    kw = mm.Controller("planar3", **FIG514_BLOCKS, control_dt=0.01, q0=Q0)
    sc = mm.Controller.from_scenario(mm.load_scenario(short_scenario(tmp_path)))
    a, pa = _step_all(kw, states)
    b, pb = _step_all(sc, states)
    assert np.array_equal(a, b) and np.array_equal(pa, pb)
    assert np.abs(pa[:, 1]).max() > 1e-4, "the force law acted"
    assert kw.command_kind == "torque" and (kw.nq, kw.nv) == (3, 3) and kw.control_dt == 0.01
    assert "[controller.force_law]" in kw.scenario.text and 'kind = "pi_decay"' in kw.scenario.text
    # reset(): the next steps repeat the first ones.
    kw.reset()
    again, _ = _step_all(kw, states[:20])
    assert np.array_equal(again, a[:20])


def test_at_rest_on_its_reference_the_inverse_dynamics_controller_commands_gravity():
    # Eq. 4.8 with zero task error, zero velocity and no contact force: τ = G(q).
    m = mm.PlanarModel()
    ctrl = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), q0=Q0)
    p = m.ee_position(Q0)
    out = np.empty(3)
    tau = ctrl.step(0.0, Q0, np.zeros(3), np.zeros(3), p, out=out)
    assert tau is out
    np.testing.assert_allclose(tau, m.gravity(Q0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(ctrl.command_tau, tau)
    s = ctrl.split
    np.testing.assert_allclose(s.base_p, [Q0[2], 0.0, 0.0], atol=1e-12)
    assert s.rho_band[0] <= s.rho[0] <= s.rho_band[1]
    assert ctrl.in_contact == [False, False, False]


def test_separate_references_pass_the_bypass_unchanged():
    ctrl = mm.Controller("planar3", resolver=Resolver("bypass"), motion=Motion("inverse_dynamics"), q0=Q0)
    arm, base = np.array([4.0, 1.0, 0.0]), np.array([1.2, 0.0, 0.0])
    ctrl.step(0.0, Q0, np.zeros(3), np.zeros(3), arm, base_p=base, base_v=[0.1, 0.0, 0.0])
    s = ctrl.split_resolved
    np.testing.assert_array_equal(s.arm_p, arm)
    np.testing.assert_array_equal(s.base_p, base)
    np.testing.assert_array_equal(s.base_v, [0.1, 0.0, 0.0])
    assert ctrl.reference.kind == "separate"
    np.testing.assert_array_equal(ctrl.reference.base_p, base)


def test_inverse_kinematics_controller_commands_set_points_on_the_servo_plant():
    ctrl = mm.Controller("spatial6", resolver=Resolver("analytic"), motion=Motion("inverse_kinematics", gain=10.0))
    assert ctrl.command_kind == "position"
    m = mm.SpatialModel()
    q = np.array([0.0, -0.5, 1.0, 0.0, 0.0, 0.0])
    p = m.ee_position(q) + [0.01, 0.0, 0.0]
    u = ctrl.step(0.0, q, np.zeros(6), np.zeros(3), p)
    np.testing.assert_array_equal(u, ctrl.command_v)
    # Closed-loop IK: the commanded velocity moves the EE toward the reference.
    assert (m.ee_jacobian(q)[:3] @ u) @ [1.0, 0.0, 0.0] > 0.0


def test_step_rejects_wrong_shapes_and_nan_with_the_rust_messages():
    ctrl = mm.Controller("planar3", resolver=Resolver("analytic"), motion=Motion("inverse_dynamics"), q0=Q0)
    with pytest.raises(ValueError, match="q: expected length 3, got 4"):
        ctrl.step(0.0, np.zeros(4), np.zeros(3), np.zeros(3), [6.0, 1.0, 0.0])
    with pytest.raises(ValueError, match=r"f\[1\] is not finite"):
        ctrl.step(0.0, Q0, np.zeros(3), [0.0, np.nan, 0.0], [6.0, 1.0, 0.0])
    with pytest.raises(ValueError, match=r"v\[2\] is not finite"):
        ctrl.step(0.0, Q0, [0.0, 0.0, np.inf], np.zeros(3), [6.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="p: expected length 3, got 2"):
        ctrl.step(0.0, Q0, np.zeros(3), np.zeros(3), [6.0, 1.0])
    with pytest.raises(ValueError, match="target unreachable"):
        ctrl.step(0.0, Q0, np.zeros(3), np.zeros(3), [6.0, 9.0, 0.0])


# ---------------------------------------------------------------------------------------
# Blocks written in Python (mm.python_blocks).


def _assert_same_run(a, b, tol):
    assert a.columns == b.columns
    for c in a.columns:
        np.testing.assert_allclose(a.trajectory[c], b.trajectory[c], rtol=tol, atol=tol, err_msg=c)
    timing = {"wall_time_s", "realtime_factor"}
    assert {k: v for k, v in a.summary.items() if k not in timing}.keys() == {k for k in b.summary if k not in timing}


@pytest.mark.parametrize("law", [PiDecay, PiDecayNumPy])
def test_a_python_pi_decay_law_reproduces_the_rust_laws_run_to_1e_12(tmp_path, law):
    sc = mm.load_scenario(short_scenario(tmp_path, duration=8.0))
    rust = mm.run(sc)
    python = mm.run(sc, force_law=law(0.0, 0.01, 0.01))
    _assert_same_run(python, rust, 1e-12)
    assert rust.trajectory["f_true_y"].max() > 5.0, "the run presses on the wall"
    assert np.abs(python.trajectory["p_f_y"]).max() > 1e-3


def test_a_python_force_law_in_the_loop_changes_the_run_as_its_offset_says(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path))

    class Constant:
        calls = 0

        def reset(self):
            pass

        def update(self, dt, f_desired, f_measured):
            Constant.calls += 1
            assert dt == 0.01 and f_desired.shape == (3,) and f_measured.dtype == np.float64
            return np.array([0.0, -0.05, 0.0])

    free = mm.run(sc, force_law=ForceLaw("none"))
    res = sc.run(force_law=Constant())
    assert Constant.calls == 300
    assert np.all(res.trajectory["p_f_y"] == -0.05)
    # The reference goes into the wall (k_s = 1000 N/m); held 5 cm back, the EE presses
    # k_s · 5 cm = 50 N less than without a force law (quasi-static, up to tracking errors).
    drop = free.trajectory["f_true_y"].max() - res.trajectory["f_true_y"].max()
    assert drop == pytest.approx(50.0, rel=0.05)


def test_a_python_resolver_reproduces_the_rust_resolvers_run_to_1e_12(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path, duration=30.0))
    rust = mm.run(sc)
    python = mm.run(sc, resolver=PlanarAnalytic(mm.PlanarModel(rho_min=1.0, delta=1.5)))
    _assert_same_run(python, rust, 1e-12)
    assert np.ptp(rust.trajectory["base_x"]) > 0.05, "the base moved"


def test_python_blocks_in_the_stepped_controller_equal_the_rust_blocks():
    states = _contact_states(300)
    rust = mm.Controller("planar3", **FIG514_BLOCKS, q0=Q0)
    blocks = dict(FIG514_BLOCKS, force_law=PiDecay(0.0, 0.01, 0.01), resolver=PlanarAnalytic(mm.PlanarModel()))
    python = mm.Controller("planar3", **blocks, q0=Q0)
    a, pa = _step_all(rust, states)
    b, pb = _step_all(python, states)
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pb, pa, rtol=1e-12, atol=1e-15)


class Boom:
    def __init__(self, at, where="update"):
        self.at, self.where, self.n = at, where, 0

    def reset(self):
        if self.where == "reset":
            raise KeyError("reset failed")
        self.n = 0

    def update(self, dt, f_desired, f_measured):
        self.n += 1
        if self.n == self.at:
            raise RuntimeError(f"boom at call {self.n}")
        return (0.0, 0.0, 0.0)


def test_an_exception_in_a_python_block_is_raised_with_its_message(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path))
    with pytest.raises(RuntimeError, match="boom at call 150") as e:
        mm.run(sc, force_law=Boom(150))
    assert any("run at t = 1.490 s" in n for n in e.value.__notes__), e.value.__notes__
    with pytest.raises(KeyError, match="reset failed"):
        mm.run(sc, force_law=Boom(0, where="reset"))
    ctrl = mm.Controller("planar3", **dict(FIG514_BLOCKS, force_law=Boom(2)), q0=Q0)
    t, q, v, f, p, vr, ar = _contact_states(1)[0]
    ctrl.step(t, q, v, f, p, vr, ar)
    with pytest.raises(RuntimeError, match="boom at call 2"):
        ctrl.step(t, q, v, f, p, vr, ar)
    ctrl.step(t, q, v, f, p, vr, ar)  # the exception is not kept: the next step runs
    with pytest.raises(KeyError, match="reset failed"):
        mm.Controller("planar3", **dict(FIG514_BLOCKS, force_law=Boom(0, where="reset")), q0=Q0).reset()


def test_wrong_returns_and_missing_methods_of_python_blocks_name_the_method(tmp_path):
    class NaNLaw:
        def reset(self):
            pass

        def update(self, dt, f_desired, f_measured):
            return [0.0, float("nan"), 0.0]

    class ShortLaw(NaNLaw):
        def update(self, dt, f_desired, f_measured):
            return [0.0, 0.0]

    class NotASplit:
        def reset(self):
            pass

        def resolve(self, t, dt, reference, measurement):
            return {"arm_p": [0, 0, 0]}

    class NoReset:
        def update(self, dt, f_desired, f_measured):
            return [0.0, 0.0, 0.0]

    sc = mm.load_scenario(short_scenario(tmp_path))
    with pytest.raises(ValueError, match=r"force_law.update: the returned p_f\[1\] is not finite"):
        mm.run(sc, force_law=NaNLaw())
    with pytest.raises(ValueError, match="force_law.update: the returned p_f: expected length 3, got 2"):
        mm.run(sc, force_law=ShortLaw())
    with pytest.raises(TypeError, match="resolver.resolve must return an mm.Split, got dict"):
        mm.run(sc, resolver=NotASplit())
    with pytest.raises(TypeError, match="needs the methods update.*NoReset has no callable `reset`"):
        mm.run(sc, force_law=NoReset())
    assert isinstance(PiDecay(0, 0, 0), mm.blocks.UserForceLaw)
    assert isinstance(PlanarAnalytic(mm.PlanarModel()), mm.blocks.UserResolver)


def test_signal_types_validate_their_fields():
    s = mm.Split(arm_p=[1.0, 2.0, 0.0], base_p=(0.5, 0.0, 0.0), rho=np.array([1.0, 0.0, 0.0]), rho_band=(0.5, 1.5), best_effort=True)
    assert s.arm_p.tolist() == [1.0, 2.0, 0.0] and s.best_effort and not s.saturated
    assert s == mm.Split(arm_p=[1.0, 2.0, 0.0], base_p=(0.5, 0.0, 0.0), rho=[1.0, 0.0, 0.0], rho_band=[0.5, 1.5], best_effort=True)
    with pytest.raises(ValueError, match=r"base_v\[0\] is not finite"):
        mm.Split(base_v=[np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="rho_band: expected length 2, got 3"):
        mm.Split(rho_band=[0.0, 1.0, 2.0])
    r = mm.Reference([1.0, 2.0, 3.0], base_p=[0.0, 0.0, 0.1])
    assert r.kind == "separate" and r.base_v.tolist() == [0.0, 0.0, 0.0]
    assert mm.Reference([1.0, 2.0, 3.0]).base_p is None
    with pytest.raises(ValueError, match="given without base_p"):
        mm.Reference([1.0, 2.0, 3.0], base_v=[1.0, 0.0, 0.0])
    m = mm.Measurement([0.1, 0.2], [0.0, 0.0], force=[0.0, 1.0, 0.0])
    assert m.q.tolist() == [0.1, 0.2] and m.force.tolist() == [0.0, 1.0, 0.0]
    with pytest.raises(ValueError, match=r"q\[0\] is not finite"):
        mm.Measurement([np.nan], [0.0])


def test_scenario_blocks_can_be_replaced_by_specs(tmp_path):
    sc = mm.load_scenario(short_scenario(tmp_path))
    a = mm.run(sc, force_law=ForceLaw("pi_decay", k_p=0.0, k_i=0.02, k_d=0.01))
    b = mm.load_scenario(short_scenario(tmp_path), {"controller.force_law.k_i": 0.02}).run()
    for c in a.columns:
        assert np.array_equal(a.trajectory[c], b.trajectory[c]), c
    assert SCENARIOS.is_dir()


def test_the_readme_controller_snippet_runs_and_commands_gravity_at_rest():
    text = (SCENARIOS.parent / "crates" / "mm-py" / "README.md").read_text()
    section = text[text.index("## The thesis models and the controller pipeline") :]
    start = section.index("```python\n") + len("```python\n")
    env: dict = {}
    exec(compile(section[start : section.index("```", start)], "crates/mm-py/README.md", "exec"), env)
    np.testing.assert_allclose(env["p_we"], [6.0, 1.0, 0.0], atol=1e-9)
    assert env["band"][0] <= 6.0 - env["q"][2] <= env["band"][1]
    np.testing.assert_allclose(env["tau"], env["planar"].gravity(env["q"]), rtol=1e-12, atol=1e-9)
