//! Closed-form inverse kinematics of the thesis' arms: the planar 2-link arm (§3.1.1) and
//! the 3-joint spatial arm (§3.2.1, joints 1-3 of the UR10).
//!
//! # Two-link IK
//! For a target `(x, y)` at distance `r` from the shoulder, the law of cosines gives
//! `cos q2 = (r² − l1² − l2²) / (2 l1 l2)`; we compute `sin² q2` from the factored form
//! `((l1 + l2)² − r²)(r² − (l1 − l2)²) / (2 l1 l2)²` and take `q2 = atan2(±|sin q2|, cos q2)`;
//! then `q1 = atan2(y, x) − atan2(l2 sin q2, l1 + l2 cos q2)` (one `atan2`).
//!
//! The workspace is the annulus `|l1 − l2| ≤ r ≤ l1 + l2`. A target outside it gives
//! [`MmError::Unreachable`] with the distance to the nearest boundary circle; targets within
//! [`REACH_TOLERANCE`] outside a boundary are treated as on it (rounding of FK outputs).
//! If `r ≤` [`REACH_TOLERANCE`] (possible only when `l1 ≈ l2`) `q1` is undefined and the call
//! fails with [`MmError::Singular`].
//!
//! # Elbow branch
//! [`Elbow::Up`] returns `q2 ∈ [−π, 0]`: the elbow lies to the left of the directed line
//! shoulder → EE, i.e. **above** it for a target in front of the arm (x > 0). This is the
//! thesis' posture (it quotes `q2 = −90°` as the best one). [`Elbow::Down`] returns
//! `q2 ∈ [0, π]`.
//!
//! # Spatial arm
//! With the conventions of [`crate::spatial`]: `q1 = atan2(y_AE, x_AE)` (the arm faces the
//! target; the "over the shoulder" solutions `q1 ± π` are not returned), then the 2-link IK
//! of links l2, l3 in the vertical plane through the shoulder, on the horizontal distance
//! `ρ = hypot(x_AE, y_AE)` and the height above the shoulder `z_AE − l1`. A target on the
//! shoulder axis (`ρ ≤` [`SHOULDER_AXIS_TOLERANCE`]) leaves q1 undefined:
//! [`MmError::Singular`].
//!
//! Real-time safe: yes (no allocation).
#![allow(non_snake_case)]

use crate::planar::PlanarModel;
use crate::spatial::SpatialModel;
use mm_core::validate::{check_finite, check_positive};
use mm_core::MmError;
use nalgebra::{Vector2, Vector3};

/// Targets at most this far (m) outside a workspace boundary circle are treated as lying on
/// it; also the radius below which q1 of a 2-link arm is undefined.
pub const REACH_TOLERANCE: f64 = 1e-9;

/// Horizontal distance (m) from the shoulder axis below which the spatial arm's q1 is
/// undefined.
pub const SHOULDER_AXIS_TOLERANCE: f64 = 1e-9;

/// Elbow branch of a 2-link IK solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Elbow {
    /// `q2 ∈ [−π, 0]` (elbow above the shoulder-EE line for a target in front); the thesis'
    /// posture.
    #[default]
    Up,
    /// `q2 ∈ [0, π]`.
    Down,
}

impl Elbow {
    /// The elbow branch of a configuration: `Up` if `sin q2 < 0` (q2 in (−π, 0) mod 2π),
    /// else `Down` (singular postures count as `Down`).
    pub fn of(q2: f64) -> Elbow {
        if q2.sin() < 0.0 {
            Elbow::Up
        } else {
            Elbow::Down
        }
    }

    /// `−1` for [`Elbow::Up`], `+1` for [`Elbow::Down`]: the sign of `sin q2`.
    pub fn sign(self) -> f64 {
        match self {
            Elbow::Up => -1.0,
            Elbow::Down => 1.0,
        }
    }
}

