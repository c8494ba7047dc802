//! A user's own block kinds, registered exactly as the shipped ones, named in scenario text
//! and run: a force law of its own (a leaky integrator with a virtual spring) and a
//! resolver of its own (the thesis' analytic split, counting its calls). Law checked: the
//! steady wall force equals the closed form of the law, `k_w (K_S d0 + f_d) / (K_S + k_w)`.

use mm_sim::blocks::{BuildCtx, ModelCtx};
use mm_sim::mm_core::na::Vector3;
use mm_sim::mm_core::{ForceLaw, Measurement, MmError, RedundancyResolver, Reference, Split};
use mm_sim::mm_redundancy::{Band, BaseReference, PlanarAnalyticResolver};
use mm_sim::registry::{
    BlockKind, Built, ForceLawFamily, Registry, ResolverDeclared, ResolverFamily,
};
use mm_sim::run::Simulation;
use mm_sim::scenario::{self, LoadedScenario, ScenarioError};
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// `ṗ_f = k_i (f_d − f − K_S p_f)`, integrated per control step: at rest `K_S p_f = f_d − f`.
#[derive(Debug)]
struct LeakyIntegral {
    k_i: f64,
    k_s: f64,
    p_f: Vector3<f64>,
}

impl ForceLaw for LeakyIntegral {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        self.p_f += (f_desired - f_measured - self.p_f * self.k_s) * (self.k_i * dt);
        *p_f = self.p_f;
        Ok(())
    }
    fn reset(&mut self) {
        self.p_f = Vector3::zeros();
    }
}

/// The keys of `kind = "leaky_integral"`.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct LeakyIntegralConfig {
    /// Integral gain, m/(N·s).
    k_i: f64,
    /// Virtual spring K_S, N/m (default 0: a pure integrator).
    #[serde(default)]
    k_s: f64,
}

struct LeakyIntegralKind;

impl BlockKind for LeakyIntegralKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "leaky_integral";
    type Config = LeakyIntegralConfig;
    fn build(
        c: &LeakyIntegralConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        if !(c.k_i.is_finite() && c.k_i > 0.0) {
            return Err(ctx.invalid(&format!("{key}.k_i"), "must be finite and > 0"));
        }
        Ok(Built::new(LeakyIntegral {
            k_i: c.k_i,
            k_s: c.k_s,
            p_f: Vector3::zeros(),
        }))
    }
}

/// The thesis' planar analytic resolver, counting its calls.
#[derive(Debug)]
struct Counting {
    inner: PlanarAnalyticResolver,
    calls: Arc<AtomicUsize>,
}

impl RedundancyResolver for Counting {
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        self.inner.resolve(t, dt, reference, measurement, split)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

static CALLS: std::sync::OnceLock<Arc<AtomicUsize>> = std::sync::OnceLock::new();

/// The keys of `kind = "counting"`.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct CountingConfig {
    /// ρ_min, m (default: the model's).
    #[serde(default)]
    rho_min: Option<f64>,
}

struct CountingKind;

impl BlockKind for CountingKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "counting";
    type Config = CountingConfig;
    fn declare(c: &CountingConfig) -> ResolverDeclared {
        ResolverDeclared::rho(c.rho_min, None, None)
    }
    fn build(
        _: &CountingConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        let ModelCtx::Planar { map, .. } = ctx.model else {
            return Err(ctx.invalid(&format!("{key}.kind"), "needs model = \"planar3\""));
        };
        Ok(Built::new(Counting {
            inner: PlanarAnalyticResolver::new(
                *map,
                BaseReference::LastPlanned,
                Band::Manipulability,
            ),
            calls: CALLS.get_or_init(Default::default).clone(),
        }))
    }
}

fn registry() -> Registry {
    let mut r = Registry::builtin();
    r.add::<LeakyIntegralKind>().add::<CountingKind>();
    r
}

fn admittance_wall_text() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/blocks/admittance_wall.toml");
    std::fs::read_to_string(path).unwrap()
}

