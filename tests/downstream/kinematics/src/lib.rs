//! A small library written against mm-kinematics alone: every name comes from
//! `mm_kinematics::prelude` or the re-exported `mm_kinematics::{mm_core, nalgebra}`.

use mm_kinematics::prelude::*;

/// The position manipulability `sqrt(det(J_p J_pᵀ))` (m³/rad³ for revolute joints) of any
/// [`Kinematics`] at `q`, `J_p` the linear rows of `J_WE`.
///
/// # Errors
/// Any error of `kin` (bad `q`).
pub fn position_manipulability<K: Kinematics + ?Sized>(
    kin: &mut K,
    q: &[f64],
) -> Result<f64, MmError> {
    let mut j = DMatrix::zeros(6, kin.nv());
    kin.ee_jacobian(q, &mut j)?;
    let jp = j.rows(0, 3);
    let m: Matrix3<f64> = Matrix3::from_fn(|r, c| jp.row(r).dot(&jp.row(c)));
    Ok(m.determinant().max(0.0).sqrt())
}

/// Smallest singular value of the first `rows` rows (3: position, 6: pose) of frame
/// `frame`'s Jacobian at `q` (0 if `rows` exceeds the number of joints).
///
/// # Errors
/// Bad `q` or `frame`.
pub fn min_singular_value(
    model: &Model,
    frame: FrameId,
    q: &[f64],
    rows: usize,
) -> Result<f64, MmError> {
    let mut data = Data::new(model);
    let j = frame_jacobian(model, &mut data, q, frame)?;
    if model.nv() < rows {
        return Ok(0.0);
    }
    let sub: mm_kinematics::nalgebra::DMatrix<f64> = j.rows(0, rows).into_owned();
    Ok(sub.singular_values().min())
}

/// The kinematics of the link `ee` of URDF `text`, with the model shared in an `Arc`.
///
/// # Errors
/// The URDF error or the unknown-link error, as text.
pub fn tree_kinematics(text: &str, ee: &str) -> Result<TreeKinematics, String> {
    let model = Model::from_urdf_str(text, "downstream.urdf").map_err(|e| e.to_string())?;
    let model = std::sync::Arc::new(model);
    TreeKinematics::with_ee_name(model, ee).map_err(|e| e.to_string())
}

/// The error type every block of mm returns, through the re-exported crate.
pub type CoreError = mm_kinematics::mm_core::MmError;
