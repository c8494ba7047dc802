//! [`Linearisation`]: `A = ∂F/∂x` and `B = ∂F/∂u` of the closed loop from the analytical
//! ABA/RNEA derivatives (see the parent module for the map and what is linearised how).

use super::{IdGains, LoopConfig, LoopState, NU};
use mm_core::na::{DMatrix, Matrix2, Matrix3, SMatrix, Vector2, Vector3};
use mm_core::{MmError, TaskReference};
use mm_dynamics::{aba_derivatives, rnea_derivatives, DerivativesData};
use mm_kinematics::rho::{values, EdgeJet};
use mm_kinematics::tree::{
    frame_acceleration_derivatives, Data as KinData, FrameDerivativesData, FrameId, Model,
};
use mm_kinematics::{PlanarInertials, PlanarModel};
use mm_redundancy::{BaseReference, PlanarAnalyticResolver};
use mm_sim::integrator::Method;

/// Which piece of the resolver's map is active at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplitBranch {
    /// ρ inside the band: the arm takes the EE reference, the base holds x̄_b.
    InBand,
    /// ρ at the lower band edge (the base follows).
    LowerEdge,
    /// ρ at the upper band edge.
    UpperEdge,
}

/// What [`Linearisation::jacobians`] found at the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointInfo {
    /// The resolver's branch.
    pub branch: SplitBranch,
    /// The commanded reach ρ, m.
    pub rho: f64,
    /// Whether [`Linearisation::b`] holds `B` (not on a band edge).
    pub has_b: bool,
    /// Number of physics substeps per period.
    pub substeps: usize,
}

/// Indices of the split vector `S = [p_AE,d (2), ṗ_AE,d (2), p̈_AE,d (2), x_b,d, ẋ_b,d, ẍ_b,d]`.
const AP: usize = 0;
const AV: usize = 2;
const AA: usize = 4;
const BP: usize = 6;
const BV: usize = 7;
const BA: usize = 8;

/// Seeds of the tangent: `[δq (3), δv (3), δx̄_b, δu (6)]`.
const NS: usize = 13;
const XB: usize = 6;
const U0: usize = 7;

type Tangent = SMatrix<f64, 3, NS>;

/// `(q̈, ∂q̈/∂q, ∂q̈/∂v, M⁻¹)` at one point, thesis order.
type PlantDerivatives = (Vector3<f64>, Matrix3<f64>, Matrix3<f64>, Matrix3<f64>);

/// The split and its derivatives.
struct SplitJet {
    s: [f64; 9],
    /// `∂S/∂x̄_b`.
    ds_dxb: [f64; 9],
    /// `∂S/∂u` (9 × 6).
    ds_du: SMatrix<f64, 9, NU>,
    /// The next x̄_b and its derivatives.
    xb_next_dxb: f64,
    xb_next_du: [f64; NU],
    branch: SplitBranch,
    rho: f64,
}

