//! `mm-kinematics`: see the crate description.
//!
//! * [`algebra`]: spatial algebra (transforms, [angular; linear] motion/force vectors,
//!   spatial inertia) on static nalgebra types.
//! * [`tree`]: kinematic trees from URDF (`Model`, `Data`, FK, frame Jacobian, J̇v, IK).
//! * [`robots`]: built-in URDF robots (UR10, UR10 on a Ridgeback base).

pub mod algebra;
pub mod robots;
pub mod tree;

#[cfg(any(test, feature = "testing"))]
pub mod testing;