/// The shipped admittance scenario with the user's kinds in place of the shipped ones.
fn user_text() -> String {
    let text = admittance_wall_text();
    let law_start = text.find("[controller.force_law]").unwrap();
    let law_end = text.find("[controller.motion]").unwrap();
    let text = format!(
        "{}[controller.force_law]\nkind = \"leaky_integral\"\nk_i = 0.05\nk_s = 500.0\n\n{}",
        &text[..law_start],
        &text[law_end..]
    );
    text.replace(
        "[controller.resolver]\nkind = \"analytic\"",
        "[controller.resolver]\nkind = \"counting\"",
    )
}

#[test]
fn a_user_force_law_and_resolver_run_from_scenario_text_to_their_closed_form_force() {
    let text = user_text();
    let s = scenario::parse_with(&registry(), "user.toml", &text).unwrap();
    assert_eq!(s.controller.force_law.kind(), "leaky_integral");
    assert_eq!(s.controller.resolver.kind(), "counting");
    let c = s
        .controller
        .force_law
        .config::<LeakyIntegralKind>()
        .unwrap();
    assert_eq!((c.k_i, c.k_s), (0.05, 500.0));
    let loaded = LoadedScenario {
        path: PathBuf::from("user.toml"),
        scenario: s,
        source: Some(text),
        registry: registry(),
    };
    let mut sim = Simulation::build(&loaded).unwrap();
    let before = CALLS.get_or_init(Default::default).load(Ordering::Relaxed);
    let trace = sim.run(&mut |_| {}).unwrap();
    let calls = CALLS.get().unwrap().load(Ordering::Relaxed) - before;
    assert_eq!(
        calls,
        trace.len(),
        "the resolver runs once per control step"
    );
    let summary = mm_sim::output::summary::Summary::of("user", &trace);
    // K_S p_f = f_d − f and f = k_w (d0 + p_f)  ⇒  f = k_w (K_S d0 + f_d) / (K_S + k_w).
    let (k_w, k_s, d0, f_d) = (1000.0, 500.0, 0.005, 10.0);
    let expected = k_w * (k_s * d0 + f_d) / (k_s + k_w);
    let rel = (summary.force_final_n - expected).abs() / expected;
    assert!(rel < 1e-9, "{} vs {expected}", summary.force_final_n);
}

#[test]
fn user_kinds_nest_inside_shipped_kinds() {
    let text = user_text().replace(
        "[controller.force_law]\nkind = \"leaky_integral\"\nk_i = 0.05\nk_s = 500.0\n",
        "[controller.force_law]\nkind = \"hybrid\"\nselection = [true, false, false]\ninner = { kind = \"leaky_integral\", k_i = 0.05 }\n",
    );
    let s = scenario::parse_with(&registry(), "nested.toml", &text).unwrap();
    let hybrid = s
        .controller
        .force_law
        .config::<mm_sim::blocks::force_law::HybridKind>()
        .unwrap();
    assert_eq!(hybrid.inner.kind(), "leaky_integral");
    // The inner table's keys are checked by the user's configuration type, with the line.
    let bad = text.replace("k_i = 0.05 }", "k_i = 0.05, k_j = 1.0 }");
    let e = scenario::parse_with(&registry(), "nested.toml", &bad).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("unknown field `k_j`"), "{m}");
    assert!(matches!(e, ScenarioError::Parse { .. }), "{m}");
}

