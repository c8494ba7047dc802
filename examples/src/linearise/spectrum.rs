//! Eigenvalues, the computed-torque closed form and the bisection of the stability margin.

use mm_core::motion::IdGains;
use mm_core::na::{Complex, DMatrix, Schur};
use mm_core::MmError;

/// Eigenvalues of a square matrix, sorted by modulus (largest first), then by real and
/// imaginary part.
///
/// By nalgebra's real Schur decomposition; its shifted QR iteration has no exceptional
/// shifts and can stall on exactly structured matrices (such as the closed form's
/// `A_d ⊗ I₃`), so on a stall the decomposition is retried on `Q A Qᵀ` for a fixed
/// pseudo-random orthogonal `Q` (a similarity: the same eigenvalues, backward stable).
///
/// # Errors
/// [`MmError::DimensionMismatch`] for a non-square matrix, [`MmError::NonFinite`] for
/// NaN/inf entries, [`MmError::Solver`] if no attempt converges.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, MmError> {
    let n = a.nrows();
    mm_core::validate::check_len("A.ncols (square)", a.ncols(), n)?;
    mm_core::validate::check_finite("A", a.as_slice())?;
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
    };
    for attempt in 0..5 {
        let m = if attempt == 0 {
            a.clone()
        } else {
            let q = DMatrix::from_fn(n, n, |_, _| next()).qr().q();
            &q * a * q.transpose()
        };
        if let Some(schur) = Schur::try_new(m, f64::EPSILON, 10_000) {
            let (_, t) = schur.unpack();
            let mut e = quasi_triangular_eigenvalues(&t);
            if e.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                sort_spectrum(&mut e);
                return Ok(e);
            }
        }
    }
    Err(MmError::Solver("Schur decomposition did not converge"))
}

/// Eigenvalues of a real quasi-triangular (Schur) matrix: its 1 × 1 diagonal entries and
/// the roots of its 2 × 2 diagonal blocks (with a complex square root, so a block with real
/// roots gives them too).
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut e = Vec::with_capacity(n);
    let mut m = 0;
    while m < n {
        if m + 1 < n && t[(m + 1, m)] != 0.0 {
            let (a, b, c, d) = (t[(m, m)], t[(m, m + 1)], t[(m + 1, m)], t[(m + 1, m + 1)]);
            let half = 0.5 * (a + d);
            let disc = Complex::new(0.25 * (a - d) * (a - d) + b * c, 0.0).sqrt();
            e.push(Complex::new(half, 0.0) + disc);
            e.push(Complex::new(half, 0.0) - disc);
            m += 2;
        } else {
            e.push(Complex::new(t[(m, m)], 0.0));
            m += 1;
        }
    }
    e
}

/// Sorts by modulus (largest first), then by real and imaginary part.
fn sort_spectrum(e: &mut [Complex<f64>]) {
    e.sort_by(|x, y| {
        y.norm()
            .total_cmp(&x.norm())
            .then(y.re.total_cmp(&x.re))
            .then(y.im.total_cmp(&x.im))
    });
}

/// Spectral radius `max |λ_i|` of a square matrix.
///
/// # Errors
/// As [`eigenvalues`].
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, MmError> {
    Ok(eigenvalues(a)?.first().map_or(0.0, |l| l.norm()))
}

/// The tracking block `A[0..6, 0..6]` (plant state); with the resolver state, `A` is block
/// upper triangular (`x̄_b'` does not depend on the plant state), so its eigenvalues are
/// those of this block and `A[6, 6]`.
pub fn tracking_block(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.view((0, 0), (6, 6)).into_owned()
}

/// Continuous-time poles of `ë + K_D ė + K_P e = 0`: `s = −K_D/2 ± √(K_D²/4 − K_P)` (1/s).
pub fn continuous_poles(kp: f64, kd: f64) -> [Complex<f64>; 2] {
    let disc = Complex::new(kd * kd / 4.0 - kp, 0.0).sqrt();
    let c = Complex::new(-kd / 2.0, 0.0);
    [c + disc, c - disc]
}

/// Eigenvalues of the ZOH computed-torque error map
/// `[[1 − K_P dt²/2, dt − K_D dt²/2], [−K_P dt, 1 − K_D dt]]` (module docs): the roots of
/// `z² − tr z + det` with `tr = 2 − K_P dt²/2 − K_D dt`, `det = 1 − K_D dt + K_P dt²/2`.
pub fn zoh_poles(kp: f64, kd: f64, dt: f64) -> [Complex<f64>; 2] {
    let tr = 2.0 - kp * dt * dt / 2.0 - kd * dt;
    let det = 1.0 - kd * dt + kp * dt * dt / 2.0;
    let disc = Complex::new(tr * tr / 4.0 - det, 0.0).sqrt();
    let c = Complex::new(tr / 2.0, 0.0);
    [c + disc, c - disc]
}

