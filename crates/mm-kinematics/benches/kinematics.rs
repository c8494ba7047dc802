//! FK, frame Jacobian, J̇v, the frame acceleration derivatives and DLS IK of URDF trees: UR10, 9-DoF Ridgeback + UR10, and
//! serial chains of 6 to 60 joints.
//!
//! Every benchmark runs twice: with criterion's wall-clock measurement (groups `fk`, …)
//! and with the calling thread's CPU time (groups `cpu/fk`, …, `CLOCK_THREAD_CPUTIME_ID`),
//! which does not count the time the thread is descheduled — on a shared, loaded 2-core
//! machine that is the number that compares across runs.
#![allow(non_snake_case)]
// The CPU-time clock is read through libc (an FFI call); nothing else here is unsafe.
#![allow(unsafe_code)]

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::tree::{
    fk, fk_frame, frame_acceleration_derivatives, frame_jacobian, frame_jdot_v, solve_ik, Data,
    FrameDerivativesData, IkOptions, IkTarget, Model,
};
use std::fmt::Write as _;
use std::hint::black_box;

/// A serial chain of `n` revolute joints, axes cycling z, y, y, x, with offsets and rpy.
fn chain(n: usize) -> Model {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    let axes = ["0 0 1", "0 1 0", "0 1 0", "1 0 0"];
    for k in 1..=n {
        let _ = write!(
            s,
            "<link name=\"l{k}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\"/></inertial></link>\n\
             <joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
             <origin xyz=\"0.05 0.02 0.3\" rpy=\"0 0.1 0\"/><axis xyz=\"{}\"/></joint>\n",
            k - 1,
            axes[k % 4]
        );
    }
    s.push_str("</robot>\n");
    Model::from_urdf_str(&s, "chain.urdf").unwrap()
}

fn models() -> Vec<(String, Model)> {
    let mut v = vec![
        ("ur10".to_string(), ur10()),
        ("ridgeback_ur10".to_string(), ridgeback_ur10()),
    ];
    for n in [6, 12, 24, 60] {
        v.push((format!("chain{n}"), chain(n)));
    }
    v
}

/// `n` configurations with entries uniform in [-π, π) (deterministic).
fn random_states(nq: usize, n: usize) -> Vec<Vec<f64>> {
    let mut rng = mm_kinematics::testing::SplitMix::new(7);
    (0..n)
        .map(|_| {
            (0..nq)
                .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
                .collect()
        })
        .collect()
}

fn q_of(m: &Model) -> (Vec<f64>, Vec<f64>) {
    let q = (0..m.nq()).map(|k| 0.3 + 0.17 * k as f64).collect();
    let v = (0..m.nv()).map(|k| 0.5 - 0.11 * k as f64).collect();
    (q, v)
}

/// Thread CPU time in ns (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`).
struct ThreadCpu;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (d, unit) = if typical < 1e3 {
            (1.0, "ns")
        } else if typical < 1e6 {
            (1e3, "µs")
        } else {
            (1e6, "ms")
        };
        values.iter_mut().for_each(|v| *v /= d);
        unit
    }
    fn scale_throughputs(&self, _: f64, _: &Throughput, values: &mut [f64]) -> &'static str {
        values.iter_mut().for_each(|v| *v = 1e9 / *v);
        "elem/s"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

fn wall(c: &mut Criterion) {
    bench(c, "");
}

fn cpu(c: &mut Criterion<ThreadCpu>) {
    bench(c, "cpu/");
}

