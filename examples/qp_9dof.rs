//! Drive the 9-DoF UR10 on a Ridgeback with a QP resolver: a velocity-level weighted QP
//! (clarabel) with the robot's joint speed limits (base 1.1 m/s, 2 rad/s; UR10 2.16-3.2
//! rad/s) and acceleration limits, closing the loop on the end-effector position
//! (closed-loop inverse kinematics) while the tool follows a 3 m line — longer than the
//! arm's reach, so the QP must move the base.
//!
//! `cargo run --example qp_9dof`

use mm_core::na::{Isometry3, Vector3};
use mm_core::{Kinematics, MmError};
use mm_kinematics::robots::ridgeback_ur10;
use mm_kinematics::tree::TreeKinematics;
use mm_redundancy::velocity_qp::{QpBackend, VelocityQpConfig};
use mm_redundancy::{ObjectiveSet, TaskRows, VelocityQp, VelocityResolver};

fn main() -> Result<(), MmError> {
    let dt = 0.008; // the UR10's 125 Hz real-time interface
    let v_max = vec![1.1, 1.1, 2.0, 2.16, 2.16, 3.15, 3.2, 3.2, 3.2];
    let cfg = VelocityQpConfig {
        task_weight: 1e4,
        // The base is heavier to move than the arm.
        joint_weights: vec![4.0, 4.0, 4.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        velocity_limits: v_max.clone(),
        acceleration_limits: vec![2.5, 2.5, 1.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0],
        dt,
        k0: 0.0,
        backend: QpBackend::Clarabel,
    };
    let mut qp = VelocityQp::new(
        TreeKinematics::with_ee_name(ridgeback_ur10(), "tool0")?,
        TaskRows::position(),
        cfg,
        ObjectiveSet::new(9),
    )?;
    let mut fk = TreeKinematics::with_ee_name(ridgeback_ur10(), "tool0")?;
    let mut q = vec![0.0, 0.0, 0.0, 0.0, -1.2, 1.6, -1.9, -1.57, 0.0];
    let mut x = Isometry3::identity();
    fk.ee_pose(&q, &mut x)?;
    let start = x.translation.vector;
    let (speed, length) = (0.3, 3.0);
    let (mut v, mut max_err, mut max_ratio) = (vec![0.0; 9], 0.0f64, 0.0f64);
    let steps = (length / speed / dt) as usize;
    let t0 = std::time::Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        let p_d = start + Vector3::new(speed * t, 0.0, 0.0);
        fk.ee_pose(&q, &mut x)?;
        let e = p_d - x.translation.vector;
        max_err = max_err.max(e.norm());
        let xdot = [speed + 5.0 * e.x, 5.0 * e.y, 5.0 * e.z];
        qp.solve(&q, &xdot, &mut v)?;
        for i in 0..9 {
            q[i] += v[i] * dt;
            max_ratio = max_ratio.max(v[i].abs() / v_max[i]);
        }
    }
    let per_call = t0.elapsed().as_secs_f64() / steps as f64;
    println!("9-DoF line of {length} m at {speed} m/s: max EE error {:.2} mm, base moved {:.3} m, peak |q̇|/q̇_max = {:.2}, {:.1} µs per QP step", max_err * 1e3, q[0], max_ratio, per_call * 1e6);
    Ok(())
}