/// The largest stable period of the ZOH computed-torque map (Jury: `det < 1`,
/// `1 + tr + det > 0`, `det > −1`; `1 − tr + det = K_P dt² > 0` always):
/// `min(2/K_D, 2 K_D/K_P, smallest positive root of K_P dt²/2 − K_D dt + 2)` (s).
pub fn zoh_dt_margin(kp: f64, kd: f64) -> f64 {
    let mut m = f64::INFINITY;
    if kd > 0.0 {
        m = m.min(2.0 / kd);
    }
    if kp > 0.0 {
        m = m.min(2.0 * kd / kp);
        let disc = kd * kd - 4.0 * kp;
        if disc >= 0.0 {
            m = m.min((kd - disc.sqrt()) / kp);
        }
    }
    m
}

/// The largest common scale `s` of both gains (`s K_P`, `s K_D`) at period `dt` for which
/// the ZOH computed-torque map stays stable: from `1 + tr + det = 4 − 2 s K_D dt > 0` and
/// `det = 1 − s (K_D dt − K_P dt²/2) > −1` (`det < 1` does not depend on `s`).
pub fn zoh_gain_margin(kp: f64, kd: f64, dt: f64) -> f64 {
    let mut m = f64::INFINITY;
    if kd > 0.0 {
        m = m.min(2.0 / (kd * dt));
    }
    let w = kd * dt - kp * dt * dt / 2.0;
    if w > 0.0 {
        m = m.min(2.0 / w);
    }
    m
}

/// Finds `p` in `[lo, hi]` where `radius(p)` crosses 1 by bisection to `tol`, given
/// `radius(lo) < 1 ≤ radius(hi)` (else [`MmError::InvalidParameter`]); returns the last
/// stable `p`.
///
/// # Errors
/// The bracket does not bracket a crossing, or `radius`'s error.
pub fn margin(
    mut radius: impl FnMut(f64) -> Result<f64, MmError>,
    mut lo: f64,
    mut hi: f64,
    tol: f64,
) -> Result<f64, MmError> {
    let r_lo = radius(lo)?;
    if r_lo.is_nan() || r_lo >= 1.0 {
        return Err(MmError::InvalidParameter {
            name: "margin lower bracket",
            value: lo,
            reason: "must be stable (spectral radius < 1)",
        });
    }
    let r_hi = radius(hi)?;
    if r_hi.is_nan() || r_hi < 1.0 {
        return Err(MmError::InvalidParameter {
            name: "margin upper bracket",
            value: hi,
            reason: "must be unstable (spectral radius >= 1)",
        });
    }
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if radius(mid)? < 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The spectrum the closed form predicts for the tracking block: the ZOH roots of the arm
/// gains twice (two arm task rows) and of the base gains once, sorted as [`eigenvalues`].
pub fn closed_form_spectrum(gains: &IdGains, dt: f64) -> Vec<Complex<f64>> {
    let arm = zoh_poles(gains.arm_kp, gains.arm_kd, dt);
    let base = zoh_poles(gains.base_kp, gains.base_kd, dt);
    let mut z: Vec<Complex<f64>> = arm
        .iter()
        .chain(arm.iter())
        .chain(base.iter())
        .copied()
        .collect();
    z.sort_by(|x, y| {
        y.norm()
            .total_cmp(&x.norm())
            .then(y.re.total_cmp(&x.re))
            .then(y.im.total_cmp(&x.im))
    });
    z
}

/// Largest distance between two spectra of equal length, pairing each value of `b` with
/// the nearest unused value of `a` (greedy).
pub fn spectrum_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut used = vec![false; a.len()];
    let mut worst: f64 = 0.0;
    for z in b {
        let mut best = (f64::INFINITY, usize::MAX);
        for (i, l) in a.iter().enumerate() {
            let d = (l - z).norm();
            if !used[i] && d < best.0 {
                best = (d, i);
            }
        }
        if best.1 == usize::MAX {
            return f64::INFINITY;
        }
        used[best.1] = true;
        worst = worst.max(best.0);
    }
    if a.len() == b.len() {
        worst
    } else {
        f64::INFINITY
    }
}