#[test]
fn a_scenario_naming_unregistered_kinds_lists_the_registered_ones_and_the_closest() {
    // The shipped registry does not know the user's kinds (the resolver table comes first).
    let e = scenario::parse("user.toml", &user_text())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown kind `counting`, expected one of `analytic`, `smooth`"),
        "{e}"
    );
    let law_only = user_text().replace("kind = \"counting\"", "kind = \"analytic\"");
    let e = scenario::parse("user.toml", &law_only)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown kind `leaky_integral`, expected one of `none`, `pi_decay`"),
        "{e}"
    );
    let typo = user_text().replace("\"leaky_integral\"", "\"leaky_integrall\"");
    let e = scenario::parse_with(&registry(), "typo.toml", &typo)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`leaky_integral`"), "{e}");
    assert!(e.contains("did you mean `leaky_integral`?"), "{e}");
    assert!(e.starts_with("typo.toml:"), "{e}");
    // The position of the error is the `kind` line of the table.
    let line = typo
        .lines()
        .position(|l| l.contains("leaky_integrall"))
        .unwrap()
        + 1;
    assert!(
        e.starts_with(&format!("typo.toml:{line}:")),
        "{e} (line {line})"
    );
}

#[test]
fn a_later_registration_replaces_a_kind_of_the_same_name() {
    struct OtherNone;
    impl BlockKind for OtherNone {
        type Family = ForceLawFamily;
        const KIND: &'static str = "none";
        type Config = LeakyIntegralConfig;
        fn build(
            c: &LeakyIntegralConfig,
            ctx: &BuildCtx<'_>,
            key: &str,
        ) -> Result<Built<ForceLawFamily>, ScenarioError> {
            LeakyIntegralKind::build(c, ctx, key)
        }
    }
    let mut r = Registry::builtin();
    let n = r.kinds::<ForceLawFamily>().len();
    r.add::<OtherNone>();
    assert_eq!(r.kinds::<ForceLawFamily>().len(), n);
    let text = admittance_wall_text().replace(
        "kind = \"admittance\"\nk_a = 1.0          # N·s²/m\nk_v = 100.0        # N·s/m\nk_s = 500.0        # N/m",
        "kind = \"none\"\nk_i = 0.05",
    );
    let s = scenario::parse_with(&r, "x.toml", &text).unwrap();
    assert!(s.controller.force_law.is::<OtherNone>());
    assert!(
        scenario::parse("x.toml", &text).is_err(),
        "the shipped `none` has no keys"
    );
}

/// `[logging]`: a top-level table a program adds.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct Logging {
    /// Log file.
    file: String,
    /// Lines per flush (default 1).
    #[serde(default = "one")]
    every: u32,
}

fn one() -> u32 {
    1
}

struct LoggingTable;

impl mm_sim::registry::TableKind for LoggingTable {
    const NAME: &'static str = "logging";
    type Config = Logging;
}

#[test]
fn a_registered_top_level_table_is_parsed_checked_and_in_the_schema() {
    let mut r = registry();
    r.add_table::<LoggingTable>();
    let text = format!("{}\n[logging]\nfile = \"run.log\"\n", user_text());
    let s = scenario::parse_with(&r, "t.toml", &text).unwrap();
    assert_eq!(
        s.extensions.get::<LoggingTable>(),
        Some(&Logging {
            file: "run.log".into(),
            every: 1
        })
    );
    // The core tables are unchanged by it.
    let core = scenario::parse_with(&registry(), "t.toml", &user_text()).unwrap();
    assert_eq!(s.controller, core.controller);
    assert!(core.extensions.get::<LoggingTable>().is_none());
    // Its unknown keys are errors with the file's line, as in every table.
    let bad = text.replace("file = \"run.log\"", "file = \"run.log\"\nevery_ = 2");
    let e = scenario::parse_with(&r, "t.toml", &bad).unwrap_err();
    let line = bad.lines().position(|l| l.starts_with("every_")).unwrap() + 1;
    assert!(
        e.to_string().starts_with(&format!("t.toml:{line}:"))
            && e.to_string().contains("unknown field `every_`"),
        "{e}"
    );
    // Without the registration it is an unknown top-level key.
    let e = scenario::parse_with(&registry(), "t.toml", &text).unwrap_err();
    assert!(e.to_string().contains("unknown field `logging`"), "{e}");
    // The schema of that registry describes it.
    let schema = r.scenario_schema();
    assert_eq!(
        schema["properties"]["logging"]["properties"]["file"]["description"],
        "Log file."
    );
    assert_eq!(r.table_names(), ["logging"]);
}
