//! A wall's and the force sensor's rules live in one place each, `environment::Wall::new`
//! (finite point and normal, a non-zero normal, stiffness > 0, damping >= 0) and
//! `sensor::ForceSensor::new` (rate > 0, noise, drift and delay >= 0, finite bias); the
//! scenario reports their errors under the file's keys (`walls[0].stiffness`, not the
//! constructor's `wall.k_s`; `sensor.delay`, not `sensor.delay_s`). The file's magnitude
//! limits stay the scenario's.

use mm_sim::run::Simulation;
use mm_sim::scenario::{self, LoadedScenario};
use std::path::Path;

fn build_error<S: AsRef<str>>(replace: (&str, S)) -> String {
    let replace = (replace.0, replace.1.as_ref());
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5_13_wall_block.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(replace.0), "{}", replace.0);
    let text = text.replacen(replace.0, replace.1, 1);
    let s = match scenario::parse("fig.toml", &text) {
        Ok(s) => s,
        Err(e) => return e.to_string(),
    };
    let loaded = LoadedScenario {
        path: "fig.toml".into(),
        scenario: s,
        source: None,
        registry: mm_sim::registry::Registry::builtin(),
    };
    match Simulation::build(&loaded) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_wall_rule_is_reported_under_the_files_key() {
    let cases = [
        (
            ("normal = [1.0, 0.0, 0.0]", "normal = [0.0, 0.0, 0.0]"),
            "fig.toml: walls[0].normal: must be a non-zero vector, got 0",
        ),
        (
            ("stiffness = 1000.0", "stiffness = -5.0"),
            "fig.toml: walls[0].stiffness: must be finite and > 0, got -5",
        ),
        (
            ("stiffness = 1000.0", "stiffness = nan"),
            "fig.toml: walls[0].stiffness: must be finite and > 0, got NaN",
        ),
        (
            ("damping = 0.0", "damping = -1.0"),
            "fig.toml: walls[0].damping: must be finite and >= 0, got -1",
        ),
        (
            ("point = [12.0, 0.0, 0.0]", "point = [12.0, nan, 0.0]"),
            "fig.toml: walls[0].point[1]: must be finite",
        ),
        (
            ("normal = [1.0, 0.0, 0.0]", "normal = [nan, 0.0, 0.0]"),
            "fig.toml: walls[0].normal[0]: must be finite",
        ),
    ];
    for (edit, expected) in cases {
        assert_eq!(build_error(edit), expected, "{edit:?}");
    }
    // The file's magnitude limits are still the scenario's (at parse time): ±inf among them.
    let e = build_error(("point = [12.0, 0.0, 0.0]", "point = [12.0, inf, 0.0]"));
    assert!(
        e.contains("walls[0].point[1]: |inf| exceeds the limit"),
        "{e}"
    );
    let e = build_error(("stiffness = 1000.0", "stiffness = 1e300"));
    assert!(
        e.contains("walls[0].stiffness") && e.contains("exceeds the limit"),
        "{e}"
    );
    // And a valid wall builds.
    assert_eq!(build_error(("damping = 0.0", "damping = 2.0")), "");
}

#[test]
fn each_sensor_rule_is_reported_under_the_files_key() {
    let with_sensor = |table: &str| {
        (
            "[[walls]]",
            // A [sensor] table before the walls (the scenario has none).
            format!("[sensor]\n{table}\n\n[[walls]]"),
        )
    };
    let cases = [
        (
            "delay = -0.5",
            "fig.toml: sensor.delay: must be finite and >= 0, got -0.5",
        ),
        (
            "rate_hz = 0.0",
            "fig.toml: sensor.rate_hz: must be finite and > 0, got 0",
        ),
        (
            "noise_std = -1.0",
            "fig.toml: sensor.noise_std: must be finite and >= 0, got -1",
        ),
        (
            "noise_std = nan",
            "fig.toml: sensor.noise_std: must be finite and >= 0, got NaN",
        ),
        (
            "bias = [0.0, nan, 0.0]",
            "fig.toml: sensor.bias[1]: must be finite",
        ),
    ];
    for (table, expected) in cases {
        assert_eq!(build_error(with_sensor(table)), expected, "{table}");
    }
    assert_eq!(
        build_error(with_sensor("noise_std = 0.5\ndelay = 0.02")),
        ""
    );
}
