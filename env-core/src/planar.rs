//! The paper's planar model (docs/model.md §1): the body translates in x and y only, trot gait, each
//! diagonal pair of identical legs acting as one leg with doubled forces. Owns the state layout,
//! the equations of motion (Eqs. 6–13, superposed as M ẍ = Σ F_x, M ÿ = Σ F_y − M g with
//! M = m_r + 4γm), the stick/slip bookkeeping of the `paper` friction mode, and the run loop with
//! its summaries (distance per step, contact and double-support fractions, time to steady state).
//!
//! Decisions where the paper and docs/model.md are silent (also in the project README):
//! - Crank axes sit at (0, −h_COM) from the COM (the fore-aft hip offset l6/2 only shifts x and
//!   is irrelevant on level ground). Pair 0 (FL+HR) starts with its crank forward, θ2 = 0; pair 1
//!   half a turn later. Cranks turn clockwise, θ2 = θ20 − 2π f t.
//! - Each leg has three ground contact points: the pad tip T, the pseudo-pivot Q and the foot
//!   joint P (docs/model.md §3). Forces at T also bend the pad; forces at Q and P act on the body only.
//! - The run starts at rest, pads undeflected, with the lowest contact point touching the
//!   ground (plus `initial_clearance_m`).
//! - The step is the largest step ≤ `dt_s` that divides the crank period, so the Poincaré
//!   section (every T = 1/f) falls on steps exactly.
//! - A "step" for distance per step is one footfall of a pair: half a crank turn.
//! - Time to steady state: stroboscopic samples X_i = [y, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1] every
//!   crank period; each component's deviation from the final sample (mean of the last three) is
//!   divided by its largest deviation; the run is steady from the first sample after which every
//!   scaled deviation stays below 2 % (the paper's criterion in §IV-B).

use crate::dynamics::contact::{normal_energy, normal_force, regularized_friction, FrictionMode};
use crate::dynamics::integrator::{rk4_step_with_k1, OdeSystem};
use crate::dynamics::water::{Cavity, Water};
use crate::error::ModelError;
use crate::math::{Real, Vec2};
use crate::model::linkage::{LegKinematics, Linkage};
use crate::model::pad::Pad;
use crate::model::params::Params;
use crate::model::terrain::{Surface, Terrain};
use std::cell::Cell;
use std::f64::consts::{PI, TAU};

/// Number of leg pairs (the two diagonals of the trot).
pub const PAIRS: usize = 2;
/// Legs per pair: the pair's forces on the body are this many times one leg's.
pub const LEGS_PER_PAIR: Real = 2.0;
/// Contact points per leg: tip T, pseudo-pivot Q, joint P.
pub const POINTS: usize = 3;
/// Length of the state vector [x, y, ẋ, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1].
pub const STATE_LEN: usize = 4 + 2 * PAIRS;

/// Index of the tip among a leg's contact points.
const TIP: usize = 0;

/// Run options of the planar model.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarConfig {
    /// Crank (running) frequency ω_ru/2π (Hz); 0 holds the cranks still.
    pub running_freq_hz: Real,
    /// Simulated duration (s).
    pub duration_s: Real,
    /// Largest integration step (s) (default [`PlanarConfig::DEFAULT_DT_S`], from the
    /// convergence study in the README).
    pub dt_s: Real,
    /// Crank angle of pair 0 at t = 0 (rad, counter-clockwise from forward).
    pub crank_phase0: Real,
    /// Height of the lowest contact point above the ground at t = 0 (m).
    pub initial_clearance_m: Real,
    /// Initial pad deflections θ_t (rad).
    pub initial_theta_t: [Real; PAIRS],
    /// Keep every n-th step in the returned trajectory (summaries always use every step).
    pub record_every: usize,
}

impl PlanarConfig {
    /// Default largest step (s): the convergence study in the README.
    pub const DEFAULT_DT_S: Real = 2.0e-4;
}

impl Default for PlanarConfig {
    fn default() -> Self {
        Self {
            running_freq_hz: 3.0,
            duration_s: 2.0,
            dt_s: Self::DEFAULT_DT_S,
            crank_phase0: 0.0,
            initial_clearance_m: 0.0,
            initial_theta_t: [0.0; PAIRS],
            record_every: 1,
        }
    }
}

/// Contact state of one point in the `paper` friction mode (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum Stick {
    /// Not touching the ground.
    #[default]
    Free,
    /// Stuck at ground position `anchor` (m).
    Stuck { anchor: Real },
    /// Slipping in direction `dir` (±1); kinetic friction opposes it.
    Slipping { dir: Real },
}

type StickStates = [[Stick; POINTS]; PAIRS];

