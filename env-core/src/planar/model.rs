//! The paper's planar model (docs/model.md §1): the body translates in x and y only, trot gait, each
//! diagonal pair of identical legs acting as one leg with doubled forces. This file owns the state
//! layout, the robot and the run loop; the equations of motion (Eqs. 6–13, superposed as
//! M ẍ = Σ F_x, M ÿ = Σ F_y − M g with M = m_r + 4γm) are in `evaluation.rs`, the stick/slip
//! bookkeeping of the `paper` friction mode in `stick_slip.rs`, and the run's summaries (distance
//! per step, contact and double-support fractions, time to steady state) in `recorder.rs`.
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

use super::evaluation::{Eval, Stepper};
use super::recorder::{PlanarRun, Recorder};
use super::stick_slip::{update_sticks, Stick};
use crate::budget;
use crate::dynamics::contact::FrictionMode;
use crate::dynamics::integrator::rk4_step_with_k1;
use crate::dynamics::leg_contact::POINTS;
use crate::dynamics::water::{Cavity, Water};
use crate::error::ModelError;
use crate::math::{Real, Vec2};
use crate::model::linkage::Linkage;
use crate::model::pad::Pad;
use crate::model::params::Params;
use crate::model::terrain::Terrain;
use crate::spatial::MAX_SPEED;
use std::cell::Cell;
use std::f64::consts::{PI, TAU};

/// Number of leg pairs (the two diagonals of the trot).
pub const PAIRS: usize = 2;
/// Legs per pair: the pair's forces on the body are this many times one leg's.
pub const LEGS_PER_PAIR: Real = 2.0;
/// Length of the state vector [x, y, ẋ, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1].
pub const STATE_LEN: usize = 4 + 2 * PAIRS;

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

/// The planar robot: validated parameters and everything derived from them.
#[derive(Debug, Clone)]
pub struct PlanarModel {
    pub(super) params: Params,
    pub(super) linkage: Linkage,
    pub(super) pad: Pad,
    pub(super) friction: FrictionMode,
    pub(super) mass: Real,
    pub(super) terrain: Terrain,
    pub(super) water: Water,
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

    pub(super) fn stepper(&self, config: &PlanarConfig) -> Stepper<'_> {
        Stepper {
            model: self,
            omega: TAU * config.running_freq_hz,
            crank_phase0: config.crank_phase0,
            sticks: [[Stick::Free; POINTS]; PAIRS],
            cavities: [Cavity::Dry; PAIRS],
            failed: Cell::new(false),
        }
    }

    /// Every option of `config` on its own (the frequency against this robot's cranks).
    fn check_fields(&self, config: &PlanarConfig) -> Result<(), ModelError> {
        let c = config;
        let bad = |name: &str, v: Real, why: &str| Err(ModelError::option(name, v, why));
        // The cranks turn kinematically at the commanded frequency, which the crank drive
        // supports up to `motor_max_freq_hz` (docs/model.md §9.2: also the kinematic cranks'
        // speed limit); the paper's sweeps stay within 1-11 Hz.
        let f_max = self.params.motor_max_freq_hz;
        if !(c.running_freq_hz.is_finite() && (0.0..=f_max).contains(&c.running_freq_hz)) {
            let why = format!("must be in [0, params.motor_max_freq_hz = {f_max}] Hz");
            return bad("running_freq_hz", c.running_freq_hz, &why);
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
        Ok(())
    }

    fn check(&self, config: &PlanarConfig) -> Result<(), ModelError> {
        self.check_fields(config)?;
        let c = config;
        let bad = |name: &str, v: Real, why: &str| Err(ModelError::option(name, v, why));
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
        self.check_fields(config)?;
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
        self.check(config)?;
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
                return Err(ModelError::Diverged { t: t + dt, what: format!("non-finite {}", NAMES[i]) });
            }
            // A finite but absurd state is a blow-up too, by the spatial robot's criterion
            // (`crate::spatial::MAX_SPEED`: a 100 g robot never moves faster than 50 m/s; the
            // planar body does not rotate, so its spin limit has nothing to bound).
            if x[2] * x[2] + x[3] * x[3] > MAX_SPEED * MAX_SPEED {
                let speed = (x[2] * x[2] + x[3] * x[3]).sqrt();
                let what = format!("motion: speed {speed:.3e} m/s (limit {MAX_SPEED})");
                return Err(ModelError::Diverged { t: t + dt, what });
            }
        }
        if stepper.failed.get() {
            return Err(ModelError::Linkage("the loop failed to close during the run".into()));
        }
        Ok(x)
    }

    /// The memory (bytes) a run of `config` holds at its peak: every step's row of the
    /// recorder (the summaries need them all) and every `record_every`-th step's row of the
    /// trajectory, counted twice (the bindings copy it into NumPy arrays).
    pub fn request_bytes(config: &PlanarConfig) -> Real {
        let (dt, _) = Self::step_size(config);
        let steps = (config.duration_s / dt).round().max(1.0);
        let kept = (steps / config.record_every.max(1) as Real).floor() + 1.0;
        (steps + 1.0) * Recorder::BYTES_PER_STEP as Real + 2.0 * kept * Recorder::BYTES_PER_SAMPLE as Real
    }

    /// Simulate from [`PlanarModel::initial_state`] for `config.duration_s`.
    pub fn run(&self, config: &PlanarConfig) -> Result<PlanarRun, ModelError> {
        let x0 = self.initial_state(config)?;
        self.run_from(config, x0)
    }

    /// Simulate from the state `x0` at t = 0.
    /// Refused before anything is allocated when the run would hold more than
    /// [`budget::MAX_REQUEST_BYTES`] ([`PlanarModel::request_bytes`]).
    pub fn run_from(&self, config: &PlanarConfig, x0: [Real; STATE_LEN]) -> Result<PlanarRun, ModelError> {
        self.check_fields(config)?;
        let (dt, spp) = Self::step_size(config);
        let steps = (config.duration_s / dt).round().max(1.0);
        budget::check("duration_s", config.duration_s, Self::request_bytes(config), || {
            let kept = (steps / config.record_every as Real).floor() + 1.0;
            format!(
                "{} s at dt = {dt:.3e} s is {steps:.3e} steps, each recorded for the summaries, \
                 and {kept:.3e} trajectory samples at record_every = {}",
                config.duration_s, config.record_every
            )
        })?;
        let n_steps = steps as usize;
        let mut rec = Recorder::with_capacity(n_steps + 1);
        self.integrate(config, x0, n_steps, |t, x, ev| rec.push(self, t, x, ev))?;
        let summary = rec.summary(config, dt, spp);
        Ok(rec.finish(self, config, dt, spp, summary))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(friction: FrictionMode, ei: Real) -> PlanarModel {
        PlanarModel::new(Params { ei, joint_contact: 0.0, ..Params::default() }, friction).unwrap()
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
}
