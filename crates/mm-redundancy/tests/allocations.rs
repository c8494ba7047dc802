//! Every resolver except the clarabel-based ones allocates nothing per call after
//! construction (and one warm-up call); the QP resolvers' per-call allocations are measured
//! and bounded here (documented in `qp.rs`).
#![allow(non_snake_case)]

use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{Measurement, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::velocity_qp::VelocityQpConfig;
use mm_redundancy::{
    AccelerationResolver, Band, BaseMotion, BaseReference, Bypass, HeadingPolicy,
    IntegratingAccelerationResolver, IntegratingResolver, JointRange, Manipulability,
    ManipulabilityMeasure, ManipulabilityOptimum, ObjectiveSet, ObstacleClearance, PanCentring,
    PlanarAnalyticResolver, PlanarQpResolver, ProjectedAcceleration, ProjectedGradient, Quadratic,
    ReachCentring, ReducedGradient, RhoGeometry, RhoObjective, RhoQpContext, SmoothHandover,
    SpatialAnalyticResolver, SpatialQpResolver, TaskRows, TreeSplit, VelocityQp, VelocityResolver,
    WeightedPseudoInverse,
};
use nalgebra::{Matrix2, Vector2, Vector3};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

const Q: [f64; 6] = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];
const V: [f64; 6] = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1];