/// The linearisation of the closed loop (see the module docs).
#[derive(Debug, Clone)]
pub struct Linearisation {
    cfg: LoopConfig,
    tree: Model,
    /// Thesis coordinate `i` is tree coordinate `perm[i]`.
    perm: [usize; 3],
    deriv: DerivativesData,
    /// The end-effector frame of the tree and the buffers of its acceleration derivatives
    /// (`∂(J w)/∂q`, `∂(J̇ v)/∂q`, `∂(J̇ v)/∂v` of the task-space controller).
    ee: FrameId,
    kin: KinData,
    kin_deriv: FrameDerivativesData,
    resolver: PlanarAnalyticResolver,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

/// The URDF tree of the planar robot with geometry `model` and masses `p` (base-first:
/// prismatic `base_x_joint` along x, revolute `shoulder_joint` at `(d, h)` and
/// `elbow_joint` at `l1` along link 1, both about z; the robot moves in the x-y plane).
pub fn planar_urdf(model: &PlanarModel, p: &PlanarInertials) -> String {
    let (l1, l2, d, h) = (model.l1(), model.l2(), model.d(), model.h());
    let link = |name: &str, m: f64, c: f64, i: f64| {
        format!(
            r#"  <link name="{name}">
    <inertial>
      <origin xyz="{c} 0 0" rpy="0 0 0"/>
      <mass value="{m}"/>
      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>
    </inertial>
  </link>
"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str, x: f64, y: f64| {
        format!(
            r#"  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{x} {y} 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="1" velocity="1"/>
  </joint>
"#
        )
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="planar3_of_scenario">
  <link name="world"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000000" upper="1000000" effort="1" velocity="1"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="{m0}"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
{j1}{k1}{j2}{k2}  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee_link"/>
    <origin xyz="{l2} 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>
"#,
        m0 = p.m0,
        j1 = joint("shoulder_joint", "base_link", "link1", d, h),
        k1 = link("link1", p.m1, p.c1, p.i1),
        j2 = joint("elbow_joint", "link1", "link2", l1, 0.0),
        k2 = link("link2", p.m2, p.c2, p.i2),
    )
}

/// Number of physics substeps of a control period (the plant's rule).
pub fn substeps(dt: f64, physics_dt: f64) -> usize {
    ((dt / physics_dt) - 1e-9).ceil().max(1.0) as usize
}

/// Rotating link vectors of the two-link arm at `q`: `u_i = (cos φ_i, sin φ_i)`,
/// `n_i = (−sin φ_i, cos φ_i)` for `φ_1 = q1`, `φ_2 = q1 + q2`, scaled by `l_i`.
struct Links {
    u: [Vector2<f64>; 2],
    n: [Vector2<f64>; 2],
}

impl Links {
    fn of(model: &PlanarModel, q: &Vector3<f64>) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (model.l1(), model.l2());
        Self {
            u: [
                Vector2::new(l1 * c1, l1 * s1),
                Vector2::new(l2 * c12, l2 * s12),
            ],
            n: [
                Vector2::new(-l1 * s1, l1 * c1),
                Vector2::new(-l2 * s12, l2 * c12),
            ],
        }
    }

    /// Angular rates `Ω_i(w) = Σ_j ∂φ_i/∂q_j w_j`.
    fn rates(w: &Vector3<f64>) -> [f64; 2] {
        [w[0], w[0] + w[1]]
    }

    /// `J_A` (2 × 2, arm columns).
    fn jacobian(&self) -> Matrix2<f64> {
        let c0 = self.n[0] + self.n[1];
        Matrix2::new(c0.x, self.n[1].x, c0.y, self.n[1].y)
    }

    /// `J̇_A v = −Σ_i u_i Ω_i(v)²`.
    fn jdot_v(&self, v: &Vector3<f64>) -> Vector2<f64> {
        let o = Self::rates(v);
        -(self.u[0] * (o[0] * o[0]) + self.u[1] * (o[1] * o[1]))
    }
}

impl Linearisation {
    /// The linearisation of the loop `cfg` (builds the URDF tree of its robot).
    ///
    /// # Errors
    /// The tree does not build (invalid parameters).
    pub fn new(cfg: &LoopConfig) -> Result<Self, MmError> {
        let text = planar_urdf(&cfg.model, &cfg.inertials);
        let tree = Model::from_urdf_str(&text, "planar3 of the scenario")
            .map_err(|_| MmError::Unsupported("the planar parameters give no valid URDF tree"))?;
        let idx = |name: &str| -> Result<usize, MmError> {
            let id = tree
                .joint_id(name)
                .map_err(|_| MmError::Unsupported("planar tree joint missing"))?;
            Ok(tree.joint_body(id).idx_v())
        };
        let perm = [
            idx("shoulder_joint")?,
            idx("elbow_joint")?,
            idx("base_x_joint")?,
        ];
        let deriv = DerivativesData::with_gravity(&tree, Vector3::new(0.0, -cfg.gravity, 0.0))?;
        let ee = tree
            .frame_id("ee_link")
            .map_err(|_| MmError::Unsupported("planar tree frame ee_link missing"))?;
        let base_ref = if cfg.measured_base {
            BaseReference::Measured
        } else {
            BaseReference::LastPlanned
        };
        let nx = cfg.nx();
        let (kin, kin_deriv) = (KinData::new(&tree), FrameDerivativesData::new(&tree));
        Ok(Self {
            cfg: *cfg,
            resolver: PlanarAnalyticResolver::new(cfg.map, base_ref, cfg.band),
            tree,
            perm,
            deriv,
            ee,
            kin,
            kin_deriv,
            a: DMatrix::zeros(nx, nx),
            b: DMatrix::zeros(nx, NU),
        })
    }

