//! Small dense linear algebra on preallocated buffers, allocation-free.
//!
//! The controller blocks solve systems of at most a few dozen unknowns per step. nalgebra's
//! `DMatrix` products and decompositions return new matrices (they allocate on every call;
//! the counting-allocator tests of this workspace would fail on them), so the few
//! operations the loop needs are written here as plain loops on caller buffers.
//!
//! Why the size-specialised kernels of [`mat_vec`] and [`mat_t_vec_add`]: with the sizes of
//! the shipped models as constants the loops unroll and lose their bounds checks; measured
//! with callgrind on the planar closed loop this and the other hot-path changes of the same
//! round took a control step from 12.2 k to 7.0 k instructions
//! (`crates/mm-sim/benches/README.md`, "What the planar loop costs").

use crate::MmError;
use nalgebra::{DMatrix, DVector};

/// Solves `A x = b` in place by Gaussian elimination with partial pivoting.
///
/// `a` (n × n) is overwritten by its LU factors and `b` (n) by the solution `x`.
/// Returns the smallest absolute pivot met, a cheap measure of how close `A` is to
/// singular (relative to the scale of `A`).
///
/// # Errors
/// [`MmError::DimensionMismatch`] if `a` is not square or `b` has the wrong length;
/// [`MmError::Singular`] if a pivot is exactly zero or not finite.
pub fn lu_solve_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> Result<f64, MmError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(MmError::DimensionMismatch {
            what: "matrix (square)",
            expected: n,
            got: a.ncols(),
        });
    }
    if b.len() != n {
        return Err(MmError::DimensionMismatch {
            what: "right-hand side",
            expected: n,
            got: b.len(),
        });
    }
    // Column-major storage: entry (i, j) at `i + j n`; plain slice indexing is much cheaper
    // than `DMatrix` element indexing for the 3×3 … 9×9 systems of the loop.
    let (a, b) = (a.as_mut_slice(), b.as_mut_slice());
    match n {
        2 => lu_kernel(a, b, 2),
        3 => lu_kernel(a, b, 3),
        6 => lu_kernel(a, b, 6),
        9 => lu_kernel(a, b, 9),
        _ => lu_kernel(a, b, n),
    }
}

/// The LU kernel of [`lu_solve_in_place`] on column-major slices (entry (i, j) at `i + j n`).
/// Inlined into a call per common size so that a constant `n` unrolls the loops and drops
/// the bounds checks; the arithmetic is the same for every `n`.
#[inline(always)]
fn lu_kernel(a: &mut [f64], b: &mut [f64], n: usize) -> Result<f64, MmError> {
    assert!(a.len() >= n * n && b.len() >= n);
    let mut min_pivot = f64::INFINITY;
    for k in 0..n {
        let mut p = k;
        let mut best = a[k + k * n].abs();
        for i in (k + 1)..n {
            let v = a[i + k * n].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return Err(MmError::Singular {
                what: "LU solve",
                measure: best,
            });
        }
        min_pivot = min_pivot.min(best);
        if p != k {
            for j in 0..n {
                a.swap(p + j * n, k + j * n);
            }
            b.swap(p, k);
        }
        let pivot = a[k + k * n];
        for i in (k + 1)..n {
            let f = a[i + k * n] / pivot;
            if f != 0.0 {
                for j in (k + 1)..n {
                    a[i + j * n] -= f * a[k + j * n];
                }
                b[i] -= f * b[k];
            }
            a[i + k * n] = f;
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in (k + 1)..n {
            s -= a[k + j * n] * b[j];
        }
        b[k] = s / a[k + k * n];
    }
    Ok(min_pivot)
}

/// Cholesky factorisation `A = L Lᵀ` in place (lower triangle of `a` becomes L; the
/// strict upper triangle is left untouched).
///
/// # Errors
/// [`MmError::Singular`] if `A` is not (numerically) positive definite.
///
/// # Panics
/// If `a` has fewer columns than rows.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> Result<(), MmError> {
    let n = a.nrows();
    // Column-major storage (see lu_solve_in_place).
    let a = a.as_mut_slice();
    match n {
        3 => cholesky_kernel(a, 3),
        6 => cholesky_kernel(a, 6),
        9 => cholesky_kernel(a, 9),
        _ => cholesky_kernel(a, n),
    }
}

