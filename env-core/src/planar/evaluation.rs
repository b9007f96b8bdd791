//! The planar model's equations of motion (Eqs. 6–13, docs/model.md §1): one evaluation at
//! (t, x) under the step's stick states and cavities — each pair's crank and linkage kinematics
//! and pad points, the ground contacts at T, Q and P (Eq. 8, docs/model.md §3–4) or, over
//! water, Eq. 14's forces on the pad (docs/model.md §5), the pad equation (Eq. 11) and the body's
//! M ẍ = Σ F_x, M ÿ = Σ F_y − M g with M = m_r + 4γm.

use super::model::{PlanarModel, LEGS_PER_PAIR, PAIRS, STATE_LEN};
use super::stick_slip::{Stick, StickStates};
use crate::dynamics::contact::{regularized_friction, FrictionMode};
use crate::dynamics::integrator::OdeSystem;
use crate::dynamics::leg_contact::{contact_points, point_force, point_stiffness, POINTS, TIP};
use crate::dynamics::water::Cavity;
use crate::math::{self, Real, Vec2};
use crate::model::linkage::LegKinematics;
use crate::model::terrain::Surface;
use std::cell::Cell;
use std::f64::consts::PI;

/// Everything one evaluation of the equations of motion yields.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Eval {
    pub(super) deriv: [Real; STATE_LEN],
    /// Ground force of each pair on the body (both legs) (N).
    pub(super) pair_force: [Vec2; PAIRS],
    /// Per point: in contact (normal force > 0).
    pub(super) touching: [[bool; POINTS]; PAIRS],
    /// Per point: world x and tangential velocity (m, m/s).
    pub(super) point_x: [[Real; POINTS]; PAIRS],
    pub(super) point_y: [[Real; POINTS]; PAIRS],
    pub(super) point_vx: [[Real; POINTS]; PAIRS],
    /// Per point: a stuck point whose required force exceeded μ_s F_n, with the sign of that force.
    pub(super) broke: [[Option<Real>; POINTS]; PAIRS],
    /// Undeflected pad direction φ of each pair (rad).
    pub(super) phi: [Real; PAIRS],
    /// Per pair: the pad is over water, and wet; Eq. 14's pressure on it (Pa).
    pub(super) over_water: [bool; PAIRS],
    pub(super) wet: [bool; PAIRS],
    pub(super) pressure: [Real; PAIRS],
    /// Vertical water force on all legs (N).
    pub(super) lift: Real,
    /// Submerged depth of the body box (m).
    pub(super) body_depth: Real,
}

/// One evaluation context: the model with the run's crank speed and the stick states of the step.
pub(super) struct Stepper<'a> {
    pub(super) model: &'a PlanarModel,
    pub(super) omega: Real,
    pub(super) crank_phase0: Real,
    pub(super) sticks: StickStates,
    pub(super) cavities: [Cavity; PAIRS],
    /// Set if a linkage evaluation failed (cannot happen for validated parameters).
    pub(super) failed: Cell<bool>,
}

impl OdeSystem<STATE_LEN> for Stepper<'_> {
    fn derivative(&self, t: Real, x: &[Real; STATE_LEN]) -> [Real; STATE_LEN] {
        self.eval(t, x).deriv
    }
}

