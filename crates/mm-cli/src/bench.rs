//! `mm-sim bench MODEL [--ee FRAME] [--n N]`: median nanoseconds per call of each tree
//! algorithm on N random states, as one JSON object on stdout (`docs/inspect.md`):
//! `{"model", "nv", "fk_ns", "jacobian_ns", "rnea_ns", "crba_ns", "aba_ns",
//! "rnea_derivatives_ns", "aba_derivatives_ns", "control_step_ns"}`.
//! `mm-sim bench MODEL --latency [--n N]`: the latency distribution of N consecutive control
//! steps instead ([`mm_sim::latency`]).
//!
//! Method (the same as `benches/pinocchio/bench.cpp`, so the two compare): states are drawn
//! once (seeded): positions uniform in [−π, π], velocities, accelerations and torques
//! uniform in [−1, 1]. After a warm-up pass over min(N, 1000) states, the calls are timed
//! in chunks of 100 consecutive calls on different states (so the clock's own cost stays
//! below 1 %); the median over the chunks of the per-call time is reported.
//!
//! Limits: `1 ≤ N ≤` [`MAX_N`] (10⁷); at most [`MAX_STATE_VALUES`] numbers per state array
//! are drawn (8 MiB each): with `N · nv` above that, the N calls cycle through the first
//! `MAX_STATE_VALUES / nv` states (for the built-ins, `nv ≤ 9`, the default N = 100 000
//! states are all distinct). `control_step_ns` is timed on min(N, [`MAX_CONTROL_STATES`])
//! states.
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
    /// Number of timed calls (random states), 1 ..= 10⁷; with `--latency`: timed control
    /// steps (default 10⁶ there).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub n: Option<u64>,
    /// Print the latency distribution (p50, p99, p99.9, p99.99, max) of consecutive
    /// control steps of the model's thesis controller beside the machine's floor
    /// (`planar3`, `spatial6`, `ridgeback_ur10`).
    #[arg(long)]
    pub latency: bool,
}

/// Largest `--n`.
pub const MAX_N: u64 = 10_000_000;
/// Default `--n` of the algorithm timings.
pub const DEFAULT_N: u64 = 100_000;
/// Default `--n` of `--latency`.
pub const DEFAULT_LATENCY_N: u64 = 1_000_000;
/// Largest number of values drawn per state array (positions, velocities, accelerations,
/// torques): 2²⁰ (8 MiB each).
pub const MAX_STATE_VALUES: usize = 1 << 20;
/// Largest number of states of the `control_step_ns` timing.
pub const MAX_CONTROL_STATES: usize = 100_000;

/// Checks `--n` against `1 ..= MAX_N`.
///
/// # Errors
/// A message naming `--n`, the value and the limit.
pub fn check_n(n: u64) -> Result<usize, CliError> {
    if (1..=MAX_N).contains(&n) {
        Ok(n as usize)
    } else {
        Err(CliError::new(format!(
            "--n: {n} is outside the limits 1 ..= {MAX_N} (1e7)"
        )))
    }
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

/// Number of distinct states for `n` calls on a model with `nv` coordinates: `n`, capped
/// so that one state array holds at most [`MAX_STATE_VALUES`] numbers (at least 1 state).
fn distinct_states(n: usize, nv: usize) -> usize {
    n.min((MAX_STATE_VALUES / nv.max(1)).max(1))
}

/// Times the algorithms of `subject` with `n` calls each (see the module docs for the
/// states and the limits).
///
/// # Errors
/// `n` outside `1 ..= MAX_N`, or an algorithm error (which the random states never cause).
pub fn bench(subject: &Subject, n: usize) -> Result<BenchReport, CliError> {
    let n = check_n(n as u64)?;
    let model = subject.tree();
    let nv = model.nv();
    // Distinct states: memory bounded by MAX_STATE_VALUES per array whatever n and nv.
    let states = distinct_states(n, nv);
    let mut rng = Rng::seed_from_u64(SEED);
    let draw = |rng: &mut Rng, lo: f64, hi: f64| -> Vec<f64> {
        (0..states * nv).map(|_| rng.uniform(lo, hi)).collect()
    };
    let pi = std::f64::consts::PI;
    let qs = draw(&mut rng, -pi, pi);
    let vs = draw(&mut rng, -1.0, 1.0);
    let accs = draw(&mut rng, -1.0, 1.0);
    let taus = draw(&mut rng, -1.0, 1.0);
    let s = |i: usize| {
        let i = i % states;
        i * nv..(i + 1) * nv
    };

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
        control_step_ns: mm_sim::controllers::control_step_ns(
            &subject.name,
            n.min(MAX_CONTROL_STATES),
        )
        .map_err(err)?,
    })
}

/// Runs `mm-sim bench` (or `bench --latency`).
///
/// # Errors
/// See [`Subject::load`], [`bench`] and [`mm_sim::latency::latency`]; every message begins
/// with the `MODEL` argument.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let in_model = |e: CliError| e.in_model(&args.model);
    if args.latency {
        let n = check_n(args.n.unwrap_or(DEFAULT_LATENCY_N)).map_err(in_model)?;
        if args.ee.is_some() {
            return Err(CliError::new("--ee: not used by --latency").in_model(&args.model));
        }
        if !mm_sim::latency::LATENCY_MODELS.contains(&args.model.as_str()) {
            return Err(CliError::new(format!(
                "--latency: no thesis controller for this model (one of: {})",
                mm_sim::latency::LATENCY_MODELS.join(", ")
            ))
            .in_model(&args.model));
        }
        let report = mm_sim::latency::latency(&args.model, n)
            .map_err(|e| CliError::new(format!("--latency: {e}")).in_model(&args.model))?;
        return print_json(&report);
    }
    let n = check_n(args.n.unwrap_or(DEFAULT_N)).map_err(in_model)?;
    let subject = Subject::load(&args.model, args.ee.as_deref(), None)?;
    let report = bench(&subject, n).map_err(in_model)?;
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

    #[test]
    fn n_outside_the_limits_is_refused_naming_the_flag() {
        assert_eq!(check_n(1).unwrap(), 1);
        assert_eq!(check_n(MAX_N).unwrap(), MAX_N as usize);
        for bad in [0, MAX_N + 1, u64::MAX] {
            let e = check_n(bad).unwrap_err();
            assert!(e.0.starts_with("--n: ") && e.0.contains("1e7"), "{e}");
        }
    }

    #[test]
    fn states_cycle_when_n_times_nv_exceeds_the_state_budget() {
        assert_eq!(distinct_states(100_000, 9), 100_000);
        assert_eq!(distinct_states(10_000_000, 9), MAX_STATE_VALUES / 9);
        assert_eq!(distinct_states(10_000_000, 1000), MAX_STATE_VALUES / 1000);
        assert_eq!(distinct_states(5, 0), 5);
        // Even an absurd nv keeps one state.
        assert_eq!(distinct_states(5, MAX_STATE_VALUES * 2), 1);
        for (n, nv) in [(10_000_000, 9), (7, 1000), (1, 3)] {
            assert!(distinct_states(n, nv) * nv.max(1) <= MAX_STATE_VALUES.max(nv));
        }
    }
}