fn objectives() -> ObjectiveSet {
    let lo = [
        -3.0,
        -2.0,
        -3.0,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let hi = [3.0, 2.0, 3.0, f64::INFINITY, f64::INFINITY, f64::INFINITY];
    ObjectiveSet::new(6)
        .with(1.0, Manipulability::new(6))
        .unwrap()
        .with(0.5, JointRange::new(&lo, &hi).unwrap())
        .unwrap()
        .with(
            0.1,
            ObstacleClearance::new(SpatialModel::default(), &[Vector3::new(2.0, 1.0, 0.5)])
                .unwrap(),
        )
        .unwrap()
}

fn velocity_zero_alloc(r: &mut dyn VelocityResolver, name: &str) {
    let mut out = vec![0.0; r.nv()];
    let xd = vec![0.1; r.task_dim()];
    r.solve(&Q, &xd, &mut out).unwrap();
    let n = count_allocations(|| r.solve(&Q, &xd, &mut out).unwrap());
    assert_eq!(n, 0, "{name} allocated {n} times");
}

#[test]
fn velocity_and_acceleration_resolvers_allocate_nothing_per_call() {
    let task = TaskRows::position();
    let m = SpatialModel::default;
    velocity_zero_alloc(
        &mut WeightedPseudoInverse::new(m(), task, &[1.0; 6], 0.0).unwrap(),
        "pinv",
    );
    velocity_zero_alloc(
        &mut WeightedPseudoInverse::new(m(), task, &[1.0; 6], 0.05).unwrap(),
        "dls",
    );
    velocity_zero_alloc(
        &mut ProjectedGradient::new(m(), task, &[1.0; 6], 0.0, objectives(), 1.0).unwrap(),
        "projected gradient",
    );
    velocity_zero_alloc(
        &mut ReducedGradient::new(m(), task, &[0, 1, 2], objectives(), 1.0).unwrap(),
        "reduced gradient",
    );
    let mut acc =
        ProjectedAcceleration::new(m(), task, &[1.0; 6], 0.0, objectives(), 1.0, 2.0).unwrap();
    let mut out = [0.0; 6];
    acc.solve(&Q, &V, &[0.1, 0.2, 0.3], &mut out).unwrap();
    let n = count_allocations(|| acc.solve(&Q, &V, &[0.1, 0.2, 0.3], &mut out).unwrap());
    assert_eq!(n, 0, "acceleration level allocated {n} times");
}

fn resolve_zero_alloc(r: &mut dyn RedundancyResolver, reference: &Reference, name: &str) -> usize {
    let meas = Measurement::zeros(6, 6);
    let mut split = Split::default();
    r.resolve(0.0, 0.01, reference, &meas, &mut split).unwrap();
    let n = count_allocations(|| r.resolve(0.01, 0.01, reference, &meas, &mut split).unwrap());
    assert!(split.arm.p.iter().all(|x| x.is_finite()), "{name}");
    n
}

#[test]
fn active_set_velocity_qp_allocates_nothing_per_call() {
    let cfg = VelocityQpConfig {
        task_weight: 1e4,
        joint_weights: vec![1.0; 6],
        velocity_limits: vec![0.2; 6],
        acceleration_limits: vec![10.0; 6],
        dt: 0.01,
        k0: 1.0,
        backend: mm_redundancy::QpBackend::ActiveSet,
    };
    velocity_zero_alloc(
        &mut VelocityQp::new(
            SpatialModel::default(),
            TaskRows::position(),
            cfg,
            objectives(),
        )
        .unwrap(),
        "active-set velocity QP",
    );
}

#[test]
fn position_level_resolvers_allocate_nothing_per_call() {
    let pmap = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let pref = Reference::EndEffector(TaskReference {
        p: Vector3::new(6.0, 1.0, 0.0),
        v: Vector3::new(0.5, 0.1, 0.0),
        a: Vector3::zeros(),
    });
    let sref = Reference::EndEffector(TaskReference {
        p: Vector3::new(1.3, 0.4, 0.9),
        v: Vector3::new(0.2, 0.1, 0.05),
        a: Vector3::zeros(),
    });
    let sep = Reference::Separate {
        arm: TaskReference::at_rest(Vector3::new(0.8, 0.0, 0.9)),
        base: TaskReference::at_rest(Vector3::zeros()),
    };
    let cases: Vec<(Box<dyn RedundancyResolver>, &Reference, &str)> = vec![
        (
            Box::new(PlanarAnalyticResolver::new(
                pmap,
                BaseReference::LastPlanned,
                Band::Manipulability,
            )),
            &pref,
            "planar analytic",
        ),
        (
            Box::new(
                SpatialAnalyticResolver::new(
                    smap,
                    BaseReference::Measured,
                    HeadingPolicy::Free,
                    Band::Manipulability,
                )
                .unwrap(),
            ),
            &sref,
            "spatial analytic",
        ),
        (
            Box::new(
                SmoothHandover::new(
                    smap,
                    HeadingPolicy::Fixed(0.0),
                    Band::Manipulability,
                    0.1,
                    0.05,
                )
                .unwrap(),
            ),
            &sref,
            "smooth handover",
        ),
        (Box::new(Bypass), &sep, "bypass"),
        (
            Box::new(
                IntegratingResolver::new(
                    ProjectedGradient::new(
                        SpatialModel::default(),
                        TaskRows::position(),
                        &[1.0; 6],
                        0.0,
                        objectives(),
                        1.0,
                    )
                    .unwrap(),
                    smap,
                    10.0,
                )
                .unwrap(),
            ),
            &sref,
            "integrating projected gradient",
        ),
    ];
    for (mut r, reference, name) in cases {
        let n = resolve_zero_alloc(r.as_mut(), reference, name);
        assert_eq!(n, 0, "{name} allocated {n} times");
    }
}

#[test]
fn qp_resolvers_allocate_only_clarabels_per_solve_blocks() {
    // Measured fact, documented in qp.rs: clarabel allocates once per solve on a reused
    // solver (its internal timers); construction allocates much more.
    let pmap = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let pref = Reference::EndEffector(TaskReference::at_rest(Vector3::new(6.0, 1.0, 0.0)));
    let sref = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.3, 0.4, 0.9)));
    let mut p = PlanarQpResolver::thesis(pmap, BaseReference::Measured).unwrap();
    let mut s =
        SpatialQpResolver::thesis(smap, BaseReference::Measured, HeadingPolicy::Free).unwrap();
    let np = resolve_zero_alloc(&mut p, &pref, "planar qp");
    let ns = resolve_zero_alloc(&mut s, &sref, "spatial qp");
    let cfg = VelocityQpConfig {
        task_weight: 1e4,
        joint_weights: vec![1.0; 6],
        velocity_limits: vec![1.0; 6],
        acceleration_limits: vec![10.0; 6],
        dt: 0.01,
        k0: 0.0,
        backend: mm_redundancy::QpBackend::Clarabel,
    };
    let mut vq = VelocityQp::new(
        SpatialModel::default(),
        TaskRows::position(),
        cfg,
        ObjectiveSet::new(6),
    )
    .unwrap();
    let mut out = [0.0; 6];
    vq.solve(&Q, &[0.1, 0.0, 0.0], &mut out).unwrap();
    let nv = count_allocations(|| vq.solve(&Q, &[0.1, 0.0, 0.0], &mut out).unwrap());
    // Every thesis objective at once: still only clarabel's allocation.
    let mut pall = PlanarQpResolver::new(
        pmap,
        BaseReference::LastPlanned,
        Band::WorkspaceLimits,
        vec![
            Box::new(BaseMotion { weight: 1.0 }),
            Box::new(ManipulabilityOptimum { weight: 0.1 }),
            Box::new(ReachCentring { weight: 0.1 }),
            Box::new(ManipulabilityMeasure { weight: 0.1 }),
            Box::new(Quadratic {
                weight: 0.1,
                h: Matrix2::new(1.0, 0.0, 0.0, 0.0),
                c: Vector2::new(-0.5, 0.0),
            }),
        ],
        &[],
    )
    .unwrap();
    let mut sall = SpatialQpResolver::new(
        smap,
        BaseReference::LastPlanned,
        HeadingPolicy::Free,
        Band::WorkspaceLimits,
        vec![
            Box::new(BaseMotion { weight: 1.0 }),
            Box::new(ManipulabilityOptimum { weight: 0.1 }),
            Box::new(ReachCentring { weight: 0.1 }),
            Box::new(PanCentring {
                weight: 0.1,
                center: 0.2,
            }),
            Box::new(ManipulabilityMeasure { weight: 0.1 }),
            Box::new(Quadratic {
                weight: 0.1,
                h: Matrix2::identity(),
                c: Vector2::new(-0.5, 0.1),
            }),
        ],
        &[],
    )
    .unwrap();
    let npa = resolve_zero_alloc(&mut pall, &pref, "planar qp, all objectives");
    let nsa = resolve_zero_alloc(&mut sall, &sref, "spatial qp, all objectives");
    println!(
        "allocations per call: planar QP {np} ({npa} all objectives), spatial QP {ns} ({nsa}), \
         velocity QP {nv}"
    );
    // The planar QP is solved in closed form (its KKT solution): no allocation at all.
    assert_eq!((np, npa), (0, 0), "planar QP allocations");
    for n in [ns, nv, nsa] {
        assert!(n <= 1, "a QP call allocated {n} times");
    }
}