/// The kernel of [`cholesky_in_place`] on a column-major slice (see [`lu_kernel`]).
#[inline(always)]
fn cholesky_kernel(a: &mut [f64], n: usize) -> Result<(), MmError> {
    assert!(a.len() >= n * n);
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            let ajk = a[j + k * n];
            d -= ajk * ajk;
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(MmError::Singular {
                what: "Cholesky factorisation",
                measure: d,
            });
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in (j + 1)..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / d;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place with the factor from [`cholesky_in_place`].
///
/// # Panics
/// If `l` has fewer columns than rows or `b` fewer entries than `l` has rows.
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    let (l, b) = (l.as_slice(), b.as_mut_slice());
    match n {
        3 => cholesky_solve_kernel(l, b, 3),
        6 => cholesky_solve_kernel(l, b, 6),
        9 => cholesky_solve_kernel(l, b, 9),
        _ => cholesky_solve_kernel(l, b, n),
    }
}

/// The kernel of [`cholesky_solve_in_place`] on column-major slices (see [`lu_kernel`]).
#[inline(always)]
fn cholesky_solve_kernel(l: &[f64], b: &mut [f64], n: usize) {
    assert!(l.len() >= n * n && b.len() >= n);
    // The two substitutions are chains of dependent operations; dividing by the diagonal
    // in them would put 2n divisions on that chain. The reciprocals (independent of each
    // other) are formed first, up to UNROLLED entries on the stack, larger sizes divide.
    const UNROLLED: usize = 9;
    let mut inv = [0.0; UNROLLED];
    if n <= UNROLLED {
        for (i, r) in inv.iter_mut().enumerate().take(n) {
            *r = 1.0 / l[i + i * n];
        }
    }
    let scale = |s: f64, i: usize| {
        if n <= UNROLLED {
            s * inv[i]
        } else {
            s / l[i + i * n]
        }
    };
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i + k * n] * b[k];
        }
        b[i] = scale(s, i);
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k + i * n] * b[k];
        }
        b[i] = scale(s, i);
    }
}

/// `y = A x` for a dense `A` (m × n), written as loops (no allocation).
pub fn mat_vec(a: &DMatrix<f64>, x: &[f64], y: &mut [f64]) {
    let (m, n) = a.shape();
    debug_assert!(x.len() == n && y.len() == m);
    let a = a.as_slice();
    // The shapes of the loop (planar 3-DoF, spatial 6-DoF, 9-DoF) with constant sizes
    // (unrolled, no bounds checks); the arithmetic is the same for every shape. Short
    // buffers (out of contract: a debug assertion) get the overlapping part in release builds.
    match (m, n, x.len() >= n && y.len() >= m) {
        (3, 3, true) => mat_vec_kernel(a, x, y, 3, 3, 3),
        (6, 3, true) => mat_vec_kernel(a, x, y, 6, 6, 3),
        (6, 6, true) => mat_vec_kernel(a, x, y, 6, 6, 6),
        (6, 9, true) => mat_vec_kernel(a, x, y, 6, 6, 9),
        (9, 9, true) => mat_vec_kernel(a, x, y, 9, 9, 9),
        _ => {
            y.fill(0.0);
            mat_vec_kernel(a, x, y, m, m.min(y.len()), n.min(x.len()));
        }
    }
}

/// `y[..rows] = A[..rows, ..cols] x` for a column-major `a` with column stride `stride`
/// (`rows ≤ stride`, `x.len() ≥ cols`, `y.len() ≥ rows`); the kernel of [`mat_vec`].
#[inline(always)]
fn mat_vec_kernel(a: &[f64], x: &[f64], y: &mut [f64], stride: usize, rows: usize, cols: usize) {
    let (x, y) = (&x[..cols], &mut y[..rows]);
    y.fill(0.0);
    for (j, &xj) in x.iter().enumerate() {
        if xj != 0.0 {
            let col = &a[j * stride..j * stride + rows];
            for i in 0..rows {
                y[i] += col[i] * xj;
            }
        }
    }
}

/// `y += Aᵀ x` for a dense `A` (m × n), `x` (m), `y` (n), written as loops.
pub fn mat_t_vec_add(a: &DMatrix<f64>, x: &[f64], y: &mut [f64]) {
    let (m, n) = a.shape();
    debug_assert!(x.len() == m && y.len() == n);
    let a = a.as_slice();
    // Constant shapes of the loop (see `mat_vec`); short buffers as there.
    match (m, n, x.len() >= m && y.len() >= n) {
        (3, 3, true) => mat_t_vec_add_kernel(a, x, y, 3, 3, 3),
        (3, 6, true) => mat_t_vec_add_kernel(a, x, y, 3, 3, 6),
        (3, 9, true) => mat_t_vec_add_kernel(a, x, y, 3, 3, 9),
        _ => mat_t_vec_add_kernel(a, x, y, m, m.min(x.len()), n.min(y.len())),
    }
}

