//! `mm-sim bench MODEL [--ee FRAME] [--n N]`: median nanoseconds per call of each tree
//! algorithm on N random states, as one JSON object on stdout (`docs/inspect.md`):
//! `{"model", "nv", "fk_ns", "jacobian_ns", "rnea_ns", "crba_ns", "aba_ns",
//! "rnea_derivatives_ns", "aba_derivatives_ns", "control_step_ns"}`.
//!
//! Method (the same as `benches/pinocchio/bench.cpp`, so the two compare): N states are
//! drawn once (seeded): positions uniform in [−π, π], velocities, accelerations and torques
//! uniform in [−1, 1]. After a warm-up pass over min(N, 1000) states, the calls are timed
//! in chunks of 100 consecutive calls on different states (so the clock's own cost stays
//! below 1 %); the median over the chunks of the per-call time is reported.
//!
//! What is timed, always on the URDF tree of the model in tree coordinates (also for the
//! thesis models, whose closed forms are not what a rigid-body library computes):
//! `fk_ns` world placements of all bodies ([`mm_kinematics::tree::fk`]); `jacobian_ns`
//! FK + the EE frame Jacobian ([`mm_kinematics::tree::frame_jacobian`]); `rnea_ns`
//! inverse dynamics; `crba_ns` mass matrix; `aba_ns` forward dynamics;
//! `rnea_derivatives_ns` `∂τ/∂q`, `∂τ/∂v`, M ([`mm_dynamics::rnea_derivatives`]);
//! `aba_derivatives_ns` `∂q̈/∂q`, `∂q̈/∂v`, M⁻¹ ([`mm_dynamics::aba_derivatives`]). `control_step_ns`
//! is one full controller update with the thesis blocks ([`mm_sim::controllers`]) on
//! `planar3`, `spatial6` and `ridgeback_ur10`, `null` for other models.
//!
//! Build with `--release` before quoting numbers.