fn bench<M: Measurement>(c: &mut Criterion<M>, prefix: &str) {
    let mut g = c.benchmark_group(format!("{prefix}sin_cos"));
    let xs: Vec<f64> = (0..64).map(|k| -3.0 + 0.1 * k as f64).collect();
    g.bench_function("algebra_sin_cos_x64", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &x in black_box(&xs) {
                let (s, c) = mm_kinematics::algebra::sin_cos(x);
                acc += s * c;
            }
            acc
        })
    });
    g.bench_function("std_sin_cos_x64", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &x in black_box(&xs) {
                let (s, c) = x.sin_cos();
                acc += s * c;
            }
            acc
        })
    });
    g.finish();
    let ms = models();
    let mut g = c.benchmark_group(format!("{prefix}fk"));
    for (name, m) in &ms {
        let mut d = Data::new(m);
        let (q, _) = q_of(m);
        g.bench_with_input(BenchmarkId::from_parameter(name), &q, |b, q| {
            b.iter(|| {
                fk(m, &mut d, black_box(q)).unwrap();
            })
        });
    }
    g.finish();
    // As Pinocchio's comparison bench (benches/pinocchio/bench.cpp) does: a different
    // configuration on every call, cycling through 1024 precomputed random states.
    let mut g = c.benchmark_group(format!("{prefix}fk_states"));
    for (name, m) in ms.iter().take(2) {
        let mut d = Data::new(m);
        let states = random_states(m.nq(), 1024);
        let mut i = 0usize;
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                i = (i + 1) & 1023;
                fk(m, &mut d, black_box(&states[i])).unwrap();
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{prefix}frame_jacobian_states"));
    for (name, m) in ms.iter().take(2) {
        let mut d = Data::new(m);
        let states = random_states(m.nq(), 1024);
        let f = m.default_ee().unwrap();
        let mut i = 0usize;
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                i = (i + 1) & 1023;
                frame_jacobian(m, &mut d, black_box(&states[i]), f).unwrap()[(0, 0)]
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{prefix}fk_frame"));
    for (name, m) in &ms {
        let mut d = Data::new(m);
        let (q, _) = q_of(m);
        let f = m.default_ee().unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &q, |b, q| {
            b.iter(|| fk_frame(m, &mut d, black_box(q), f).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{prefix}frame_jacobian"));
    for (name, m) in &ms {
        let mut d = Data::new(m);
        let (q, _) = q_of(m);
        let f = m.default_ee().unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &q, |b, q| {
            b.iter(|| {
                frame_jacobian(m, &mut d, black_box(q), f).unwrap();
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{prefix}frame_jdot_v"));
    for (name, m) in &ms {
        let mut d = Data::new(m);
        let (q, v) = q_of(m);
        let f = m.default_ee().unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &q, |b, q| {
            b.iter(|| *frame_jdot_v(m, &mut d, black_box(q), black_box(&v), f).unwrap())
        });
    }
    g.finish();
    // FK, J, J v, J a + J̇ v and their ∂/∂q, ∂/∂v (O(depth²)).
    let mut g = c.benchmark_group(format!("{prefix}frame_acceleration_derivatives"));
    for (name, m) in &ms {
        let mut d = Data::new(m);
        let mut out = FrameDerivativesData::new(m);
        let (q, v) = q_of(m);
        let a: Vec<f64> = v.iter().map(|x| 2.0 * x - 0.1).collect();
        let f = m.default_ee().unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &q, |b, q| {
            b.iter(|| {
                frame_acceleration_derivatives(m, &mut d, &mut out, black_box(q), &v, &a, f)
                    .unwrap();
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group(format!("{prefix}ik_pose"));
    for (name, m) in ms.iter().take(2) {
        let mut d = Data::new(m);
        let (q, _) = q_of(m);
        let f = m.default_ee().unwrap();
        let X = fk_frame(m, &mut d, &q, f).unwrap();
        let start: Vec<f64> = q.iter().map(|x| x + 0.1).collect();
        let opts = IkOptions::default();
        g.bench_with_input(BenchmarkId::from_parameter(name), &start, |b, start| {
            let mut qq = start.clone();
            b.iter(|| {
                qq.copy_from_slice(start);
                solve_ik(m, &mut d, f, &IkTarget::Pose(X), &mut qq, &opts).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, wall);
criterion_group! {
    name = benches_cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = cpu
}
criterion_main!(benches, benches_cpu);