/// `y[..cols] += A[..rows, ..cols]ᵀ x` for a column-major `a` with column stride `stride`
/// (`rows ≤ stride`, `x.len() ≥ rows`, `y.len() ≥ cols`); the kernel of [`mat_t_vec_add`].
#[inline(always)]
fn mat_t_vec_add_kernel(
    a: &[f64],
    x: &[f64],
    y: &mut [f64],
    stride: usize,
    rows: usize,
    cols: usize,
) {
    let (x, y) = (&x[..rows], &mut y[..cols]);
    for (j, yj) in y.iter_mut().enumerate() {
        let col = &a[j * stride..j * stride + rows];
        let mut s = 0.0;
        for i in 0..rows {
            s += col[i] * x[i];
        }
        *yj += s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn random_matrix(n: usize, vals: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            vals[i * n + j] + if i == j { 3.0 } else { 0.0 }
        })
    }

    proptest! {
        #[test]
        fn lu_solution_satisfies_the_system(vals in proptest::collection::vec(-1.0..1.0f64, 36),
                                            rhs in proptest::collection::vec(-5.0..5.0f64, 6)) {
            let a0 = random_matrix(6, &vals);
            let mut a = a0.clone();
            let mut b = DVector::from_vec(rhs.clone());
            lu_solve_in_place(&mut a, &mut b).unwrap();
            let r = &a0 * &b - DVector::from_vec(rhs);
            prop_assert!(r.amax() < 1e-12);
        }

        #[test]
        fn cholesky_solution_satisfies_spd_system(vals in proptest::collection::vec(-1.0..1.0f64, 25),
                                                  rhs in proptest::collection::vec(-5.0..5.0f64, 5)) {
            let b0 = DMatrix::from_fn(5, 5, |i, j| vals[i * 5 + j]);
            let a0 = &b0 * b0.transpose() + DMatrix::identity(5, 5) * 0.5;
            let mut l = a0.clone();
            cholesky_in_place(&mut l).unwrap();
            let mut x = DVector::from_vec(rhs.clone());
            cholesky_solve_in_place(&l, &mut x);
            let r = &a0 * &x - DVector::from_vec(rhs);
            prop_assert!(r.amax() < 1e-11);
        }
    }

    #[test]
    fn lu_and_cholesky_solve_every_size_including_the_unrolled_ones() {
        for n in 1..=10 {
            let b0 = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.6);
            let a0 = &b0 * b0.transpose() + DMatrix::identity(n, n);
            let rhs = DVector::from_fn(n, |i, _| i as f64 - 2.5);
            let mut lu = a0.clone();
            let mut x = rhs.clone();
            lu_solve_in_place(&mut lu, &mut x).unwrap();
            assert!((&a0 * &x - &rhs).amax() < 1e-12, "LU n = {n}");
            let mut l = a0.clone();
            cholesky_in_place(&mut l).unwrap();
            let mut y = rhs.clone();
            cholesky_solve_in_place(&l, &mut y);
            assert!((&a0 * &y - &rhs).amax() < 1e-12, "Cholesky n = {n}");
        }
    }

    #[test]
    fn singular_matrix_is_an_error_not_nan() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let mut b = DVector::from_vec(vec![1.0, 1.0]);
        assert!(matches!(
            lu_solve_in_place(&mut a, &mut b),
            Err(MmError::Singular { .. })
        ));
        let mut c = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(cholesky_in_place(&mut c).is_err());
    }

    #[test]
    fn mat_vec_and_transpose_match_nalgebra() {
        let a = DMatrix::from_fn(3, 4, |i, j| (i * 4 + j) as f64 - 5.0);
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut y = [0.0; 3];
        mat_vec(&a, &x, &mut y);
        let yr = &a * DVector::from_row_slice(&x);
        assert_eq!(y.as_slice(), yr.as_slice());
        let mut z = [1.0; 4];
        mat_t_vec_add(&a, &y, &mut z);
        let zr = a.transpose() * yr + DVector::from_element(4, 1.0);
        assert_eq!(z.as_slice(), zr.as_slice());
    }

    #[test]
    fn mat_t_vec_add_equals_nalgebra_on_every_unrolled_shape() {
        for (m, n) in [(3, 3), (3, 6), (3, 9), (4, 2), (1, 1)] {
            let a = DMatrix::from_fn(m, n, |i, j| ((i * 3 + j * 5) % 7) as f64 * 0.5 - 1.1);
            let x: Vec<f64> = (0..m).map(|i| 0.7 * i as f64 - 0.4).collect();
            let mut y: Vec<f64> = (0..n).map(|j| j as f64).collect();
            mat_t_vec_add(&a, &x, &mut y);
            let yr = a.transpose() * DVector::from_column_slice(&x)
                + DVector::from_fn(n, |j, _| j as f64);
            for j in 0..n {
                assert!((y[j] - yr[j]).abs() <= 1e-14, "{m}x{n} entry {j}");
            }
        }
    }

    #[test]
    fn mat_vec_equals_nalgebra_on_every_unrolled_shape() {
        for (m, n) in [(3, 3), (6, 3), (6, 6), (6, 9), (9, 9), (2, 7), (1, 1)] {
            let a = DMatrix::from_fn(m, n, |i, j| ((i * 5 + j * 3) % 7) as f64 * 0.25 - 0.8);
            // Zero entries of x exercise the skipped columns.
            let x: Vec<f64> = (0..n)
                .map(|j| if j % 3 == 1 { 0.0 } else { j as f64 - 1.5 })
                .collect();
            let mut y = vec![7.0; m];
            mat_vec(&a, &x, &mut y);
            let yr = &a * DVector::from_column_slice(&x);
            for i in 0..m {
                assert!((y[i] - yr[i]).abs() <= 1e-14, "{m}x{n} row {i}");
            }
        }
    }
}

