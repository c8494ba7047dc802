//! [`ContactGate`]: passes on the filtered force only on the axes an observer reports in
//! contact.
//!
//! With a drifting sensor (thesis §6.1.2: ±1 N on the real robot) the force reading is not
//! zero in free space; the gate zeroes it on every axis out of contact, so that neither the
//! force law nor the `Jᵀ f` feed-forward of Eq. (4.2) acts on the drift.
//!
//! Real-time safe: yes.

use mm_core::{ContactObserver, ContactState, MmError};
use nalgebra::Vector3;

/// Wraps a contact observer `O` and zeroes `f_filtered` on the axes not in contact.
#[derive(Debug, Clone)]
pub struct ContactGate<O>(pub O);

impl<O: ContactObserver> ContactObserver for ContactGate<O> {
    /// The inner observer's output with `f_filtered[i] = 0` where `!in_contact[i]`.
    ///
    /// # Errors
    /// The inner observer's errors (its output is then left as it wrote it).
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError> {
        self.0.observe(t, dt, f_measured, contact)?;
        for i in 0..3 {
            if !contact.in_contact[i] {
                contact.f_filtered[i] = 0.0;
            }
        }
        Ok(())
    }

    /// Forwarded to the inner observer.
    fn set_position_error(&mut self, e_we: &Vector3<f64>) {
        self.0.set_position_error(e_we);
    }

    fn reset(&mut self) {
        self.0.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ThresholdObserver, ThresholdObserverParams};

    #[test]
    fn gate_zeroes_the_force_only_on_axes_out_of_contact() {
        let inner = ThresholdObserver::new(ThresholdObserverParams {
            f_desired: Vector3::new(10.0, 0.0, 0.0),
            threshold: Vector3::repeat(2.0),
        })
        .unwrap();
        let mut gate = ContactGate(inner);
        let mut c = ContactState::default();
        // x in contact (5 N > 2 N), y a 1 N drift below the threshold.
        gate.observe(0.0, 0.01, &Vector3::new(5.0, 1.0, 0.0), &mut c)
            .unwrap();
        assert_eq!(c.in_contact, [true, false, false]);
        assert_eq!(c.f_filtered, Vector3::new(5.0, 0.0, 0.0));
        assert_eq!(c.f_desired, Vector3::new(10.0, 0.0, 0.0));
        assert!(gate
            .observe(0.01, 0.01, &Vector3::new(f64::NAN, 0.0, 0.0), &mut c)
            .is_err());
    }
}
