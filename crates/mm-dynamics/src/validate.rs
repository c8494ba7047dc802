//! Construction-time checks of a tree model for dynamics, with errors that name the joint
//! and link at fault.
//!
//! Loading a URDF already rejects masses and inertia tensors no rigid body has (negative or
//! non-finite mass, a tensor that is not positive semi-definite), naming the link. What a
//! valid URDF can still describe, and what only matters for dynamics, is a joint that
//! **moves no mass**: a prismatic joint whose child link and every link beyond it are
//! massless, or a revolute joint whose child link has no inertia about the joint axis
//! (massless, or a point mass on the axis) while no link beyond it has any inertia at
//! all. Then row and column of that joint in M(q) vanish at **every** configuration:
//! inverse dynamics is still defined, forward dynamics is not (thesis Eq. 2.17 cannot be
//! solved for q̈). [`check_model`] finds such joints; [`crate::TreeDynamics::new`] runs it.
//!
//! The check is conservative: it reports only joints whose M column is zero whatever `q`;
//! configurations where M is singular only at some `q` are reported at run time by the
//! forward-dynamics algorithms as [`MmError::Singular`].

#![allow(non_snake_case)]

use crate::data::Subspace;
use mm_core::MmError;
use mm_kinematics::tree::{Joint, Model};

/// Why a model cannot be used for dynamics (construction time; carries names, so unlike the
/// `Copy` [`MmError`] of the real-time calls it may allocate).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsModelError {
    /// A joint moves no mass, so the mass matrix is singular at every configuration.
    #[error(
        "joint '{joint}' moves no mass: its child link '{link}' has no {what} and no link \
         beyond it has any, so the mass matrix is singular at every configuration \
         (give one of these links an <inertial>)"
    )]
    NoMass {
        /// The joint (URDF joint name).
        joint: String,
        /// Its child link (URDF link name).
        link: String,
        /// What the child link lacks: `"mass"` (prismatic joint) or `"inertia about the
        /// joint axis"` (revolute joint).
        what: &'static str,
    },
    /// An invalid parameter that names no part of the model (gravity, permutation, …).
    #[error(transparent)]
    Invalid(#[from] MmError),
}

impl From<DynamicsModelError> for MmError {
    /// The `Copy` form, for callers with an [`MmError`] error path: the joint and link names
    /// are lost ([`DynamicsModelError::NoMass`] becomes [`MmError::Singular`] with measure 0).
    fn from(e: DynamicsModelError) -> Self {
        match e {
            DynamicsModelError::NoMass { .. } => MmError::Singular {
                what: "mass matrix: a joint moves no mass (mm_dynamics::check_model names it)",
                measure: 0.0,
            },
            DynamicsModelError::Invalid(e) => e,
        }
    }
}

/// Checks that every joint of `model` moves some mass (see the [module docs](self)).
///
/// For body `i` with joint subspace `S_i` (body frame) and inertia `I_i`, the own term
/// `S_iᵀ I_i S_i` is a configuration-independent lower bound of `M_ii(q)`; the joint is
/// reported if this term is ≤ 1e-12 × the scale `m_i (1 + |c_i|²) + tr I_c,i` of the body's
/// inertia and no body of its subtree (but itself) has mass (prismatic) or any inertia
/// (revolute) — then `M_ii(q) = S_iᵀ I_i S_i ≈ 0` for every `q`.
///
/// Cost: O(n) in the number of bodies; allocates (call it at construction, not in a loop).
///
/// # Errors
/// [`DynamicsModelError::NoMass`] for the first such joint in body order.
pub fn check_model(model: &Model) -> Result<(), DynamicsModelError> {
    let bodies = model.bodies();
    let n = bodies.len();
    // Whether some strict descendant of each body has mass / any inertia.
    let mut below_mass = vec![false; n];
    let mut below_inertia = vec![false; n];
    for i in (0..n).rev() {
        if let Some(p) = bodies[i].parent() {
            let I = bodies[i].inertia();
            let has_inertia = I.mass != 0.0 || I.rot_inertia_com.iter().any(|&x| x != 0.0);
            below_mass[p] |= below_mass[i] || I.mass != 0.0;
            below_inertia[p] |= below_inertia[i] || has_inertia;
        }
    }
    for (i, b) in bodies.iter().enumerate() {
        let I = b.inertia();
        let S = Subspace::of(b.joint()).motion(1.0);
        let own = S.dot(&I.act_motion(&S));
        let scale = I.mass * (1.0 + I.com.norm_squared()) + I.rot_inertia_com.trace();
        if own > 1e-12 * scale {
            continue;
        }
        let (moved_below, what) = match b.joint() {
            Joint::Prismatic { .. } => (below_mass[i], "mass"),
            _ => (below_inertia[i], "inertia about the joint axis"),
        };
        if !moved_below {
            return Err(DynamicsModelError::NoMass {
                joint: b.joint_name().to_string(),
                link: b.name().to_string(),
                what,
            });
        }
    }
    Ok(())
}