/// The rotation vector `θ·n` of a rotation matrix (the SO(3) logarithm), robust for any
/// angle: near 0 it uses the skew-symmetric part, near π the diagonal. Never NaN for a
/// finite input that is (close to) a rotation.
pub fn rotation_log(r: &nalgebra::Matrix3<f64>) -> nalgebra::Vector3<f64> {
    use nalgebra::Vector3;
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let s = 0.5 * w.norm(); // sin θ
    let c = (0.5 * (r.trace() - 1.0)).clamp(-1.0, 1.0); // cos θ
    let theta = s.atan2(c);
    if s > 1e-6 || c > 0.0 {
        // θ/(2 sin θ) → 1/2 as θ → 0.
        let k = if s < 1e-12 { 0.5 } else { 0.5 * theta / s };
        return w * k;
    }
    // θ close to π: R ≈ 2 n nᵀ − I; take the column with the largest diagonal entry.
    let d = Vector3::new(r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    let i = d.imax();
    let mut n = Vector3::zeros();
    let ni = ((d[i] + 1.0) * 0.5).max(0.0).sqrt();
    n[i] = ni;
    for j in 0..3 {
        if j != i {
            n[j] = 0.25 * (r[(i, j)] + r[(j, i)]) / ni.max(1e-300);
        }
    }
    // Orient n with the (small) skew part so that the sign is continuous.
    if n.dot(&w) < 0.0 {
        n = -n;
    }
    n.normalize() * theta
}

#[cfg(test)]
mod log_tests {
    use super::rotation_log;
    use nalgebra::{Rotation3, Vector3};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn rotation_log_inverts_exp_for_every_angle(ax in proptest::collection::vec(-1.0..1.0f64, 3), th in 0.0..(std::f64::consts::PI - 1e-6)) {
            let n = Vector3::new(ax[0], ax[1], ax[2]);
            prop_assume!(n.norm() > 1e-3);
            let v = n.normalize() * th;
            let r = Rotation3::from_scaled_axis(v).into_inner();
            let l = rotation_log(&r);
            prop_assert!((l - v).norm() < 1e-9, "{} vs {}", l, v);
        }
    }

    #[test]
    fn rotation_log_of_a_slightly_non_orthogonal_identity_is_finite_and_small() {
        let mut r = nalgebra::Matrix3::identity();
        r[(0, 0)] += 4e-16;
        r[(1, 1)] += 4e-16;
        r[(2, 2)] += 4e-16;
        let l = rotation_log(&r);
        assert!(l.iter().all(|x| x.is_finite()) && l.norm() < 1e-12);
    }
}