    /// The loop's parameters.
    pub fn config(&self) -> &LoopConfig {
        &self.cfg
    }

    /// Replaces the motion controller's gains (for gain-margin studies).
    ///
    /// # Errors
    /// Negative or non-finite gains.
    pub fn set_gains(&mut self, gains: IdGains) -> Result<(), MmError> {
        for (name, g) in [
            ("arm_kp", gains.arm_kp),
            ("arm_kd", gains.arm_kd),
            ("base_kp", gains.base_kp),
            ("base_kd", gains.base_kd),
        ] {
            mm_core::validate::check_non_negative(name, g)?;
        }
        self.cfg.gains = gains;
        Ok(())
    }

    /// `A = ∂F/∂x` of the last [`jacobians`](Self::jacobians) (nx × nx, state order of the
    /// module docs).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// `B = ∂F/∂u` of the last [`jacobians`](Self::jacobians) (nx × 6), `None` on a band
    /// edge (see the module docs).
    pub fn b(&self, info: &PointInfo) -> Option<&DMatrix<f64>> {
        info.has_b.then_some(&self.b)
    }

    fn to_tree(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let mut t = Vector3::zeros();
        for i in 0..3 {
            t[self.perm[i]] = x[i];
        }
        t
    }

    fn vec_from_tree(&self, t: &[f64]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| t[self.perm[i]])
    }

