//! The generic whole-body controller: the thesis' Fig. 4.6 as one typed diagram.
//!
//! ```text
//!  ControllerInput { reference, measurement }
//!        │                         measurement.force
//!        │                              │
//!        │                              ▼
//!        │                       ContactObserver (O) ──► ContactState { f_d, f_filtered }
//!        │                              │
//!        │                              ▼
//!        │                        ForceLaw (F) ──► p_f (m, in W)
//!        ▼                              │
//!  Composer::before_resolution (C) ◄────┤   (identity for the thesis' parallel composition)
//!        │                              │
//!        ▼                              │
//!  RedundancyResolver (R) ──► Split     │
//!        │                              │
//!        ▼                              │
//!  Composer::after_resolution (C) ◄─────┘   (Eq. 4.13-4.15)
//!        │
//!        ▼
//!  MotionController (M) ──► ActuatorCommand (τ, or q/v set-points)
//!                      uses f_filtered for the Jᵀ f feed-forward (Eq. 4.2)
//! ```
//!
//! The blocks are fields of [`Controller`], wired by type, not by name; each can be any
//! implementation of its trait, including `Box<dyn Trait>`. The resolver is bypassed by
//! passing [`Reference::Separate`] to a resolver that forwards it (thesis §4.4), and force
//! control is switched off with [`NoForceControl`].
//!
//! Real-time safe: `update` allocates nothing itself; it is allocation-free when every
//! block is (see each block's docs).

use crate::state::{ActuatorCommand, CommandKind, ContactState, Measurement, Reference, Split};
use crate::traits::{Composer, ContactObserver, ForceLaw, MotionController, RedundancyResolver};
use crate::MmError;
use nalgebra::Vector3;

/// What the controller receives each control period.
#[derive(Debug, Clone, Copy)]
pub struct ControllerInput<'a> {
    /// The reference to track.
    pub reference: &'a Reference,
    /// The latest measurement (joint state, base pose, force).
    pub measurement: &'a Measurement,
}

/// Everything the controller produced in one update: the command and the intermediate
/// signals of the diagram (for logging and plots).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerOutput {
    /// The actuator command.
    pub command: ActuatorCommand,
    /// The reference after [`Composer::before_resolution`].
    pub reference: Reference,
    /// The resolver's split before composition.
    pub split_resolved: Split,
    /// The split after composition with p_f (what the motion controller tracked).
    pub split: Split,
    /// The contact observer's output.
    pub contact: ContactState,
    /// The force law's position offset p_f, m, in W.
    pub p_f: Vector3<f64>,
}

impl ControllerOutput {
    /// Preallocated output for a model with `nq`, `nv` coordinates.
    pub fn new(kind: CommandKind, nq: usize, nv: usize) -> Self {
        Self {
            command: ActuatorCommand::zeros(kind, nq, nv),
            reference: Reference::EndEffector(Default::default()),
            split_resolved: Split::default(),
            split: Split::default(),
            contact: ContactState::default(),
            p_f: Vector3::zeros(),
        }
    }
}

/// The composed whole-body controller, generic over its five blocks.
#[derive(Debug)]
pub struct Controller<R, O, F, C, M> {
    /// Redundancy resolution.
    pub resolver: R,
    /// Contact observer.
    pub observer: O,
    /// Force law.
    pub force_law: F,
    /// Composition of the split with the force offset.
    pub composer: C,
    /// Motion controller.
    pub motion: M,
}

impl<R, O, F, C, M> Controller<R, O, F, C, M>
where
    R: RedundancyResolver,
    O: ContactObserver,
    F: ForceLaw,
    C: Composer,
    M: MotionController,
{
    /// Joins the five blocks.
    pub fn new(resolver: R, observer: O, force_law: F, composer: C, motion: M) -> Self {
        Self {
            resolver,
            observer,
            force_law,
            composer,
            motion,
        }
    }

    /// One control period: time `t` (s), period `dt` (s).
    ///
    /// # Errors
    /// The first error of any block (wrong sizes, NaN input, unreachable target, …); the
    /// output then holds the signals computed up to that block.
    pub fn update(
        &mut self,
        t: f64,
        dt: f64,
        input: &ControllerInput<'_>,
        out: &mut ControllerOutput,
    ) -> Result<(), MmError> {
        crate::validate::check_positive("dt", dt)?;
        let meas = input.measurement;
        self.observer
            .observe(t, dt, &meas.force, &mut out.contact)?;
        self.force_law.update(
            dt,
            &out.contact.f_desired,
            &out.contact.f_filtered,
            &mut out.p_f,
        )?;
        self.composer
            .before_resolution(input.reference, &out.p_f, &mut out.reference)?;
        self.resolver
            .resolve(t, dt, &out.reference, meas, &mut out.split_resolved)?;
        self.composer
            .after_resolution(&out.split_resolved, &out.p_f, &mut out.split)?;
        self.motion.update(
            t,
            dt,
            &out.split,
            meas,
            &out.contact.f_filtered,
            &mut out.command,
        )
    }

    /// Resets every block: resolver, observer, force law, composer and motion controller,
    /// in the order of the diagram.
    pub fn reset(&mut self) {
        self.resolver.reset();
        self.observer.reset();
        self.force_law.reset();
        self.composer.reset();
        self.motion.reset();
    }
}

/// Pure motion control: reports no contact, produces `p_f = 0` and composes nothing.
///
/// Implements [`ContactObserver`], [`ForceLaw`] and [`Composer`], so a position-only
/// controller is `Controller::new(resolver, NoForceControl, NoForceControl,
/// NoForceControl, motion)`. The filtered force it reports is the measured force, so the
/// `Jᵀ f` feed-forward still compensates a measured contact force.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoForceControl;

impl ContactObserver for NoForceControl {
    fn observe(
        &mut self,
        _t: f64,
        _dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError> {
        crate::validate::check_finite("f_measured", f_measured.as_slice())?;
        contact.in_contact = [false; 3];
        contact.f_filtered = *f_measured;
        contact.f_desired = Vector3::zeros();
        Ok(())
    }
    fn reset(&mut self) {}
}

impl ForceLaw for NoForceControl {
    fn update(
        &mut self,
        _dt: f64,
        _f_desired: &Vector3<f64>,
        _f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        *p_f = Vector3::zeros();
        Ok(())
    }
    fn reset(&mut self) {}
}

impl Composer for NoForceControl {
    fn before_resolution(
        &mut self,
        reference: &Reference,
        _p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError> {
        *out = *reference;
        Ok(())
    }
    fn after_resolution(
        &mut self,
        split: &Split,
        _p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError> {
        *out = *split;
        Ok(())
    }
    fn reset(&mut self) {}
}