/// Inverse kinematics of a planar 2-link arm with link lengths `l1`, `l2` (m): joint angles
/// `(q1, q2)` (rad) that put the tip at `target = (x, y)` (m, in the arm frame).
/// Forward map: Eq. (3.1).
///
/// # Errors
/// * [`MmError::InvalidParameter`] if `l1` or `l2` is not finite and > 0;
/// * [`MmError::NonFinite`] if the target is NaN/inf;
/// * [`MmError::Unreachable`] with the distance (m) to the outer circle `l1 + l2` or the
///   inner circle `|l1 − l2|` when the target lies outside the annulus;
/// * [`MmError::Singular`] if the target is on the shoulder (only reachable when l1 = l2).
pub fn two_link_ik(
    l1: f64,
    l2: f64,
    target: &Vector2<f64>,
    elbow: Elbow,
) -> Result<Vector2<f64>, MmError> {
    check_positive("l1", l1)?;
    check_positive("l2", l2)?;
    check_finite("target", target.as_slice())?;
    let (x, y) = (target.x, target.y);
    let r = x.hypot(y);
    let outer = l1 + l2;
    let inner = (l1 - l2).abs();
    if r > outer + REACH_TOLERANCE {
        return Err(MmError::Unreachable {
            distance: r - outer,
        });
    }
    if r < inner - REACH_TOLERANCE {
        return Err(MmError::Unreachable {
            distance: inner - r,
        });
    }
    if r <= REACH_TOLERANCE {
        return Err(MmError::Singular {
            what: "two_link_ik: target on the shoulder, q1 undefined",
            measure: r,
        });
    }
    let r = r.clamp(inner, outer);
    let r2 = r * r;
    let c2 = ((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let s2_sq = ((outer * outer - r2) * (r2 - inner * inner)).max(0.0) / (2.0 * l1 * l2).powi(2);
    let s2 = elbow.sign() * s2_sq.sqrt();
    let q2 = s2.atan2(c2);
    let k1 = l1 + l2 * c2;
    let k2 = l2 * s2;
    let q1 = (y * k1 - x * k2).atan2(x * k1 + y * k2);
    Ok(Vector2::new(q1, q2))
}

/// Arm IK of the planar model: `(q1, q2)` (rad) that put the EE at `p_AE` (m, arm frame).
/// See [`two_link_ik`] for the errors.
pub fn planar_arm_ik(
    model: &PlanarModel,
    p_AE: &Vector2<f64>,
    elbow: Elbow,
) -> Result<Vector2<f64>, MmError> {
    two_link_ik(model.l1(), model.l2(), p_AE, elbow)
}

/// Whole-body IK of the planar model for a given base position `x_b` (m): the
/// configuration `q = [q1, q2, x_b]` with the EE at `p_WE = (x, y)` (m, in W), i.e. the arm
/// IK of `p_AE = p_WE − (x_b + d, h)` (Eq. 3.3 inverted).
///
/// # Errors
/// [`MmError::NonFinite`] for a NaN/inf input, else as [`two_link_ik`].
pub fn planar_ik(
    model: &PlanarModel,
    p_WE: &Vector2<f64>,
    x_b: f64,
    elbow: Elbow,
) -> Result<[f64; 3], MmError> {
    check_finite("p_WE", p_WE.as_slice())?;
    let p_WA = model.arm_base_W(x_b)?;
    let qa = planar_arm_ik(model, &(p_WE - p_WA), elbow)?;
    Ok([qa.x, qa.y, x_b])
}

/// IK of the spatial arm in its vertical plane: `(q2, q3)` (rad) for a horizontal distance
/// `rho` (m, signed: negative reaches behind the shoulder) and a height `z_AE` (m, in the
/// arm frame, i.e. above the ground plane of W; the shoulder is at `l1`).
///
/// # Errors
/// As [`two_link_ik`] with links `l2`, `l3` around the shoulder.
pub fn spatial_vertical_ik(
    model: &SpatialModel,
    rho: f64,
    z_AE: f64,
    elbow: Elbow,
) -> Result<Vector2<f64>, MmError> {
    two_link_ik(
        model.l2(),
        model.l3(),
        &Vector2::new(rho, z_AE - model.l1()),
        elbow,
    )
}

/// IK of the spatial 3-joint arm: `(q1, q2, q3)` (rad) that put the EE at `p_AE` (m, arm
/// frame, Eq. 3.13 inverted), facing the target (`q1 = atan2(y, x)`).
///
/// # Errors
/// * [`MmError::NonFinite`] for a NaN/inf target;
/// * [`MmError::Singular`] if the target is on the shoulder axis (horizontal distance ≤
///   [`SHOULDER_AXIS_TOLERANCE`]): q1 is undefined there;
/// * [`MmError::Unreachable`] with the distance (m) to the spherical shell
///   `|l2 − l3| ≤ |p_AE − (0, 0, l1)| ≤ l2 + l3` around the shoulder.
pub fn spatial_arm_ik(
    model: &SpatialModel,
    p_AE: &Vector3<f64>,
    elbow: Elbow,
) -> Result<Vector3<f64>, MmError> {
    check_finite("p_AE", p_AE.as_slice())?;
    let rho = p_AE.x.hypot(p_AE.y);
    // Reachability first: an unreachable target is reported as such even on the axis.
    let s = rho.hypot(p_AE.z - model.l1());
    let (outer, inner) = (model.l2() + model.l3(), (model.l2() - model.l3()).abs());
    if s > outer + REACH_TOLERANCE {
        return Err(MmError::Unreachable {
            distance: s - outer,
        });
    }
    if s < inner - REACH_TOLERANCE {
        return Err(MmError::Unreachable {
            distance: inner - s,
        });
    }
    if rho <= SHOULDER_AXIS_TOLERANCE {
        return Err(MmError::Singular {
            what: "spatial_arm_ik: target on the shoulder axis, q1 undefined",
            measure: rho,
        });
    }
    let q1 = p_AE.y.atan2(p_AE.x);
    let q23 = spatial_vertical_ik(model, rho, p_AE.z, elbow)?;
    Ok(Vector3::new(q1, q23.x, q23.y))
}

/// Whole-body IK of the spatial model for a given base pose `(x_b, y_b, θ)` (m, m, rad):
/// `q = [q1, q2, q3, x_b, y_b, θ]` with the EE at `p_WE` (m, in W), i.e. the arm IK of
/// `p_AE = R_z(θ)ᵀ (p_WE − p_WA)` (Eq. 3.15 inverted).
///
/// # Errors
/// [`MmError::NonFinite`] for a NaN/inf input, else as [`spatial_arm_ik`].
pub fn spatial_ik(
    model: &SpatialModel,
    p_WE: &Vector3<f64>,
    base_pose: &Vector3<f64>,
    elbow: Elbow,
) -> Result<[f64; 6], MmError> {
    check_finite("p_WE", p_WE.as_slice())?;
    let p_WA = model.arm_base_W(base_pose.x, base_pose.y, base_pose.z)?;
    let (s, c) = base_pose.z.sin_cos();
    let dx = p_WE.x - p_WA.x;
    let dy = p_WE.y - p_WA.y;
    let p_AE = Vector3::new(c * dx + s * dy, -s * dx + c * dy, p_WE.z - p_WA.z);
    let qa = spatial_arm_ik(model, &p_AE, elbow)?;
    Ok([qa.x, qa.y, qa.z, base_pose.x, base_pose.y, base_pose.z])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elbow_of_configuration_matches_the_branch_convention() {
        assert_eq!(Elbow::of(-0.5), Elbow::Up);
        assert_eq!(Elbow::of(0.5), Elbow::Down);
        assert_eq!(Elbow::Up.sign(), -1.0);
    }

    #[test]
    fn stretched_target_gives_zero_elbow_on_both_branches() {
        for e in [Elbow::Up, Elbow::Down] {
            let q = two_link_ik(1.0, 2.0, &Vector2::new(0.0, 3.0), e).unwrap();
            assert!((q.x - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
            assert!(q.y.abs() < 1e-12);
        }
    }
}