#[test]
fn rho_objectives_add_their_terms_without_allocating() {
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let z = 0.9;
    let ctx = RhoQpContext {
        geometry: RhoGeometry::Spatial(&smap),
        p_ee: Vector3::new(1.3, 0.4, z),
        x_bar: Vector2::new(0.8, 0.3),
        u: Vector2::new(0.8, 0.3).normalize(),
        theta: 0.1,
        height: z - smap.model().l1(),
        band: smap.manipulability_band(z).unwrap(),
        limits: smap.rho1_bounds(z).unwrap(),
        rho_opt: smap.rho1_opt(z).unwrap(),
    };
    let terms: Vec<Box<dyn RhoObjective>> = vec![
        Box::new(BaseMotion { weight: 1.0 }),
        Box::new(ManipulabilityOptimum { weight: 0.1 }),
        Box::new(ReachCentring { weight: 0.1 }),
        Box::new(PanCentring {
            weight: 0.1,
            center: 0.2,
        }),
        Box::new(ManipulabilityMeasure { weight: 0.1 }),
        Box::new(Quadratic {
            weight: 0.1,
            h: Matrix2::identity(),
            c: Vector2::new(-0.5, 0.1),
        }),
    ];
    let mut h = Matrix2::zeros();
    let mut c = Vector2::zeros();
    let n = count_allocations(|| {
        for t in &terms {
            t.add_terms(&ctx, &mut h, &mut c).unwrap();
        }
    });
    assert_eq!(n, 0, "objective terms allocated {n} times");
    assert!(h.determinant() > 0.0);
}

#[test]
fn integrating_resolvers_on_the_9dof_tree_and_at_acceleration_level_allocate_nothing() {
    let q0 = [
        0.0,
        0.0,
        0.0,
        0.0,
        -1.0,
        1.4,
        -1.97,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let mut tmeas = Measurement::zeros(9, 9);
    tmeas.joints.q.copy_from_slice(&q0);
    let mut smeas = Measurement::zeros(6, 6);
    smeas.joints.q.copy_from_slice(&Q);
    let reference = Reference::EndEffector(TaskReference {
        p: Vector3::new(1.3, 0.3, 0.9),
        v: Vector3::new(0.2, 0.1, 0.05),
        a: Vector3::new(0.1, 0.0, 0.0),
    });
    let tree = || mm_kinematics::MobileTree::ridgeback_ur10().unwrap();
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let pa = |m| {
        ProjectedAcceleration::new(
            m,
            TaskRows::position(),
            &[1.0; 9],
            0.0,
            ObjectiveSet::new(9),
            0.0,
            2.0,
        )
        .unwrap()
    };
    let cases: Vec<(Box<dyn RedundancyResolver>, &Measurement, &str)> = vec![
        (
            Box::new(
                IntegratingResolver::new(
                    WeightedPseudoInverse::new(tree(), TaskRows::position(), &[1.0; 9], 0.0)
                        .unwrap(),
                    TreeSplit::ridgeback_ur10().unwrap(),
                    10.0,
                )
                .unwrap(),
            ),
            &tmeas,
            "integrating pseudo-inverse on the tree",
        ),
        (
            Box::new(
                IntegratingAccelerationResolver::new(
                    pa(tree()),
                    TreeSplit::ridgeback_ur10().unwrap(),
                    25.0,
                    10.0,
                )
                .unwrap(),
            ),
            &tmeas,
            "integrating projected acceleration on the tree",
        ),
        (
            Box::new(
                IntegratingAccelerationResolver::new(
                    ProjectedAcceleration::new(
                        SpatialModel::default(),
                        TaskRows::position(),
                        &[1.0; 6],
                        0.0,
                        objectives(),
                        1.0,
                        2.0,
                    )
                    .unwrap(),
                    smap,
                    25.0,
                    10.0,
                )
                .unwrap(),
            ),
            &smeas,
            "integrating projected acceleration, spatial",
        ),
    ];
    for (mut r, meas, name) in cases {
        let mut split = Split::default();
        r.resolve(0.0, 0.01, &reference, meas, &mut split).unwrap();
        let n = count_allocations(|| r.resolve(0.01, 0.01, &reference, meas, &mut split).unwrap());
        assert_eq!(n, 0, "{name} allocated {n} times");
    }
}