/// Everything one evaluation of the equations of motion yields.
#[derive(Debug, Clone, Copy, Default)]
struct Eval {
    deriv: [Real; STATE_LEN],
    /// Ground force of each pair on the body (both legs) (N).
    pair_force: [Vec2; PAIRS],
    /// Per point: in contact (normal force > 0).
    touching: [[bool; POINTS]; PAIRS],
    /// Per point: world x and tangential velocity (m, m/s).
    point_x: [[Real; POINTS]; PAIRS],
    point_y: [[Real; POINTS]; PAIRS],
    point_vx: [[Real; POINTS]; PAIRS],
    /// Per point: a stuck point whose required force exceeded μ_s F_n, with the sign of that force.
    broke: [[Option<Real>; POINTS]; PAIRS],
    /// Undeflected pad direction φ of each pair (rad).
    phi: [Real; PAIRS],
    /// Per pair: the pad is over water, and wet; Eq. 14's pressure on it (Pa).
    over_water: [bool; PAIRS],
    wet: [bool; PAIRS],
    pressure: [Real; PAIRS],
    /// Vertical water force on all legs (N).
    lift: Real,
    /// Submerged depth of the body box (m).
    body_depth: Real,
}

/// The planar robot: validated parameters and everything derived from them.
#[derive(Debug, Clone)]
pub struct PlanarModel {
    params: Params,
    linkage: Linkage,
    pad: Pad,
    friction: FrictionMode,
    mass: Real,
    terrain: Terrain,
    water: Water,
}

