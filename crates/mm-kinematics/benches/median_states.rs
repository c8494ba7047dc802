//! FK and frame-Jacobian timings with exactly the method of the Pinocchio reference bench
//! (`benches/pinocchio/bench.cpp` at the workspace root), for a side-by-side comparison:
//! N (default 100000) random states drawn once (entries uniform in [-π, π]), a warm-up pass
//! over 1000 of them, then the calls timed in chunks of 100 consecutive calls on different
//! states, and the median over chunks of the per-call time, in ns. One JSON line per model.
//!
//!     cargo bench -p mm-kinematics --bench median_states [-- --n N]
#![allow(non_snake_case)]

use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::SplitMix;
use mm_kinematics::tree::{fk, frame_jacobian, Data, Model};
use std::hint::black_box;
use std::time::Instant;

const CHUNK: usize = 100;

fn median_ns(n: usize, mut call: impl FnMut(usize)) -> f64 {
    for i in 0..n.min(1000) {
        call(i);
    }
    let mut per_call = Vec::with_capacity(n / CHUNK + 1);
    let mut start = 0;
    while start + CHUNK <= n {
        let t0 = Instant::now();
        for i in start..start + CHUNK {
            call(i);
        }
        per_call.push(t0.elapsed().as_nanos() as f64 / CHUNK as f64);
        start += CHUNK;
    }
    let mid = per_call.len() / 2;
    per_call.select_nth_unstable_by(mid, f64::total_cmp);
    per_call[mid]
}

fn run(name: &str, m: &Model, n: usize) {
    let mut rng = SplitMix::new(42);
    let states: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            (0..m.nq())
                .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
                .collect()
        })
        .collect();
    let ee = m.default_ee().expect("built-in models have an EE");
    let mut d = Data::new(m);
    let mut sink = 0.0;
    let fk_ns = median_ns(n, |i| {
        sink += fk(m, &mut d, black_box(&states[i])).unwrap()[m.nbodies() - 1]
            .translation
            .x;
    });
    let jacobian_ns = median_ns(n, |i| {
        sink += frame_jacobian(m, &mut d, black_box(&states[i]), ee).unwrap()[(0, 0)];
    });
    black_box(sink);
    println!(
        "{{\"model\":\"{name}\",\"nv\":{},\"fk_ns\":{fk_ns:.1},\"jacobian_ns\":{jacobian_ns:.1},\"library\":\"mm-kinematics\"}}",
        m.nv()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n = args
        .iter()
        .position(|a| a == "--n")
        .and_then(|k| args.get(k + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    run("ur10", &ur10(), n);
    run("ridgeback_ur10", &ridgeback_ur10(), n);
}
