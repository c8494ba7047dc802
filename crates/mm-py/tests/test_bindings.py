"""Every binding against the Rust results of `mm-sim inspect` (same JSON), plus the laws
that tie the algorithms together, and the error contract (ValueError with the Rust message)."""

import numpy as np
import pytest

import mm

Q = [0.1, -1.0, 1.2, 0.3, -0.4, 0.5]
V = [0.2, -0.1, 0.3, 0.0, 0.5, -0.2]
A = [1.0, -2.0, 0.5, 0.1, 0.0, 3.0]
TAU = [5.0, -80.0, -30.0, 1.0, 0.5, -0.2]

STATES = {
    "ur10": (Q, V, A, TAU),
    "ridgeback_ur10": ([0.3, -0.2, 0.7] + Q, [0.1, 0.2, -0.3] + V, [0.5, -0.5, 1.0] + A, [10.0, -5.0, 1.0] + TAU),
}


def close(a, b, rel=1e-15):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(1.0, float(np.max(np.abs(b))))
    err = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert err <= rel * scale, f"max error {err:e} > {rel:e} * {scale}"


@pytest.mark.parametrize("name", sorted(STATES))
def test_every_binding_equals_mm_sim_inspect(name, inspect):
    q, v, a, tau = STATES[name]
    ref = inspect(name, q=q, v=v, a=a, tau=tau)
    model = mm.Model.built_in(name)
    data = mm.Data(model)
    assert model.joint_names == ref["joints"]
    ee = ref["ee"]
    q, v, a, tau = map(np.array, (q, v, a, tau))
    p, R = mm.fk(model, data, q, ee)
    close(p, ref["p_WE"])
    close(R, ref["R_WE"])
    close(mm.frame_jacobian(model, data, q, ee), ref["J_WE"])
    close(mm.frame_jdot_v(model, data, q, v, ee), ref["dJ_v"])
    close(mm.crba(model, data, q), ref["M"])
    close(mm.coriolis_vector(model, data, q, v), ref["C"])
    close(mm.gravity(model, data, q), ref["G"])
    close(mm.rnea(model, data, q, v, a), ref["tau"])
    close(mm.aba(model, data, q, v, tau), ref["qdd"], rel=1e-12)


def test_rnea_on_ur10_equals_inspect_to_1e_15_relative(inspect):
    ref = np.array(inspect("ur10", q=Q, v=V, a=A)["tau"])
    model = mm.Model.built_in("ur10")
    tau = mm.rnea(model, mm.Data(model), np.array(Q), np.array(V), np.array(A))
    assert np.all(np.abs(tau - ref) <= 1e-15 * np.abs(ref))


def test_coriolis_matrix_times_v_is_the_coriolis_vector_and_nle_adds_gravity():
    m = mm.Model.built_in("ridgeback_ur10")
    d = mm.Data(m)
    q, v = np.array(STATES["ridgeback_ur10"][0]), np.array(STATES["ridgeback_ur10"][1])
    C = mm.coriolis_matrix(m, d, q, v)
    close(C @ v, mm.coriolis_vector(m, d, q, v), rel=1e-12)
    close(mm.nonlinear_effects(m, d, q, v), mm.coriolis_vector(m, d, q, v) + mm.gravity(m, d, q), rel=1e-12)


def test_aba_inverts_rnea_and_rnea_is_affine_in_a_with_slope_m():
    m = mm.Model.built_in("ur10")
    d = mm.Data(m)
    q, v, a = map(np.array, (Q, V, A))
    tau = mm.rnea(m, d, q, v, a)
    close(mm.aba(m, d, q, v, tau), a, rel=1e-10)
    close(tau - mm.nonlinear_effects(m, d, q, v), mm.crba(m, d, q) @ a, rel=1e-12)


