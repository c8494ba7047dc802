//! Which arm geometry a composer works with, and its ρ bounds.
//!
//! The ρ formulas (Eq. 3.6, 3.17 with their errata corrected, Eq. 4.6) live in
//! `mm_kinematics::rho`; this enum only selects between the planar and the spatial map
//! and expresses their inputs in terms of the arm target p_AE.
#![allow(non_snake_case)]

use mm_core::MmError;
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::Vector3;

/// The model geometry a [`crate::ParallelComposition`] saturates against.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ArmGeometry {
    /// Planar 3-DoF model (§3.1): arm target `p_AE = (ρ, y_WE − h, ·)`, base `(x_b, 0, 0)`.
    Planar(PlanarRhoMap),
    /// Spatial model (§3.2): arm target `p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z_WE)` in the arm
    /// frame (axes parallel to the base frame), base `(x_b, y_b, θ)` in W.
    Spatial(SpatialRhoMap),
}

impl ArmGeometry {
    /// `[ρ_lo, ρ_hi]` (m) on ρ (planar) or ρ1 (spatial) for the arm target `p_AE` (m, arm
    /// frame): the height is `p_AE.y + h` (planar, Eq. 3.6) or `p_AE.z` (spatial, Eq. 3.17;
    /// the map measures it from the shoulder).
    ///
    /// # Errors
    /// [`MmError::Unreachable`] if no admissible ρ exists at that height;
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn bounds(&self, p_AE: &Vector3<f64>) -> Result<[f64; 2], MmError> {
        match self {
            ArmGeometry::Planar(map) => map.rho_bounds(p_AE.y + map.model().h()),
            ArmGeometry::Spatial(map) => map.rho1_bounds(p_AE.z),
        }
    }

    /// The manipulability band (m) of Eq. (4.6) at the height of `p_AE`.
    ///
    /// # Errors
    /// As [`ArmGeometry::bounds`].
    pub fn band(&self, p_AE: &Vector3<f64>) -> Result<[f64; 2], MmError> {
        match self {
            ArmGeometry::Planar(map) => map.manipulability_band(p_AE.y + map.model().h()),
            ArmGeometry::Spatial(map) => map.manipulability_band(p_AE.z),
        }
    }
}
