//! Fuzz of the CLI's vector arguments (`mm-sim inspect MODEL --q … --v …`, `bench --n`):
//! random strings and numbers through the binary. Law: exit code 0 (accepted, the JSON
//! parses and holds no `null`) or 2 with one line on stderr naming the argument — never a
//! panic (exit 101), a hang or a crash.

use proptest::prelude::*;
use std::process::Command;

fn run(args: &[String]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| x.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("".to_string()),
        "[a-z ,;.-]{0,6}",
        (-10.0f64..10.0).prop_map(|x| format!("{x}")),
    ]
}

fn vector() -> impl Strategy<Value = String> {
    prop::collection::vec(number(), 0..12).prop_map(|v| v.join(","))
}

/// Regression (the README's test command failed by chance on this draw): an entry whose
/// square overflows was accepted and failed later as `dJ_v: the result is not finite`.
#[test]
fn inspect_entries_beyond_the_magnitude_bound_name_the_argument() {
    for (flag, value) in [
        ("--v", "2.04e254,0,0"),
        ("--q", "0,1.5e12,0"),
        ("--a", "0,0,-1e200"),
        ("--tau", "1e13,0,0"),
    ] {
        let args = ["inspect", "planar3", flag, value].map(String::from);
        let (code, _, err) = run(&args);
        assert_eq!(code, Some(2), "{flag} {value}: {err}");
        assert!(
            err.contains(flag) && err.contains("magnitude"),
            "{flag} {value}: {err}"
        );
    }
    let args = ["inspect", "planar3", "--v", "1e12,-1e12,1e12"].map(String::from);
    let (code, out, err) = run(&args);
    assert_eq!(code, Some(0), "{err}");
    assert!(!out.contains("null"), "{out}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn inspect_vector_arguments_are_accepted_or_rejected_by_name(
        which in 0usize..4,
        value in vector(),
        model in prop::sample::select(vec!["ur10", "planar3"]),
    ) {
        let flag = ["--q", "--v", "--a", "--tau"][which];
        let args = vec!["inspect".to_string(), model.to_string(), flag.to_string(), value.clone()];
        let (code, out, err) = run(&args);
        match code {
            Some(0) => {
                let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
                prop_assert!(!out.contains("null"), "null in {v}");
            }
            Some(2) => {
                prop_assert_eq!(err.trim_end().lines().count(), 1, "{}", err);
                prop_assert!(err.contains(flag), "{flag} {value:?}: {err}");
            }
            other => prop_assert!(false, "{flag} {value:?}: exit {other:?}, {err}"),
        }
    }

    #[test]
    fn bench_n_is_bounded(n in prop_oneof![Just("0".to_string()), Just("18446744073709551615".to_string()),
                                           Just("-1".to_string()), Just("1e9".to_string()), "[1-9][0-9]{8,24}"]) {
        let (code, _, err) = run(&["bench".into(), "planar3".into(), "--n".into(), n.clone()]);
        prop_assert_eq!(code, Some(2), "--n {}: {}", n, err);
        prop_assert!(err.contains("--n"), "{}", err);
    }
}