    fn mat_from_tree(&self, t: &DMatrix<f64>) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| t[(self.perm[i], self.perm[j])])
    }

    /// The resolver's split at `(u, x̄_b)` and its derivatives (module docs).
    fn split(&self, r: &TaskReference, xb_bar: f64) -> Result<SplitJet, MmError> {
        mm_core::validate::check_finite("x̄_b", &[xb_bar])?;
        r.check_finite()?;
        let (x, y) = (r.p.x, r.p.y);
        let jets = self.resolver.interval_jet(y)?;
        let band = values(jets);
        let d = self.cfg.model.d();
        let free = x - d - xb_bar;
        let mut ds_du = SMatrix::<f64, 9, NU>::zeros();
        let mut ds_dxb = [0.0; 9];
        // Rows that are the same on every branch: p_AE,d,y = y − h, ṗ_AE,d,y, p̈_AE,d,y.
        ds_du[(AP + 1, 1)] = 1.0;
        ds_du[(AV + 1, 3)] = 1.0;
        ds_du[(AA + 1, 5)] = 1.0;
        let (rho, rho_d, rho_dd, branch, xb_next_dxb, mut xb_next_du) =
            if free < band[0] || free > band[1] {
                let upper = free > band[1];
                let EdgeJet { value: b, d1, d2 } = jets[usize::from(upper)];
                let (vy, ay) = (r.v.y, r.a.y);
                // ρ = b(y), ρ̇ = b′ ẏ, ρ̈ = b″ ẏ² + b′ ÿ; x_b = x − ρ − d. ∂ρ̈/∂y (needs b‴)
                // is left out: B is not reported on an edge.
                ds_du[(AP, 1)] = d1;
                ds_du[(AV, 1)] = d2 * vy;
                ds_du[(AV, 3)] = d1;
                ds_du[(AA, 3)] = 2.0 * d2 * vy;
                ds_du[(AA, 5)] = d1;
                ds_du[(BP, 0)] = 1.0;
                ds_du[(BP, 1)] = -d1;
                ds_du[(BV, 1)] = -d2 * vy;
                ds_du[(BV, 2)] = 1.0;
                ds_du[(BV, 3)] = -d1;
                ds_du[(BA, 3)] = -2.0 * d2 * vy;
                ds_du[(BA, 4)] = 1.0;
                ds_du[(BA, 5)] = -d1;
                let branch = if upper {
                    SplitBranch::UpperEdge
                } else {
                    SplitBranch::LowerEdge
                };
                let du = [1.0, -d1, 0.0, 0.0, 0.0, 0.0];
                (b, d1 * vy, d2 * vy * vy + d1 * ay, branch, 0.0, du)
            } else {
                // ρ = x − d − x̄_b: the arm takes the EE reference, the base holds x̄_b.
                ds_du[(AP, 0)] = 1.0;
                ds_du[(AV, 2)] = 1.0;
                ds_du[(AA, 4)] = 1.0;
                ds_dxb[AP] = -1.0;
                ds_dxb[BP] = 1.0;
                (free, r.v.x, r.a.x, SplitBranch::InBand, 1.0, [0.0; NU])
            };
        let p_AE = self.cfg.map.arm_target(&Vector2::new(x, y), rho)?;
        let x_b = self.cfg.map.base_of_rho(x, rho)?;
        if self.cfg.measured_base {
            xb_next_du = [0.0; NU];
        }
        Ok(SplitJet {
            s: [
                p_AE.x,
                p_AE.y,
                rho_d,
                r.v.y,
                rho_dd,
                r.a.y,
                x_b,
                r.v.x - rho_d,
                r.a.x - rho_dd,
            ],
            ds_dxb,
            ds_du,
            xb_next_dxb,
            xb_next_du,
            branch,
            rho,
        })
    }

    /// `(q̈, ∂q̈/∂q, ∂q̈/∂v, M⁻¹)` of the plant at `(q, v, τ)` (thesis order) by the ABA
    /// derivatives.
    fn forward(
        &mut self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Result<PlantDerivatives, MmError> {
        let (qt, vt, tt) = (self.to_tree(q), self.to_tree(v), self.to_tree(tau));
        aba_derivatives(
            &self.tree,
            &mut self.deriv,
            qt.as_slice(),
            vt.as_slice(),
            tt.as_slice(),
        )?;
        Ok((
            self.vec_from_tree(self.deriv.qdd().as_slice()),
            self.mat_from_tree(self.deriv.dqdd_dq()),
            self.mat_from_tree(self.deriv.dqdd_dv()),
            self.mat_from_tree(self.deriv.dqdd_dtau()),
        ))
    }

    /// Tangent of the stage derivative: `[dq̇; dq̈] = [dv; Aq dq + Av dv + M⁻¹ dτ]`.
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        tau: &Vector3<f64>,
        dq: &Tangent,
        dv: &Tangent,
        dtau: &Tangent,
    ) -> Result<(Vector3<f64>, Tangent), MmError> {
        let (a, aq, av, minv) = self.forward(q, v, tau)?;
        Ok((a, aq * dq + av * dv + minv * dtau))
    }

    /// Computes `A` (and `B` off the band edges) of the loop at state `x` under the
    /// reference `r` for the control period `dt` (s) with the configured gains. The state
    /// and input orders are those of the module docs.
    ///
    /// # Errors
    /// Non-finite inputs, `dt ≤ 0`, an unreachable reference height, a (near-)singular arm
    /// (the controller's damped least squares is not linearised), model errors.
    pub fn jacobians(
        &mut self,
        x: &LoopState,
        r: &TaskReference,
        dt: f64,
    ) -> Result<PointInfo, MmError> {
        mm_core::validate::check_positive("dt", dt)?;
        mm_core::validate::check_finite("q", x.q.as_slice())?;
        mm_core::validate::check_finite("v", x.v.as_slice())?;
        let measured = self.cfg.measured_base;
        let xb = if measured { x.q[2] } else { x.xb_bar };
        let sp = self.split(r, xb)?;
        let g = self.cfg.gains;
        let (q, v) = (x.q, x.v);

        // Controller: α and its derivatives (seeds [q, v, x̄_b, u]).
        let links = Links::of(&self.cfg.model, &q);
        let J = links.jacobian();
        let scale = J.amax().max(1.0);
        let det = J.determinant();
        let p1 = J[(0, 0)].abs().max(J[(1, 0)].abs());
        let pivot = if p1 > 0.0 {
            p1.min(det.abs() / p1) / scale
        } else {
            0.0
        };
        // The controller's LU threshold (below it: damped least squares).
        if pivot.is_nan() || pivot < 1e-6 {
            return Err(MmError::Singular {
                what: "linearisation: arm Jacobian (the controller would use damped least squares)",
                measure: pivot,
            });
        }
        let Jinv = J.try_inverse().ok_or(MmError::Singular {
            what: "linearisation: arm Jacobian",
            measure: det,
        })?;
        let p = links.u[0] + links.u[1];
        let jv = J * Vector2::new(v[0], v[1]);
        let jdv = links.jdot_v(&v);
        let s = &sp.s;
        let rhs = Vector2::new(
            s[AA] + g.arm_kp * (s[AP] - p.x) + g.arm_kd * (s[AV] - jv.x) - jdv.x,
            s[AA + 1] + g.arm_kp * (s[AP + 1] - p.y) + g.arm_kd * (s[AV + 1] - jv.y) - jdv.y,
        );
        let al = Jinv * rhs;
        let alpha = Vector3::new(
            al.x,
            al.y,
            s[BA] + g.base_kp * (s[BP] - q[2]) + g.base_kd * (s[BV] - v[2]),
        );
        // ∂α/∂seed (3 × NS). The arm rows of J_A α = b(q, v) − J̇_A v − … by the tree's
        // frame acceleration derivatives at (q, v, α): ∂(J v)/∂q (the K_D term),
        // ∂(J α + J̇ v)/∂q and ∂(J̇ v)/∂v, world x-y rows of the EE frame. The base column of
        // the tree is constant, so the arm blocks equal those of J_A; the base coordinate
        // moves none of the arm's task quantities (its columns are zero).
        let (qt, vt, at) = (self.to_tree(&q), self.to_tree(&v), self.to_tree(&alpha));
        frame_acceleration_derivatives(
            &self.tree,
            &mut self.kin,
            &mut self.kin_deriv,
            qt.as_slice(),
            vt.as_slice(),
            at.as_slice(),
            self.ee,
        )?;
        let (dnu_dq, dal_dq, dal_dv) = (
            self.kin_deriv.dvelocity_dq(),
            self.kin_deriv.dacceleration_dq(),
            self.kin_deriv.dacceleration_dv(),
        );
        let xy = |m: &DMatrix<f64>, c: usize| Vector2::new(m[(0, c)], m[(1, c)]);
        let mut dalpha = Tangent::zeros();
        for j in 0..2 {
            let c = self.perm[j];
            let jcol = J.column(j).into_owned();
            let drhs_q = -jcol * g.arm_kp - xy(dnu_dq, c) * g.arm_kd - xy(dal_dq, c);
            let da_q = Jinv * drhs_q;
            let drhs_v = -jcol * g.arm_kd - xy(dal_dv, c);
            let da_v = Jinv * drhs_v;
            for r in 0..2 {
                dalpha[(r, j)] = da_q[r];
                dalpha[(r, 3 + j)] = da_v[r];
            }
        }
        dalpha[(2, 2)] = -g.base_kp;
        dalpha[(2, 5)] = -g.base_kd;
        // ∂α/∂S (3 × 9), then through the split.
        let mut da_ds = SMatrix::<f64, 3, 9>::zeros();
        for c in 0..2 {
            let col = Jinv.column(c);
            for r in 0..2 {
                da_ds[(r, AP + c)] = col[r] * g.arm_kp;
                da_ds[(r, AV + c)] = col[r] * g.arm_kd;
                da_ds[(r, AA + c)] = col[r];
            }
        }
        da_ds[(2, BP)] = g.base_kp;
        da_ds[(2, BV)] = g.base_kd;
        da_ds[(2, BA)] = 1.0;
        let da_dxb = da_ds * SMatrix::<f64, 9, 1>::from_column_slice(&sp.ds_dxb);
        let da_du = da_ds * sp.ds_du;
        let xb_col = if measured { 2 } else { XB };
        for r in 0..3 {
            dalpha[(r, xb_col)] += da_dxb[r];
            for c in 0..NU {
                dalpha[(r, U0 + c)] = da_du[(r, c)];
            }
        }

        // τ = RNEA(q, v, α): dτ = ∂τ/∂q dq + ∂τ/∂v dv + M dα.
        rnea_derivatives(
            &self.tree,
            &mut self.deriv,
            qt.as_slice(),
            vt.as_slice(),
            at.as_slice(),
        )?;
        let tau = self.vec_from_tree(self.deriv.tau().as_slice());
        let dtau_dq = self.mat_from_tree(self.deriv.dtau_dq());
        let dtau_dv = self.mat_from_tree(self.deriv.dtau_dv());
        let m = self.mat_from_tree(self.deriv.dtau_da());
        let mut dtau = m * dalpha;
        for i in 0..3 {
            for j in 0..3 {
                dtau[(i, j)] += dtau_dq[(i, j)];
                dtau[(i, 3 + j)] += dtau_dv[(i, j)];
            }
        }

        // Plant: the integrator's stages with the tangent, τ held.
        let n = substeps(dt, self.cfg.physics_dt);
        let hs = dt / n as f64;
        let (mut qk, mut vk) = (q, v);
        let mut dq = Tangent::zeros();
        let mut dv = Tangent::zeros();
        for i in 0..3 {
            dq[(i, i)] = 1.0;
            dv[(i, 3 + i)] = 1.0;
        }
        for _ in 0..n {
            match self.cfg.method {
                Method::SemiImplicitEuler => {
                    let (a, da) = self.stage(&qk, &vk, &tau, &dq, &dv, &dtau)?;
                    vk += a * hs;
                    dv += da * hs;
                    qk += vk * hs;
                    dq += dv * hs;
                }
                Method::Rk4 => {
                    let (a1, da1) = self.stage(&qk, &vk, &tau, &dq, &dv, &dtau)?;
                    let (k1q, dk1q) = (vk, dv);
                    let c = 0.5 * hs;
                    let (q2, v2) = (qk + k1q * c, vk + a1 * c);
                    let (dq2, dv2) = (dq + dk1q * c, dv + da1 * c);
                    let (a2, da2) = self.stage(&q2, &v2, &tau, &dq2, &dv2, &dtau)?;
                    let (q3, v3) = (qk + v2 * c, vk + a2 * c);
                    let (dq3, dv3) = (dq + dv2 * c, dv + da2 * c);
                    let (a3, da3) = self.stage(&q3, &v3, &tau, &dq3, &dv3, &dtau)?;
                    let (q4, v4) = (qk + v3 * hs, vk + a3 * hs);
                    let (dq4, dv4) = (dq + dv3 * hs, dv + da3 * hs);
                    let (a4, da4) = self.stage(&q4, &v4, &tau, &dq4, &dv4, &dtau)?;
                    let h6 = hs / 6.0;
                    qk += (k1q + v2 * 2.0 + v3 * 2.0 + v4) * h6;
                    vk += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * h6;
                    dq += (dk1q + dv2 * 2.0 + dv3 * 2.0 + dv4) * h6;
                    dv += (da1 + da2 * 2.0 + da3 * 2.0 + da4) * h6;
                }
            }
        }

        // Assemble A (nx × nx) and B (nx × 6).
        let nx = self.cfg.nx();
        for i in 0..3 {
            for j in 0..nx {
                self.a[(i, j)] = dq[(i, j)];
                self.a[(3 + i, j)] = dv[(i, j)];
            }
            for c in 0..NU {
                self.b[(i, c)] = dq[(i, U0 + c)];
                self.b[(3 + i, c)] = dv[(i, U0 + c)];
            }
        }
        if !measured {
            for j in 0..6 {
                self.a[(6, j)] = 0.0;
            }
            self.a[(6, 6)] = sp.xb_next_dxb;
            for c in 0..NU {
                self.b[(6, c)] = sp.xb_next_du[c];
            }
        }
        let has_b = sp.branch == SplitBranch::InBand;
        Ok(PointInfo {
            branch: sp.branch,
            rho: sp.rho,
            has_b,
            substeps: n,
        })
    }
}