def test_jacobian_equals_finite_differences_of_fk():
    m = mm.Model.built_in("ridgeback_ur10")
    d = mm.Data(m)
    q = np.array(STATES["ridgeback_ur10"][0])
    J = mm.frame_jacobian(m, d, q, "tool0")
    h = 1e-6
    for k in range(m.nv):
        dq = np.zeros(m.nv)
        dq[k] = h
        p1, _ = mm.fk(m, d, q + dq, "tool0")
        p0, _ = mm.fk(m, d, q - dq, "tool0")
        np.testing.assert_allclose((p1 - p0) / (2 * h), J[:3, k], atol=1e-8)


def test_out_arrays_are_written_in_place_in_c_or_f_order():
    m = mm.Model.built_in("ur10")
    d = mm.Data(m)
    q = np.asfortranarray(np.array(Q))
    out = np.empty(6)
    assert mm.rnea(m, d, q, V, A, out=out) is out
    close(out, mm.rnea(m, d, Q, V, A))
    M_f = np.empty((6, 6), order="F")
    assert mm.crba(m, d, q, out=M_f) is M_f
    close(M_f, mm.crba(m, d, q))
    J = np.empty((6, 6), order="F")
    mm.frame_jacobian(m, d, q, m.default_ee, out=J)
    close(J, mm.frame_jacobian(m, d, q, "tool0"))
    p, R = np.empty(3), np.empty((3, 3))
    assert all(x is y for x, y in zip(mm.fk(m, d, q, "tool0", out=(p, R)), (p, R)))
    # A strided (non-contiguous) input gives the same numbers.
    q2 = np.zeros(12)
    q2[::2] = Q
    close(mm.rnea(m, d, q2[::2], V, A), out)


def test_wrong_shapes_nan_and_bad_out_raise_value_error_with_the_rust_message():
    m = mm.Model.built_in("ur10")
    d = mm.Data(m)
    with pytest.raises(ValueError, match=r"^q: expected length 6, got 5$"):
        mm.rnea(m, d, Q[:5], V, A)
    with pytest.raises(ValueError, match=r"^v\[2\] is not finite$"):
        mm.rnea(m, d, Q, [0, 0, np.nan, 0, 0, 0], A)
    with pytest.raises(ValueError, match=r"expected a 1-D array, got shape \(2, 3\)"):
        mm.gravity(m, d, np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"out: expected shape \(6, 6\), got \(6, 5\)"):
        mm.crba(m, d, Q, out=np.empty((6, 5)))
    with pytest.raises(ValueError, match="out: expected a 1-D float64"):
        mm.rnea(m, d, Q, V, A, out=np.empty(6, dtype=np.float32))
    with pytest.raises(ValueError, match="another model"):
        mm.rnea(mm.Model.built_in("ur10"), d, Q, V, A)
    with pytest.raises(ValueError, match="tool9"):
        mm.fk(m, d, Q, "tool9")
    with pytest.raises(ValueError, match="unknown built-in model `ur11`"):
        mm.Model.built_in("ur11")


def test_urdf_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/></joint></robot>")
    with pytest.raises(ValueError, match="bad.urdf"):
        mm.Model.from_urdf(str(bad))
    with pytest.raises(ValueError, match="nope.urdf"):
        mm.Model.from_urdf(str(tmp_path / "nope.urdf"))


def test_urdf_file_loads_with_joint_ids_and_gravity(tmp_path, inspect):
    from mm_test_urdf import TWO_LINK

    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    m = mm.Model.from_urdf(str(path))
    assert m.joint_names == ["j1", "j2"]
    assert m.joint_index("j2") == 1 and m.frame_names[m.frame_id("tip")] == "tip"
    d = mm.Data(m, gravity=[0.0, 0.0, -9.81])
    ref = inspect(str(path), q=[0.3, -0.6])
    close(mm.gravity(m, d, [0.3, -0.6]), ref["G"])
    d.gravity = [0.0, 0.0, 0.0]
    close(mm.gravity(m, d, [0.3, -0.6]), [0.0, 0.0])
