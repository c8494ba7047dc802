//! Load-independent cost per call: runs each algorithm `CALLS` times (64 states cycled) in
//! its own non-inlined function, for `valgrind --tool=callgrind` to count the instructions
//! (`scripts/instructions.sh` runs it per model and prints instructions per call). Without valgrind it
//! is a plain program that runs in well under a second.
use mm_dynamics::{aba, coriolis_matrix, crba, forward_dynamics_crba, gravity, rnea, DynamicsData};
use mm_kinematics::tree::Model;
use std::hint::black_box;

mod common;

/// Calls per algorithm and model.
const CALLS: usize = 2000;

/// 64 states `(q, v, a)` of length `n` (deterministic).
fn states(n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = mm_kinematics::testing::SplitMix::new(11);
    (0..64)
        .map(|_| {
            let mut f = |s: f64| (0..n).map(|_| rng.uniform(-s, s)).collect::<Vec<f64>>();
            (f(3.0), f(2.0), f(5.0))
        })
        .collect()
}

macro_rules! runner {
    ($name:ident, |$m:ident, $d:ident, $s:ident| $call:expr) => {
        #[inline(never)]
        fn $name($m: &Model, $d: &mut DynamicsData, st: &[(Vec<f64>, Vec<f64>, Vec<f64>)]) -> f64 {
            let mut acc = 0.0;
            for k in 0..CALLS {
                let $s = &st[k & 63];
                acc += $call;
            }
            acc
        }
    };
}

runner!(run_rnea, |m, d, s| rnea(m, d, black_box(&s.0), &s.1, &s.2)
    .unwrap()[0]);
runner!(run_gravity, |m, d, s| gravity(m, d, black_box(&s.0))
    .unwrap()[0]);
runner!(run_crba, |m, d, s| crba(m, d, black_box(&s.0)).unwrap()
    [(0, 0)]);
runner!(run_coriolis_matrix, |m, d, s| coriolis_matrix(
    m,
    d,
    black_box(&s.0),
    &s.1
)
.unwrap()[(0, 0)]);
runner!(run_aba, |m, d, s| aba(m, d, black_box(&s.0), &s.1, &s.2)
    .unwrap()[0]);
runner!(run_forward_dynamics_crba, |m, d, s| {
    forward_dynamics_crba(m, d, black_box(&s.0), &s.1, &s.2).unwrap()[0]
});

fn main() {
    // `instructions MODEL` runs one model (planar3, ur10, ridgeback_ur10, chainN); no
    // argument: all of them. (Cargo's `--bench` flag, when present, is ignored.)
    let only: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with("--"));
    let mut total = 0.0;
    type Runner = fn(&Model, &mut DynamicsData, &[(Vec<f64>, Vec<f64>, Vec<f64>)]) -> f64;
    let runs: [(&str, Runner); 6] = [
        ("rnea", run_rnea),
        ("gravity", run_gravity),
        ("crba", run_crba),
        ("coriolis_matrix", run_coriolis_matrix),
        ("aba", run_aba),
        ("forward_dynamics_crba", run_forward_dynamics_crba),
    ];
    for (name, model) in common::models() {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let st = states(model.nv());
        let mut d = DynamicsData::new(&model);
        for (_, run) in runs {
            total += run(&model, &mut d, &st);
        }
    }
    println!("checksum {total:e} ({CALLS} calls per algorithm and model)");
}
