//! Small dense linear algebra on fixed-size stack arrays (task dimension `m ≤ 6`).
//!
//! The velocity- and acceleration-level resolvers only ever factor the `m × m` matrix
//! `J W⁻¹ Jᵀ + λ² I` or invert an `m × m` minor of J, with `m` the task dimension
//! (at most the 6 rows of J_WE). These routines work in place on `[[f64; 6]; 6]`, so
//! they never allocate (nalgebra's DMatrix products allocate; a Cholesky on
//! a stack array is the cheapest allocation-free option at this size).

use mm_core::MmError;

/// Largest task dimension (rows of J_WE).
pub const MAX_TASK: usize = 6;

/// A dense `m × m` matrix (`m ≤ 6`) stored row-major on the stack.
pub type Small = [[f64; MAX_TASK]; MAX_TASK];

/// Factors the symmetric positive-definite top-left `m × m` block of `a` in place into
/// its lower Cholesky factor `L` (`a = L Lᵀ`); the strict upper part is left unused.
///
/// # Errors
/// [`MmError::Singular`] (named `what`) if a pivot is `≤ tol · max(1, max diagonal)` or
/// not finite, i.e. the matrix is (numerically) singular or indefinite.
pub fn cholesky_in_place(a: &mut Small, m: usize, what: &'static str) -> Result<(), MmError> {
    let mut scale: f64 = 1.0;
    for (i, row) in a.iter().enumerate().take(m) {
        scale = scale.max(row[i].abs());
    }
    let tol = 1e-13 * scale;
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.is_nan() || d <= tol || !d.is_finite() {
            return Err(MmError::Singular { what, measure: d });
        }
        let ljj = d.sqrt();
        a[j][j] = ljj;
        for i in (j + 1)..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / ljj;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`) with the factor from
/// [`cholesky_in_place`]; only `b[..m]` is used.
pub fn cholesky_solve_in_place(l: &Small, m: usize, b: &mut [f64; MAX_TASK]) {
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * b[k];
        }
        b[i] = s / l[i][i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in (i + 1)..m {
            s -= l[k][i] * b[k];
        }
        b[i] = s / l[i][i];
    }
}

/// Determinant of the SPD matrix whose Cholesky factor is `l`: `Π L_ii²`.
pub fn cholesky_det(l: &Small, m: usize) -> f64 {
    (0..m).map(|i| l[i][i] * l[i][i]).product()
}

/// LU factorisation with partial pivoting of the top-left `m × m` block of `a`, in place
/// (unit lower `L` below the diagonal, `U` on and above); `perm[i]` is the original row
/// now at row `i`.
///
/// # Errors
/// [`MmError::Singular`] (named `what`) if a pivot is below `1e-12 · max |a_ij|`.
pub fn lu_in_place(
    a: &mut Small,
    m: usize,
    perm: &mut [usize; MAX_TASK],
    what: &'static str,
) -> Result<(), MmError> {
    let mut scale: f64 = 0.0;
    for row in a.iter().take(m) {
        for v in row.iter().take(m) {
            scale = scale.max(v.abs());
        }
    }
    if !scale.is_finite() {
        return Err(MmError::Singular {
            what,
            measure: scale,
        });
    }
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..m {
        let mut piv = k;
        for i in (k + 1)..m {
            if a[i][k].abs() > a[piv][k].abs() {
                piv = i;
            }
        }
        if a[piv][k].is_nan() || a[piv][k].abs() <= tol {
            return Err(MmError::Singular {
                what,
                measure: a[piv][k].abs(),
            });
        }
        if piv != k {
            a.swap(piv, k);
            perm.swap(piv, k);
        }
        for i in (k + 1)..m {
            let f = a[i][k] / a[k][k];
            a[i][k] = f;
            for j in (k + 1)..m {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` with the factors from [`lu_in_place`]; `b[..m]` becomes `x`.
pub fn lu_solve_in_place(lu: &Small, perm: &[usize; MAX_TASK], m: usize, b: &mut [f64; MAX_TASK]) {
    let mut y = [0.0; MAX_TASK];
    for i in 0..m {
        let mut s = b[perm[i]];
        for k in 0..i {
            s -= lu[i][k] * y[k];
        }
        y[i] = s;
    }
    for i in (0..m).rev() {
        let mut s = y[i];
        for k in (i + 1)..m {
            s -= lu[i][k] * y[k];
        }
        y[i] = s / lu[i][i];
    }
    b[..m].copy_from_slice(&y[..m]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd3() -> Small {
        let mut a = [[0.0; 6]; 6];
        let v = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = v[i][j];
            }
        }
        a
    }

    #[test]
    fn cholesky_solve_reproduces_right_hand_side() {
        let a = spd3();
        let mut l = a;
        cholesky_in_place(&mut l, 3, "t").unwrap();
        let mut x = [1.0, -2.0, 0.5, 0.0, 0.0, 0.0];
        let b = x;
        cholesky_solve_in_place(&l, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i][j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
        let det = 4.0 * (3.0 * 2.0 - 0.04) - 1.0 * (2.0 - 0.1) + 0.5 * (0.2 - 1.5);
        assert!((cholesky_det(&l, 3) - det).abs() < 1e-12);
    }

    #[test]
    fn cholesky_rejects_singular_and_nan() {
        let mut a = [[0.0; 6]; 6];
        a[0][0] = 1.0;
        a[0][1] = 1.0;
        a[1][0] = 1.0;
        a[1][1] = 1.0;
        assert!(matches!(
            cholesky_in_place(&mut a, 2, "t"),
            Err(MmError::Singular { .. })
        ));
        let mut b = spd3();
        b[1][1] = f64::NAN;
        assert!(cholesky_in_place(&mut b, 3, "t").is_err());
    }

    #[test]
    fn lu_solve_reproduces_right_hand_side_with_pivoting() {
        let mut a = [[0.0; 6]; 6];
        let v = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = v[i][j];
            }
        }
        let orig = a;
        let mut perm = [0; 6];
        lu_in_place(&mut a, 3, &mut perm, "t").unwrap();
        let mut x = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0];
        let b = x;
        lu_solve_in_place(&a, &perm, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| orig[i][j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-13);
        }
        let mut s = [[0.0; 6]; 6];
        s[0][0] = 1.0;
        s[0][1] = 2.0;
        s[1][0] = 2.0;
        s[1][1] = 4.0;
        assert!(lu_in_place(&mut s, 2, &mut perm, "t").is_err());
    }
}