use super::subject::Subject;
use super::{print_json, CliError};
use mm_dynamics::{
    aba, aba_derivatives, crba, rnea, rnea_derivatives, DerivativesData, DynamicsData,
};
use mm_kinematics::tree::{fk, frame_jacobian, Data};
use mm_sim::rng::Rng;
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Arguments of `mm-sim bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// A built-in model (`mm-sim models` lists them) or the path of a URDF file.
    pub model: String,
    /// End-effector frame for the Jacobian: a link name (default: the model's EE).
    #[arg(long, value_name = "FRAME")]
    pub ee: Option<String>,
    /// Number of random states (≥ 1).
    #[arg(long, value_name = "N", default_value_t = 100_000)]
    pub n: usize,
}

/// The JSON object printed by `bench` (field order as in `docs/inspect.md`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    /// Model argument.
    pub model: String,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Median ns per FK call (all bodies).
    pub fk_ns: f64,
    /// Median ns per FK + frame Jacobian call.
    pub jacobian_ns: f64,
    /// Median ns per RNEA call.
    pub rnea_ns: f64,
    /// Median ns per CRBA call.
    pub crba_ns: f64,
    /// Median ns per ABA call.
    pub aba_ns: f64,
    /// Median ns per RNEA-derivatives call (`∂τ/∂q`, `∂τ/∂v`, M).
    pub rnea_derivatives_ns: f64,
    /// Median ns per ABA-derivatives call (`∂q̈/∂q`, `∂q̈/∂v`, M⁻¹).
    pub aba_derivatives_ns: f64,
    /// Median ns per full controller update; `None` (JSON `null`) if not available.
    pub control_step_ns: Option<f64>,
}

/// Calls per timed chunk.
pub const CHUNK: usize = 100;

/// Seed of the random states (fixed, so runs are comparable).
pub const SEED: u64 = 42;

/// Median over chunks of the per-call time of `call(i)`, i = state index, in ns.
fn median_ns<F: FnMut(usize) -> Result<(), CliError>>(
    n: usize,
    mut call: F,
) -> Result<f64, CliError> {
    for i in 0..n.min(1000) {
        call(i)?;
    }
    let chunk = CHUNK.min(n);
    let mut per_call = Vec::with_capacity(n / chunk + 1);
    let mut start = 0;
    while start + chunk <= n {
        let t0 = Instant::now();
        for i in start..start + chunk {
            call(i)?;
        }
        per_call.push(t0.elapsed().as_nanos() as f64 / chunk as f64);
        start += chunk;
    }
    per_call.sort_by(f64::total_cmp);
    Ok(per_call[per_call.len() / 2])
}

/// Times the algorithms of `subject` on `n` random states.
///
/// # Errors
/// `n == 0`, or an algorithm error (which the random states never cause).
pub fn bench(subject: &Subject, n: usize) -> Result<BenchReport, CliError> {
    if n == 0 {
        return Err(CliError::new("--n: must be at least 1"));
    }
    let model = subject.tree();
    let nv = model.nv();
    let mut rng = Rng::seed_from_u64(SEED);
    let draw = |rng: &mut Rng, lo: f64, hi: f64| -> Vec<f64> {
        (0..n * nv).map(|_| rng.uniform(lo, hi)).collect()
    };
    let pi = std::f64::consts::PI;
    let qs = draw(&mut rng, -pi, pi);
    let vs = draw(&mut rng, -1.0, 1.0);
    let accs = draw(&mut rng, -1.0, 1.0);
    let taus = draw(&mut rng, -1.0, 1.0);
    let s = |i: usize| i * nv..(i + 1) * nv;

    let mut kin = Data::new(model);
    let mut dynd = DynamicsData::with_gravity(model, subject.gravity)
        .map_err(|e| CliError::new(format!("--gravity: {e}")))?;
    let err = |e: mm_core::MmError| CliError::new(format!("bench: {e}"));
    let ee = subject.ee_frame;

    let fk_ns = median_ns(n, |i| {
        black_box(fk(model, &mut kin, &qs[s(i)]).map_err(err)?);
        Ok(())
    })?;
    let jacobian_ns = median_ns(n, |i| {
        black_box(frame_jacobian(model, &mut kin, &qs[s(i)], ee).map_err(err)?);
        Ok(())
    })?;
    let rnea_ns = median_ns(n, |i| {
        black_box(rnea(model, &mut dynd, &qs[s(i)], &vs[s(i)], &accs[s(i)]).map_err(err)?);
        Ok(())
    })?;
    let crba_ns = median_ns(n, |i| {
        black_box(crba(model, &mut dynd, &qs[s(i)]).map_err(err)?);
        Ok(())
    })?;
    let aba_ns = median_ns(n, |i| {
        black_box(aba(model, &mut dynd, &qs[s(i)], &vs[s(i)], &taus[s(i)]).map_err(err)?);
        Ok(())
    })?;
    let mut derd = DerivativesData::with_gravity(model, subject.gravity)
        .map_err(|e| CliError::new(format!("--gravity: {e}")))?;
    let rnea_derivatives_ns = median_ns(n, |i| {
        rnea_derivatives(model, &mut derd, &qs[s(i)], &vs[s(i)], &accs[s(i)]).map_err(err)?;
        black_box(derd.dtau_dq());
        Ok(())
    })?;
    let aba_derivatives_ns = median_ns(n, |i| {
        aba_derivatives(model, &mut derd, &qs[s(i)], &vs[s(i)], &taus[s(i)]).map_err(err)?;
        black_box(derd.dqdd_dq());
        Ok(())
    })?;
    Ok(BenchReport {
        model: subject.name.clone(),
        nv,
        fk_ns,
        jacobian_ns,
        rnea_ns,
        crba_ns,
        aba_ns,
        rnea_derivatives_ns,
        aba_derivatives_ns,
        control_step_ns: mm_sim::controllers::control_step_ns(&subject.name, n).map_err(err)?,
    })
}

/// Runs `mm-sim bench`.
///
/// # Errors
/// See [`Subject::load`] and [`bench`].
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let subject = Subject::load(&args.model, args.ee.as_deref(), None)?;
    let report = bench(&subject, args.n)?;
    print_json(&report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_chunks_is_positive_and_zero_states_is_an_error() {
        let s = Subject::load("planar3", None, None).unwrap();
        let r = bench(&s, 250).unwrap();
        for t in [
            r.fk_ns,
            r.jacobian_ns,
            r.rnea_ns,
            r.crba_ns,
            r.aba_ns,
            r.rnea_derivatives_ns,
            r.aba_derivatives_ns,
        ] {
            assert!(t.is_finite() && t >= 0.0);
        }
        assert_eq!(r.nv, 3);
        assert!(bench(&s, 0).is_err());
    }
}
