//! The scalar of the generic rigid-body algorithms: [`Real`].
//!
//! FK, frame Jacobians, `J̇ v` ([`crate::tree`]), the spatial algebra ([`crate::algebra`]),
//! the thesis' planar model ([`crate::planar`]) and the dynamics of `mm-dynamics` are
//! generic over a scalar `T: Real`. The **model parameters stay `f64`** (link placements,
//! joint axes, inertias in [`crate::tree::Model`]; lengths in [`crate::PlanarModel`]); the
//! algorithms convert them with [`Real::of_f64`] where they meet the state, which is the
//! identity (and free) for `f64`. The implementations:
//!
//! * `f64` — the default everywhere (`Data<T = f64>`, `Transform<T = f64>`, …): the
//!   allocation-free, hand-tuned path (fast `sin_cos` kernel, the sum test of
//!   [`mm_core::validate::check_finite`]).
//! * `f32` — single precision (about 7 significant digits).
//! * with the default feature `dual`: the forward-mode dual numbers
//!   [`num_dual::Dual<f64>`](::num_dual::Dual64) and `Dual<f32>`
//!   ([`num_dual`](::num_dual) is re-exported as [`crate::num_dual`]). A state whose `eps`
//!   parts hold a direction `δ` gives, in the `eps` parts of every output, its directional
//!   derivative along `δ`: seed `q_k` with `eps = 1` for a column of `∂/∂q_k`.
//!
//! A value's comparisons and branch decisions (singularity tests, `sin_cos` range
//! reduction) use the real part only, so a dual evaluation follows the `f64` code path.

use mm_core::MmError;
use nalgebra::RealField;
use num_traits::NumAssign;

/// A real scalar of the generic algorithms: `nalgebra::RealField` (built on num-traits'
/// `Num`, `Zero`, `One`, `FromPrimitive`, `Signed`) + `Copy` + num-traits' `NumAssign`
/// (the compound assignments `+=`, `-=`, `*=`, `/=` of the sweeps), with the few
/// operations the algorithms need in a form that is fast for `f64`.
///
/// Implemented for `f64`, `f32` and (feature `dual`) `num_dual::Dual<f64>`,
/// `num_dual::Dual<f32>`; see the [module docs](self).
pub trait Real: RealField + Copy + NumAssign {
    /// The scalar of an `f64` constant or model parameter (`nalgebra::convert`; the identity
    /// for `f64`, a rounding for `f32`, a constant — zero derivative — for a dual number).
    fn of_f64(x: f64) -> Self;

    /// The value as an `f64`: the real part of a dual number (for error measures and
    /// tolerances).
    fn value_f64(self) -> f64;

    /// `(sin x, cos x)`; for `f64` the ~1 ulp kernel [`crate::algebra::sin_cos`], otherwise
    /// `RealField::sin_cos`.
    #[inline(always)]
    fn fast_sin_cos(self) -> (Self, Self) {
        self.sin_cos()
    }

    /// [`Real::fast_sin_cos`] of two angles (for `f64`, [`crate::algebra::sin_cos2`]: two
    /// SIMD lanes, bit for bit two `sin_cos` calls).
    #[inline(always)]
    fn fast_sin_cos2(x: [Self; 2]) -> [(Self, Self); 2] {
        [x[0].fast_sin_cos(), x[1].fast_sin_cos()]
    }

    /// Errors with [`MmError::NonFinite`] at the first NaN/inf entry of `x` (for a dual
    /// number: a non-finite real or derivative part).
    #[inline]
    fn check_finite(what: &'static str, x: &[Self]) -> Result<(), MmError> {
        match x.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(index) => Err(MmError::NonFinite { what, index }),
        }
    }
}