/// One evaluation context: the model with the run's crank speed and the stick states of the step.
struct Stepper<'a> {
    model: &'a PlanarModel,
    omega: Real,
    crank_phase0: Real,
    sticks: StickStates,
    cavities: [Cavity; PAIRS],
    /// Set if a linkage evaluation failed (cannot happen for validated parameters).
    failed: Cell<bool>,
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

    fn kinematics(&self, pair: usize, t: Real) -> LegKinematics {
        match self.model.linkage.eval(self.crank_angle(pair, t)) {
            Ok(k) => k,
            Err(_) => {
                self.failed.set(true);
                self.model.linkage.eval(0.0).expect("the linkage closes at θ2 = 0")
            }
        }
    }

    /// The equations of motion at (t, x) under the step's stick states.
    fn eval(&self, t: Real, x: &[Real; STATE_LEN]) -> Eval {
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

        for j in 0..PAIRS {
            let k = self.kinematics(j, t);
            phis[j] = k.phi;
            let (theta, dtheta) = (x[4 + 2 * j], x[5 + 2 * j]);
            let dphi = -w * k.dphi;
            let pts = pad.points(hip + k.p, v_body - k.dp * w, k.phi, dphi, theta, dtheta);
            let points = [pts.t, pts.q, pts.p];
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
                let stiffness = if i == TIP { p.contact_a } else { p.contact_a * p.joint_contact };
                let f_n = normal_force(-pos.y, vel.y, stiffness, p.contact_b);
                normal[j][i] = f_n;
                if f_n <= 0.0 {
                    continue;
                }
                out.touching[j][i] = true;
                tangential[j][i] = match m.friction {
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
            }
            if m.friction == FrictionMode::Paper {
                // Relative accelerations (Eq. 10's terms): P̈ = ω² P″, φ̈ = ω² φ″.
                let ddp = k.ddp * (w * w);
                let ddphi = w * w * k.ddphi;
                let stub = (1.0 - pad.gamma) * pad.r_l;
                let link = pad.gamma * pad.r_l;
                let (s0, c0) = k.phi.sin_cos();
                let (s1, c1) = (k.phi + theta).sin_cos();
                let acc_q = ddp.x + stub * (-ddphi * s0 - dphi * dphi * c0);
                acc0[j][2] = ddp.x;
                acc0[j][1] = acc_q;
                acc0[j][TIP] = acc_q + link * (-ddphi * s1 - (dphi + dtheta).powi(2) * c1);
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

    /// Tangential forces of the stuck points (the paper's Eq. 9 "static" branch generalised to
    /// several stuck points): each stuck point's horizontal acceleration is driven to
    /// a* = −2β v − β² (x − anchor) (zero once on its anchor), which is linear in the stick
    /// forces through the body (n F / M) and, for a tip, the pad (c F / 𝓘_eff). Points whose
    /// force would exceed μ_s F_n slip with μ_k F_n instead, and the rest is solved again.
    #[allow(clippy::too_many_arguments)]
    fn solve_stick(
        &self,
        out: &mut Eval,
        stuck: &mut [[bool; POINTS]; PAIRS],
        normal: &[[Real; POINTS]; PAIRS],
        tangential: &mut [[Real; POINTS]; PAIRS],
        acc0: &[[Real; POINTS]; PAIRS],
        c_tip: &[Real; PAIRS],
        torque_free: &mut [Real; PAIRS],
        force_free: Vec2,
    ) {
        const N: usize = PAIRS * POINTS;
        let m = self.model;
        let p = &m.params;
        let inertia = m.pad.inertia_eff;
        let beta = p.stick_rate;
        let mut f_other = force_free.x; // non-stick horizontal force on the body
        loop {
            let idx: Vec<(usize, usize)> = (0..PAIRS)
                .flat_map(|j| (0..POINTS).map(move |i| (j, i)))
                .filter(|&(j, i)| stuck[j][i])
                .collect();
            let n = idx.len();
            if n == 0 {
                return;
            }
            let mut a = [[0.0; N]; N];
            let mut rhs = [0.0; N];
            for (r, &(j, i)) in idx.iter().enumerate() {
                let anchor = match self.sticks[j][i] {
                    Stick::Stuck { anchor } => anchor,
                    _ => out.point_x[j][i],
                };
                let target = -2.0 * beta * out.point_vx[j][i] - beta * beta * (out.point_x[j][i] - anchor);
                let c_r = if i == TIP { c_tip[j] } else { 0.0 };
                rhs[r] = target - f_other / m.mass - acc0[j][i] - c_r * torque_free[j] / inertia;
                for (col, &(jj, ii)) in idx.iter().enumerate() {
                    a[r][col] = LEGS_PER_PAIR / m.mass;
                    if r == col {
                        // A small diagonal share makes rigidly coupled points (Q and P of one
                        // leg) share their load instead of leaving the system singular.
                        a[r][col] *= 1.0 + 1e-6;
                        if ii == TIP && jj == j {
                            a[r][col] += c_r * c_r / inertia;
                        }
                    }
                }
            }
            let f = solve_dense(&mut a, &mut rhs, n);
            // Break the point that exceeds its static limit the most, if any.
            let mut worst: Option<(usize, Real)> = None;
            for (r, &(j, i)) in idx.iter().enumerate() {
                let excess = f[r].abs() - p.mu_s * normal[j][i];
                if excess > 0.0 && worst.is_none_or(|(_, e)| excess > e) {
                    worst = Some((r, excess));
                }
            }
            match worst {
                None => {
                    for (r, &(j, i)) in idx.iter().enumerate() {
                        tangential[j][i] = f[r];
                    }
                    return;
                }
                Some((r, _)) => {
                    let (j, i) = idx[r];
                    let sign = f[r].signum();
                    stuck[j][i] = false;
                    out.broke[j][i] = Some(sign);
                    tangential[j][i] = p.mu_k * normal[j][i] * sign;
                    f_other += LEGS_PER_PAIR * tangential[j][i];
                    if i == TIP {
                        // A slipping tip's friction bends the pad like any other free force.
                        torque_free[j] += c_tip[j] * tangential[j][i];
                    }
                }
            }
        }
    }
}

/// Gaussian elimination with partial pivoting on the leading n×n block; returns the solution.
fn solve_dense<const N: usize>(a: &mut [[Real; N]; N], b: &mut [Real; N], n: usize) -> [Real; N] {
    for col in 0..n {
        let piv = (col..n).max_by(|&r, &s| a[r][col].abs().total_cmp(&a[s][col].abs())).unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        let d = a[col][col];
        for r in col + 1..n {
            let f = a[r][col] / d;
            let pivot_row = a[col];
            for (dst, src) in a[r][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *dst -= f * src;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for r in (0..n).rev() {
        let s: Real = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Summaries of a run, over its steady window (from the time to steady state, or from half the
/// duration when the run never settles, to the last whole crank period).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarSummary {
    /// Forward distance per step s (m), a step being one footfall of a pair (half a crank turn)
    /// (Fig. 9).
    pub distance_per_step_m: Real,
    /// Mean forward speed over the window (m/s).
    pub mean_speed_m_s: Real,
    /// Fraction of the window a pair is on the ground, averaged over the pairs.
    pub contact_fraction: Real,
    /// Fraction of the window both pairs are on the ground at once.
    pub double_support_fraction: Real,
    /// Time to steady state (s) by the 2 % criterion, or `None` if the run never settles.
    pub steady_state_time_s: Option<Real>,
    /// Start of the window the other summaries cover (s).
    pub window_start_s: Real,
    /// End of the window (s).
    pub window_end_s: Real,
    /// Largest |θ_t| over the run (rad).
    pub max_abs_theta_t: Real,
    /// Fraction of steps with |θ_t| beyond the PRBM's validity (60°) on some pad.
    pub prbm_exceeded_fraction: Real,
    /// Mean vertical water force on the legs over the window (N): the lift per cycle (0 on
    /// ground).
    pub mean_lift_n: Real,
    /// Peak pressure D of Eq. 14 on a pad per crank cycle, averaged over the window's cycles
    /// (Pa) (0 on ground): the load of Fig. 10.
    pub peak_pressure_pa: Real,
    /// When the body touched the water (s): the robot sank and the run ended there.
    pub sank_time_s: Option<Real>,
}

/// A simulated trajectory (one row per recorded step) and its summaries.
#[derive(Debug, Clone)]
pub struct PlanarRun {
    /// Integration step actually used (s).
    pub dt_s: Real,
    /// Steps per crank period (0 when the cranks are still).
    pub steps_per_period: usize,
    /// Time (s).
    pub t: Vec<Real>,
    /// State [x, y, ẋ, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1] (m, m/s, rad, rad/s).
    pub state: Vec<[Real; STATE_LEN]>,
    /// Crank angle θ2 of each pair (rad, unwrapped).
    pub crank_angle: Vec<[Real; PAIRS]>,
    /// Leg orientation θ_leg = π + φ of each pair (rad), the paper's abscissa of Figs. 6–7.
    pub leg_orientation: Vec<[Real; PAIRS]>,
    /// Contact angle θ_ct of each pair (rad) (Fig. 7).
    pub theta_ct: Vec<[Real; PAIRS]>,
    /// Horizontal ground force of each pair on the body (N).
    pub fx: Vec<[Real; PAIRS]>,
    /// Vertical ground force of each pair on the body (N).
    pub fy: Vec<[Real; PAIRS]>,
    /// Whether each pair touches the ground (or, over water, is wet).
    pub contact: Vec<[bool; PAIRS]>,
    /// Pressure D of Eq. 14 on each pair's pad (Pa; 0 out of water).
    pub pressure: Vec<[Real; PAIRS]>,
    /// Vertical water force on all legs (N).
    pub lift: Vec<Real>,
    /// Mechanical energy (J): body kinetic and potential, pad spring, pad weight and contact
    /// spring energy. Conserved with the cranks still and damping and friction off.
    pub energy: Vec<Real>,
    /// Summaries over the steady window.
    pub summary: PlanarSummary,
}

impl PlanarModel {
    /// A planar robot with `params` (validated) and the friction law `friction`.
    pub fn new(params: Params, friction: FrictionMode) -> Result<Self, ModelError> {
        params.validate()?;
        let linkage = Linkage::new(&params);
        let pad = Pad::new(&params);
        let mass = params.body_mass();
        let water = Water::new(&params);
        Ok(Self { params, linkage, pad, friction, mass, terrain: Terrain::default(), water })
    }

    /// The same robot on `terrain` (default: ground everywhere).
    #[must_use]
    pub fn with_terrain(mut self, terrain: Terrain) -> Self {
        self.terrain = terrain;
        self
    }

    /// The terrain the robot runs on.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The model's parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The ground's friction law.
    pub fn friction(&self) -> FrictionMode {
        self.friction
    }

    /// The leg linkage.
    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    /// The footpad.
    pub fn pad(&self) -> &Pad {
        &self.pad
    }

    /// Body mass M = m_r + 4γm (kg).
    pub fn mass(&self) -> Real {
        self.mass
    }

    fn stepper(&self, config: &PlanarConfig) -> Stepper<'_> {
        Stepper {
            model: self,
            omega: TAU * config.running_freq_hz,
            crank_phase0: config.crank_phase0,
            sticks: [[Stick::Free; POINTS]; PAIRS],
            cavities: [Cavity::Dry; PAIRS],
            failed: Cell::new(false),
        }
    }

    fn check(config: &PlanarConfig) -> Result<(), ModelError> {
        let c = config;
        let bad = |name: &str, v: Real, why: &str| Err(ModelError::option(name, v, why));
        if !(c.running_freq_hz.is_finite() && c.running_freq_hz >= 0.0) {
            return bad("running_freq_hz", c.running_freq_hz, "must be finite and >= 0");
        }
        if !(c.duration_s.is_finite() && c.duration_s > 0.0) {
            return bad("duration_s", c.duration_s, "must be finite and > 0");
        }
        if !(c.dt_s.is_finite() && c.dt_s > 0.0 && c.dt_s <= 1e-2) {
            return bad("dt_s", c.dt_s, "must be in (0, 0.01] s");
        }
        if !c.crank_phase0.is_finite() {
            return bad("crank_phase0", c.crank_phase0, "must be finite");
        }
        if !(c.initial_clearance_m.is_finite() && c.initial_clearance_m >= 0.0) {
            return bad("initial_clearance_m", c.initial_clearance_m, "must be finite and >= 0");
        }
        for &th in &c.initial_theta_t {
            if !(th.is_finite() && th.abs() < PI) {
                return bad("initial_theta_t", th, "must be finite with |θ_t| < π");
            }
        }
        if c.record_every == 0 {
            return bad("record_every", 0.0, "must be >= 1");
        }
        let steps = c.duration_s / c.dt_s;
        if steps > 5.0e8 {
            return bad("duration_s", c.duration_s, "needs more than 5e8 steps at this dt_s");
        }
        Ok(())
    }

    /// The step actually used for `config` and the steps per crank period (0 if still): the
    /// largest step ≤ `dt_s` that divides the period 1/f.
    pub fn step_size(config: &PlanarConfig) -> (Real, usize) {
        if config.running_freq_hz > 0.0 {
            let period = 1.0 / config.running_freq_hz;
            let spp = (period / config.dt_s - 1e-9).ceil().max(1.0) as usize;
            (period / spp as Real, spp)
        } else {
            (config.dt_s, 0)
        }
    }

    /// The state at t = 0: at rest, pads at `initial_theta_t`, the lowest contact point
    /// `initial_clearance_m` above the ground.
    pub fn initial_state(&self, config: &PlanarConfig) -> Result<[Real; STATE_LEN], ModelError> {
        Self::check(config)?;
        let stepper = self.stepper(config);
        let mut lowest = Real::INFINITY;
        for j in 0..PAIRS {
            let k = stepper.kinematics(j, 0.0);
            let th = config.initial_theta_t[j];
            let pts = self.pad.points(k.p, Vec2::zeros(), k.phi, 0.0, th, 0.0);
            lowest = lowest.min(pts.t.0.y).min(pts.q.0.y).min(pts.p.0.y);
        }
        let y0 = config.initial_clearance_m + self.params.h_com - lowest;
        let [a, b] = config.initial_theta_t;
        Ok([0.0, y0, 0.0, 0.0, a, 0.0, b, 0.0])
    }

    /// The state at each Poincaré section (every crank period, from t = 0) over `periods` periods
    /// started from `x0`: `periods + 1` states, the first being `x0`. The stroboscopic map
    /// P of the paper's Eq. 18 is `sections(config, x0, 1)[1]` (for `regularized` friction;
    /// in the `paper` mode the stick states also carry over, so only longer runs are meaningful).
    /// Needs `running_freq_hz > 0`.
    pub fn sections(
        &self,
        config: &PlanarConfig,
        x0: [Real; STATE_LEN],
        periods: usize,
    ) -> Result<Vec<[Real; STATE_LEN]>, ModelError> {
        let (_, spp) = Self::step_size(config);
        if spp == 0 {
            return Err(ModelError::option("running_freq_hz", 0.0, "sections need a turning crank (> 0)"));
        }
        let mut out = Vec::with_capacity(periods + 1);
        let mut step = 0usize;
        self.integrate(config, x0, periods * spp, |_, x, _| {
            if step.is_multiple_of(spp) {
                out.push(*x);
            }
            step += 1;
            true
        })?;
        Ok(out)
    }

    /// The integration loop shared by every kind of run: `n_steps` RK4 steps from `x0` at t = 0,
    /// calling `visit(t, x, forces)` at each step's start and at the end. Returns the final state.
    fn integrate(
        &self,
        config: &PlanarConfig,
        x0: [Real; STATE_LEN],
        n_steps: usize,
        mut visit: impl FnMut(Real, &[Real; STATE_LEN], &Eval) -> bool,
    ) -> Result<[Real; STATE_LEN], ModelError> {
        Self::check(config)?;
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::option("x0", x0[i], "initial state must be finite"));
        }
        let (dt, _) = Self::step_size(config);
        let mut stepper = self.stepper(config);
        let mut x = x0;
        for step in 0..=n_steps {
            let t = step as Real * dt;
            let mut ev = stepper.eval(t, &x);
            let mut changed = self.friction == FrictionMode::Paper && update_sticks(&mut stepper.sticks, &ev);
            for (cavity, &wet) in stepper.cavities.iter_mut().zip(&ev.wet) {
                let next = cavity.advance(wet, t, self.water.t_seal);
                changed |= next != *cavity;
                *cavity = next;
            }
            if changed {
                ev = stepper.eval(t, &x);
            }
            if !visit(t, &x, &ev) || step == n_steps {
                break;
            }
            x = rk4_step_with_k1(&stepper, t, &x, &ev.deriv, dt);
            if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                const NAMES: [&str; STATE_LEN] =
                    ["x", "y", "vx", "vy", "theta_t[0]", "dtheta_t[0]", "theta_t[1]", "dtheta_t[1]"];
                return Err(ModelError::Diverged { t: t + dt, what: NAMES[i].to_owned() });
            }
        }
        if stepper.failed.get() {
            return Err(ModelError::Linkage("the loop failed to close during the run".into()));
        }
        Ok(x)
    }

    /// Simulate from [`PlanarModel::initial_state`] for `config.duration_s`.
    pub fn run(&self, config: &PlanarConfig) -> Result<PlanarRun, ModelError> {
        let x0 = self.initial_state(config)?;
        self.run_from(config, x0)
    }

    /// Simulate from the state `x0` at t = 0.
    pub fn run_from(&self, config: &PlanarConfig, x0: [Real; STATE_LEN]) -> Result<PlanarRun, ModelError> {
        let (dt, spp) = Self::step_size(config);
        let n_steps = (config.duration_s / dt).round().max(1.0) as usize;
        let mut rec = Recorder::with_capacity(n_steps + 1);
        self.integrate(config, x0, n_steps, |t, x, ev| rec.push(self, t, x, ev))?;
        let summary = rec.summary(config, dt, spp);
        Ok(rec.finish(self, config, dt, spp, summary))
    }
}

/// Advance the `paper` mode's stick states from an evaluation at the start of a step; returns
/// whether any changed. Lift-off frees a point; touchdown starts a slip along the point's
/// velocity; a slip re-sticks when its velocity reverses; a stuck point slips against the force
/// it could not hold.
fn update_sticks(sticks: &mut StickStates, ev: &Eval) -> bool {
    let mut changed = false;
    for (j, pair) in sticks.iter_mut().enumerate() {
        for (i, stick) in pair.iter_mut().enumerate() {
            let vx = ev.point_vx[j][i];
            let old = *stick;
            let new = if !ev.touching[j][i] {
                Stick::Free
            } else {
                match old {
                    Stick::Free if vx == 0.0 => Stick::Stuck { anchor: ev.point_x[j][i] },
                    Stick::Free => Stick::Slipping { dir: vx.signum() },
                    Stick::Slipping { dir } if vx * dir <= 0.0 => Stick::Stuck { anchor: ev.point_x[j][i] },
                    Stick::Stuck { .. } => match ev.broke[j][i] {
                        Some(sign) => Stick::Slipping { dir: -sign },
                        None => old,
                    },
                    other => other,
                }
            };
            if new != old {
                *stick = new;
                changed = true;
            }
        }
    }
    changed
}

/// Collects one row per step during a run, then downsamples and summarises.
struct Recorder {
    t: Vec<Real>,
    state: Vec<[Real; STATE_LEN]>,
    phi: Vec<[Real; PAIRS]>,
    force: Vec<[Vec2; PAIRS]>,
    contact: Vec<[bool; PAIRS]>,
    energy: Vec<Real>,
    pressure: Vec<[Real; PAIRS]>,
    lift: Vec<Real>,
    sank_at: Option<Real>,
}

impl Recorder {
    fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            state: Vec::with_capacity(n),
            phi: Vec::with_capacity(n),
            force: Vec::with_capacity(n),
            contact: Vec::with_capacity(n),
            energy: Vec::with_capacity(n),
            pressure: Vec::with_capacity(n),
            lift: Vec::with_capacity(n),
            sank_at: None,
        }
    }

    /// Record one step; returns false once the robot has sunk (its body touches the water),
    /// which ends the run.
    fn push(&mut self, model: &PlanarModel, t: Real, x: &[Real; STATE_LEN], ev: &Eval) -> bool {
        let p = &model.params;
        let pad = &model.pad;
        let mut e = 0.5 * model.mass * (x[2] * x[2] + x[3] * x[3]) + model.mass * p.gravity * x[1];
        for j in 0..PAIRS {
            let (th, dth) = (x[4 + 2 * j], x[5 + 2 * j]);
            let pad_e = 0.5 * pad.inertia_eff * dth * dth
                + pad.elastic_energy(th)
                + pad.weight_potential(ev.phi[j], th)
                + (0..POINTS)
                    .filter(|_| !ev.over_water[j])
                    .map(|i| {
                        let a = if i == TIP { p.contact_a } else { p.contact_a * p.joint_contact };
                        normal_energy(-ev.point_y[j][i], a)
                    })
                    .sum::<Real>();
            e += LEGS_PER_PAIR * pad_e;
        }
        self.t.push(t);
        self.state.push(*x);
        self.phi.push(ev.phi);
        self.force.push(ev.pair_force);
        self.contact.push([0, 1].map(|j| ev.touching[j].iter().any(|&c| c) || ev.wet[j]));
        self.energy.push(e);
        self.pressure.push(ev.pressure);
        self.lift.push(ev.lift);
        if ev.body_depth > 0.0 {
            self.sank_at = Some(t);
            return false;
        }
        true
    }

    /// Stroboscopic section samples X_i = [y, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1] every period.
    fn sections(&self, spp: usize) -> Vec<[Real; 6]> {
        if spp == 0 {
            return Vec::new();
        }
        self.state.iter().step_by(spp).map(|s| [s[1], s[3], s[4], s[5], s[6], s[7]]).collect()
    }

    fn summary(&self, config: &PlanarConfig, dt: Real, spp: usize) -> PlanarSummary {
        let n = self.t.len();
        let sections = self.sections(spp);
        let steady = steady_state_index(&sections).map(|i| i as Real * spp as Real * dt);
        // Window: whole periods from the steady time (or half the run) to the end.
        let (start, end) = match (n - 1).checked_div(spp) {
            // A robot that sank is summarised over its whole (short) run.
            Some(periods) if self.sank_at.is_some() => (0, periods.max(1) * spp),
            Some(periods) => {
                let first = match steady {
                    Some(ts) => (ts / (spp as Real * dt)).round() as usize,
                    None => periods / 2,
                };
                (first.min(periods.saturating_sub(1)) * spp, periods.max(1) * spp)
            }
            None => (0, n - 1),
        };
        let end = end.min(n - 1);
        let span = (end - start).max(1) as Real;
        let dx = self.state[end][0] - self.state[start][0];
        let window = (self.t[end] - self.t[start]).max(dt);
        let mean_speed = dx / window;
        let steps = 2.0 * window * config.running_freq_hz;
        let distance_per_step = if steps > 0.0 { dx / steps } else { 0.0 };
        let (mut contact, mut double) = (0usize, 0usize);
        for c in &self.contact[start..end.max(start + 1).min(n)] {
            contact += c.iter().filter(|&&b| b).count();
            double += usize::from(c.iter().all(|&b| b));
        }
        let max_abs_theta_t = self.state.iter().map(|s| s[4].abs().max(s[6].abs())).fold(0.0, Real::max);
        let limit = 60f64.to_radians();
        let exceeded = self.state.iter().filter(|s| s[4].abs() > limit || s[6].abs() > limit).count();
        let window_rows = start..end.max(start + 1).min(n);
        let mean_lift = self.lift[window_rows.clone()].iter().sum::<Real>() / window_rows.len() as Real;
        // The peak of each crank cycle in the window, averaged over the cycles: steadier than the
        // single largest value of a run that never settles.
        let cycle_peak =
            |rows: &[[Real; PAIRS]]| rows.iter().flat_map(|p| p.iter().copied()).fold(0.0, Real::max);
        let window_pressure = &self.pressure[window_rows];
        let peak_pressure = if spp > 0 && window_pressure.len() >= spp {
            let cycles: Vec<Real> = window_pressure.chunks_exact(spp).map(cycle_peak).collect();
            cycles.iter().sum::<Real>() / cycles.len() as Real
        } else {
            cycle_peak(window_pressure)
        };
        PlanarSummary {
            mean_lift_n: mean_lift,
            peak_pressure_pa: peak_pressure,
            sank_time_s: self.sank_at,
            distance_per_step_m: distance_per_step,
            mean_speed_m_s: mean_speed,
            contact_fraction: contact as Real / (PAIRS as Real * span),
            double_support_fraction: double as Real / span,
            steady_state_time_s: steady,
            window_start_s: self.t[start],
            window_end_s: self.t[end],
            max_abs_theta_t,
            prbm_exceeded_fraction: exceeded as Real / n as Real,
        }
    }

    fn finish(
        self,
        model: &PlanarModel,
        config: &PlanarConfig,
        dt: Real,
        spp: usize,
        summary: PlanarSummary,
    ) -> PlanarRun {
        let every = config.record_every;
        let keep = |i: &usize| i.is_multiple_of(every) || *i == self.t.len() - 1;
        let idx: Vec<usize> = (0..self.t.len()).filter(keep).collect();
        let pick = |f: &dyn Fn(usize) -> [Real; PAIRS]| idx.iter().map(|&i| f(i)).collect::<Vec<_>>();
        let omega = TAU * config.running_freq_hz;
        let theta_ct =
            |i: usize| [0, 1].map(|j| model.pad.contact_angle(self.phi[i][j], self.state[i][4 + 2 * j]));
        PlanarRun {
            dt_s: dt,
            steps_per_period: spp,
            t: idx.iter().map(|&i| self.t[i]).collect(),
            state: idx.iter().map(|&i| self.state[i]).collect(),
            crank_angle: pick(&|i| [0, 1].map(|j| config.crank_phase0 + j as Real * PI - omega * self.t[i])),
            leg_orientation: pick(&|i| self.phi[i].map(|phi| PI + phi)),
            theta_ct: pick(&theta_ct),
            fx: pick(&|i| self.force[i].map(|f| f.x)),
            fy: pick(&|i| self.force[i].map(|f| f.y)),
            contact: idx.iter().map(|&i| self.contact[i]).collect(),
            energy: idx.iter().map(|&i| self.energy[i]).collect(),
            pressure: pick(&|i| self.pressure[i]),
            lift: idx.iter().map(|&i| self.lift[i]).collect(),
            summary,
        }
    }
}

/// Index of the first section sample after which the run stays within 2 % of its final state,
/// each component scaled by its largest deviation (paper §IV-B). `None` if it never settles:
/// the last three samples disagree by more than 2 % of the scale, or fewer than 6 samples.
pub fn steady_state_index(sections: &[[Real; 6]]) -> Option<usize> {
    let n = sections.len();
    if n < 6 {
        return None;
    }
    let final_state: [Real; 6] =
        std::array::from_fn(|c| sections[n - 3..].iter().map(|s| s[c]).sum::<Real>() / 3.0);
    let scale: [Real; 6] = std::array::from_fn(|c| {
        sections.iter().map(|s| (s[c] - final_state[c]).abs()).fold(0.0, Real::max).max(1e-12)
    });
    let err = |s: &[Real; 6]| (0..6).map(|c| (s[c] - final_state[c]).abs() / scale[c]).fold(0.0, Real::max);
    // A run still moving at its end has not settled.
    if sections[n - 3..].iter().any(|s| err(s) > 0.02) {
        return None;
    }
    let last_bad = sections.iter().rposition(|s| err(s) >= 0.02);
    Some(last_bad.map_or(0, |i| i + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(friction: FrictionMode, ei: Real) -> PlanarModel {
        PlanarModel::new(Params { ei, joint_contact: 0.0, ..Params::default() }, friction).unwrap()
    }

    /// In the `paper` mode a stuck point stays on its anchor and needs at most μ_s F_n; a
    /// slipping one feels exactly μ_k F_n.
    #[test]
    fn stuck_points_hold_within_the_static_cone() {
        let m = model(FrictionMode::Paper, 7.65e-4);
        let config = PlanarConfig { running_freq_hz: 3.0, duration_s: 1.0, ..PlanarConfig::default() };
        let (dt, _) = PlanarModel::step_size(&config);
        let mut stepper = m.stepper(&config);
        let mut x = m.initial_state(&config).unwrap();
        let (mut stuck_steps, mut slip_steps) = (0, 0);
        for step in 0..(1.0 / dt) as usize {
            let t = step as Real * dt;
            let mut ev = stepper.eval(t, &x);
            if update_sticks(&mut stepper.sticks, &ev) {
                ev = stepper.eval(t, &x);
            }
            for j in 0..PAIRS {
                for i in 0..POINTS {
                    match stepper.sticks[j][i] {
                        Stick::Stuck { anchor } if ev.broke[j][i].is_none() && ev.touching[j][i] => {
                            stuck_steps += 1;
                            assert!((ev.point_x[j][i] - anchor).abs() < 2e-4, "stuck point drifted");
                        }
                        Stick::Slipping { .. } if ev.touching[j][i] => slip_steps += 1,
                        _ => {}
                    }
                }
            }
            x = rk4_step_with_k1(&stepper, t, &x, &ev.deriv, dt);
        }
        assert!(stuck_steps > 100 && slip_steps > 10, "both modes occur: {stuck_steps} / {slip_steps}");
    }

    #[test]
    fn sections_are_the_run_sampled_every_period() {
        let m = model(FrictionMode::Regularized, 1.22e-3);
        let config = PlanarConfig { running_freq_hz: 5.0, duration_s: 1.0, ..PlanarConfig::default() };
        let run = m.run(&config).unwrap();
        let secs = m.sections(&config, run.state[0], 5).unwrap();
        assert_eq!(secs.len(), 6);
        for (i, s) in secs.iter().enumerate() {
            assert_eq!(*s, run.state[i * run.steps_per_period], "section {i}");
        }
    }

    #[test]
    fn a_blow_up_is_reported_not_returned() {
        // A far too large step on a very stiff pad.
        let m =
            PlanarModel::new(Params { ei: 1.0, k_d: 0.0, ..Params::default() }, FrictionMode::Regularized)
                .unwrap();
        let config = PlanarConfig { running_freq_hz: 5.0, dt_s: 5e-3, ..PlanarConfig::default() };
        assert!(matches!(m.run(&config), Err(ModelError::Diverged { .. })));
    }

    #[test]
    fn bad_options_name_themselves() {
        let m = model(FrictionMode::Regularized, 1e-3);
        let cases = [
            PlanarConfig { running_freq_hz: -1.0, ..PlanarConfig::default() },
            PlanarConfig { duration_s: f64::NAN, ..PlanarConfig::default() },
            PlanarConfig { dt_s: 0.0, ..PlanarConfig::default() },
            PlanarConfig { record_every: 0, ..PlanarConfig::default() },
        ];
        for (c, name) in cases.iter().zip(["running_freq_hz", "duration_s", "dt_s", "record_every"]) {
            match m.run(c) {
                Err(ModelError::InvalidOption { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn the_step_divides_the_crank_period() {
        for f in [1.0, 3.0, 7.0, 11.0] {
            let (dt, spp) =
                PlanarModel::step_size(&PlanarConfig { running_freq_hz: f, ..PlanarConfig::default() });
            assert!(dt <= PlanarConfig::DEFAULT_DT_S);
            assert!((dt * spp as Real - 1.0 / f).abs() < 1e-15);
        }
    }

    #[test]
    fn standing_still_the_ground_carries_the_weight() {
        let m = model(FrictionMode::Regularized, 1.22e-3);
        let config = PlanarConfig { running_freq_hz: 0.0, duration_s: 2.0, ..PlanarConfig::default() };
        let run = m.run(&config).unwrap();
        let last = run.fy.last().unwrap();
        let weight = m.mass() * m.params().gravity;
        assert!(((last[0] + last[1]) - weight).abs() / weight < 1e-3);
        assert!(run.state.last().unwrap()[3].abs() < 1e-6, "at rest");
    }

    #[test]
    fn steady_state_index_follows_the_two_percent_rule() {
        // Geometric convergence 0.5^i toward 1: below 2 % of the first deviation from i = 6.
        let s: Vec<[Real; 6]> = (0..30).map(|i| [1.0 + 0.5f64.powi(i); 6]).collect();
        assert_eq!(steady_state_index(&s), Some(6));
        // Alternating, never settling.
        let s: Vec<[Real; 6]> = (0..30).map(|i| [if i % 2 == 0 { 1.0 } else { -1.0 }; 6]).collect();
        assert_eq!(steady_state_index(&s), None);
    }
}
