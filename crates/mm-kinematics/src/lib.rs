//! `mm-kinematics`: see the crate description.
//!
//! * [`algebra`]: spatial algebra (transforms, [angular; linear] motion/force vectors,
//!   spatial inertia) on static nalgebra types.
//! * [`tree`]: kinematic trees from URDF (`Model`, `Data`, FK, frame Jacobian, J̇v, IK).
//! * [`robots`]: built-in URDF robots (UR10, UR10 on a Ridgeback base).
//! * [`planar`]: the thesis' planar 3-DoF model (§3.1.1), `q = [q1, q2, x_b]`.
//! * [`spatial`]: the thesis' spatial 6-DoF model (§3.2.1), `q = [q1, q2, q3, x_b, y_b, θ]`.
//! * [`analytic_ik`]: closed-form IK of the thesis' arms (elbow branches, workspace errors).
//! * [`rho`]: redundancy-parameter maps, bounds and the manipulability band (errata fixed).

pub mod algebra;
pub mod robots;
pub mod tree;
pub mod analytic_ik;
pub mod planar;
pub mod rho;
pub mod spatial;

pub use analytic_ik::Elbow;
pub use planar::{PlanarInertials, PlanarModel};
pub use rho::{PlanarRhoMap, RhoLimits, SpatialRhoMap};
pub use spatial::SpatialModel;

#[cfg(any(test, feature = "testing"))]
pub mod testing;