impl Real for f64 {
    #[inline(always)]
    fn of_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn value_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn fast_sin_cos(self) -> (Self, Self) {
        crate::algebra::sin_cos(self)
    }
    #[inline(always)]
    fn fast_sin_cos2(x: [Self; 2]) -> [(Self, Self); 2] {
        crate::algebra::sin_cos2(x)
    }
    #[inline]
    fn check_finite(what: &'static str, x: &[Self]) -> Result<(), MmError> {
        mm_core::validate::check_finite(what, x)
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn value_f64(self) -> f64 {
        self as f64
    }
}

#[cfg(feature = "dual")]
macro_rules! real_for_dual {
    ($f:ty) => {
        impl Real for ::num_dual::Dual<$f> {
            #[inline(always)]
            fn of_f64(x: f64) -> Self {
                ::num_dual::Dual::from_re(x as $f)
            }
            #[inline(always)]
            fn value_f64(self) -> f64 {
                self.re as f64
            }
            /// Both the real and the derivative part must be finite
            /// (`ComplexField::is_finite` of `num_dual` looks at the real part only).
            #[inline]
            fn check_finite(what: &'static str, x: &[Self]) -> Result<(), MmError> {
                match x
                    .iter()
                    .position(|v| !(v.re.is_finite() && v.eps.is_finite()))
                {
                    None => Ok(()),
                    Some(index) => Err(MmError::NonFinite { what, index }),
                }
            }
            /// The value's `sin_cos` by the scalar's own kernel, the derivative by the chain
            /// rule (`d sin = cos dx`, `d cos = −sin dx`).
            #[inline(always)]
            fn fast_sin_cos(self) -> (Self, Self) {
                let (s, c) = self.re.fast_sin_cos();
                (
                    ::num_dual::Dual::new(s, c * self.eps),
                    ::num_dual::Dual::new(c, -s * self.eps),
                )
            }
        }
    };
}
#[cfg(feature = "dual")]
real_for_dual!(f64);
#[cfg(feature = "dual")]
real_for_dual!(f32);

/// [`mm_core::validate::check_len`] then [`Real::check_finite`]: `x` has length `expected`
/// and only finite entries.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] or [`MmError::NonFinite`] (first offending index).
#[inline]
pub fn check_vec<T: Real>(what: &'static str, x: &[T], expected: usize) -> Result<(), MmError> {
    mm_core::validate::check_len(what, x.len(), expected)?;
    T::check_finite(what, x)
}

/// `nalgebra::convert` of an `f64` vector or matrix of the model into the scalar `T`
/// (the identity for `f64`).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
#[inline(always)]
pub fn cast_matrix<T: Real, R: nalgebra::Dim, C: nalgebra::Dim>(
    m: &nalgebra::OMatrix<f64, R, C>,
) -> nalgebra::OMatrix<T, R, C>
where
    nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    m.map(T::of_f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_conversions_are_the_identity_and_sin_cos_is_the_fast_kernel() {
        for x in [0.0, -1.5, 3.25, 1e-300, 7.0e4] {
            assert_eq!(<f64 as Real>::of_f64(x).to_bits(), x.to_bits());
            assert_eq!(x.value_f64().to_bits(), x.to_bits());
            let (s, c) = x.fast_sin_cos();
            let (s0, c0) = crate::algebra::sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (s0.to_bits(), c0.to_bits()));
        }
    }

    #[test]
    fn check_vec_reports_the_first_non_finite_entry_for_every_scalar() {
        assert!(matches!(
            check_vec("q", &[1.0f32, f32::NAN, f32::INFINITY], 3),
            Err(MmError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            check_vec("q", &[1.0f64, 2.0], 3),
            Err(MmError::DimensionMismatch { .. })
        ));
        assert!(check_vec("q", &[1.0f64, 2.0, 3.0], 3).is_ok());
    }

    #[cfg(feature = "dual")]
    #[test]
    fn dual_sin_cos_carries_the_chain_rule_derivative() {
        use ::num_dual::Dual64;
        for x in [0.0, 0.7, -2.9, 12.0] {
            let d = Dual64::new(x, 1.0);
            let (s, c) = d.fast_sin_cos();
            assert!((s.re - x.sin()).abs() < 1e-15 && (s.eps - x.cos()).abs() < 1e-15);
            assert!((c.re - x.cos()).abs() < 1e-15 && (c.eps + x.sin()).abs() < 1e-15);
        }
        assert!(matches!(
            check_vec("q", &[Dual64::new(1.0, f64::NAN)], 1),
            Err(MmError::NonFinite { index: 0, .. })
        ));
    }
}