impl Stepper<'_> {
    fn crank_angle(&self, pair: usize, t: Real) -> Real {
        self.crank_phase0 + pair as Real * PI - self.omega * t
    }

    pub(super) fn kinematics(&self, pair: usize, t: Real) -> LegKinematics {
        match self.model.linkage.eval(self.crank_angle(pair, t)) {
            Ok(k) => k,
            Err(_) => {
                self.failed.set(true);
                self.model.linkage.eval(0.0).expect("the linkage closes at θ2 = 0")
            }
        }
    }

    /// The equations of motion at (t, x) under the step's stick states.
    pub(super) fn eval(&self, t: Real, x: &[Real; STATE_LEN]) -> Eval {
        let m = self.model;
        let p = &m.params;
        let pad = &m.pad;
        let w = self.omega;
        let hip = Vec2::new(x[0], x[1] - p.h_com);
        let v_body = Vec2::new(x[2], x[3]);

        let mut out = Eval::default();
        let mut force = Vec2::zeros(); // on the body, all legs
        let mut pad_torque_free = [0.0; PAIRS]; // pad torque without stick forces (N m)
        let mut normal = [[0.0; POINTS]; PAIRS];
        let mut tangential = [[0.0; POINTS]; PAIRS];
        let mut stuck = [[false; POINTS]; PAIRS];
        // Horizontal acceleration of each point from everything but the body and θ̈_t (m/s²),
        // and its sensitivity to θ̈_t (m/rad), for the stick constraint.
        let mut acc0 = [[0.0; POINTS]; PAIRS];
        let mut c_tip = [0.0; PAIRS];
        let mut phis = [0.0; PAIRS];
        let mut water_torque = [0.0; PAIRS];
        let stiffness = point_stiffness(p);

        for j in 0..PAIRS {
            let k = self.kinematics(j, t);
            phis[j] = k.phi;
            let (theta, dtheta) = (x[4 + 2 * j], x[5 + 2 * j]);
            let dphi = -w * k.dphi;
            let pts = pad.points(hip + k.p, v_body - k.dp * w, k.phi, dphi, theta, dtheta);
            let points = contact_points(&pts);
            if m.terrain.surface_at(pts.p.0.x) == Surface::Water {
                // Over water (docs/model.md §5): no ground contact; drag, support and slap on the pad.
                let wf = m.water.pad_force(&pts, k.phi, dphi, theta, dtheta, self.cavities[j]);
                out.over_water[j] = true;
                out.wet[j] = wf.wet;
                out.pressure[j] = wf.pressure;
                out.lift += LEGS_PER_PAIR * wf.force.y;
                out.pair_force[j] = wf.force * LEGS_PER_PAIR;
                force += wf.force * LEGS_PER_PAIR;
                water_torque[j] = wf.torque_q;
            }
            for (i, &(pos, vel)) in points.iter().enumerate() {
                out.point_x[j][i] = pos.x;
                out.point_y[j][i] = pos.y;
                out.point_vx[j][i] = vel.x;
                if out.over_water[j] {
                    continue;
                }
                // The ground is the line y = 0: penetration −y, normal speed ẏ, sliding speed ẋ.
                let friction = |f_n: Real| match m.friction {
                    FrictionMode::Regularized => regularized_friction(f_n, vel.x, p.mu_k, p.v_s),
                    FrictionMode::Paper => match self.sticks[j][i] {
                        Stick::Stuck { .. } => {
                            stuck[j][i] = true;
                            0.0
                        }
                        Stick::Slipping { dir } => -p.mu_k * f_n * dir,
                        Stick::Free => -p.mu_k * f_n * vel.x.signum(),
                    },
                };
                let Some((f_n, f_t)) = point_force(-pos.y, vel.y, stiffness[i], p.contact_b, friction) else {
                    continue;
                };
                normal[j][i] = f_n;
                out.touching[j][i] = true;
                tangential[j][i] = f_t;
            }
            if m.friction == FrictionMode::Paper {
                // Relative accelerations (Eq. 10's terms): P̈ = ω² P″, φ̈ = ω² φ″.
                let ddp = k.ddp * (w * w);
                let ddphi = w * w * k.ddphi;
                let stub = (1.0 - pad.gamma) * pad.r_l;
                let link = pad.gamma * pad.r_l;
                let (s0, c0) = math::sin_cos(k.phi);
                let (s1, c1) = math::sin_cos(k.phi + theta);
                let acc_q = ddp.x + stub * (-ddphi * s0 - dphi * dphi * c0);
                acc0[j][2] = ddp.x;
                acc0[j][1] = acc_q;
                acc0[j][TIP] = acc_q + link * (-ddphi * s1 - math::powi(dphi + dtheta, 2) * c1);
                c_tip[j] = -link * s1;
            }
            let f_tip = Vec2::new(tangential[j][TIP], normal[j][TIP]);
            pad_torque_free[j] =
                pad.angular_accel(k.phi, theta, dtheta, f_tip) * pad.inertia_eff + water_torque[j];
            for i in 0..POINTS {
                force += Vec2::new(tangential[j][i], normal[j][i]) * LEGS_PER_PAIR;
            }
        }

        if m.friction == FrictionMode::Paper && stuck.iter().flatten().any(|&s| s) {
            self.solve_stick(
                &mut out,
                &mut stuck,
                &normal,
                &mut tangential,
                &acc0,
                &c_tip,
                &mut pad_torque_free,
                force,
            );
            force = (0..PAIRS).filter(|&j| out.over_water[j]).map(|j| out.pair_force[j]).sum();
            for j in 0..PAIRS {
                for i in 0..POINTS {
                    force += Vec2::new(tangential[j][i], normal[j][i]) * LEGS_PER_PAIR;
                }
            }
        }

        for j in 0..PAIRS {
            let f_tip_x = if stuck[j][TIP] { tangential[j][TIP] } else { 0.0 };
            let torque = pad_torque_free[j] + c_tip[j] * f_tip_x;
            out.phi[j] = phis[j];
            out.deriv[4 + 2 * j] = x[5 + 2 * j];
            out.deriv[5 + 2 * j] = torque / pad.inertia_eff;
            if !out.over_water[j] {
                out.pair_force[j] =
                    (0..POINTS).map(|i| Vec2::new(tangential[j][i], normal[j][i]) * LEGS_PER_PAIR).sum();
            }
        }
        if m.terrain.surface_at(x[0]) == Surface::Water {
            let (f, depth) = m.water.body_force(x[1], v_body);
            force += f;
            out.body_depth = depth;
        }
        out.deriv[0] = x[2];
        out.deriv[1] = x[3];
        out.deriv[2] = force.x / m.mass;
        out.deriv[3] = force.y / m.mass - p.gravity;
        out
    }
}
