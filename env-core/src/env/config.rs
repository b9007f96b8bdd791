//! The configuration of the water-runner environment, fixed at construction: the robot's
//! parameters, the terrain preset, the control and physics steps, the reward weights, the
//! termination thresholds, domain randomisation and reset perturbations. [`EnvConfig::validate`]
//! checks it all and names the first bad field.
//!
//! ```
//! use env_core::env::{EnvConfig, TerrainPreset, UniformRange};
//!
//! let mut config = EnvConfig { terrain: TerrainPreset::mixed(), ..EnvConfig::default() };
//! config.randomization.ei = Some(UniformRange::new(7.65e-4, 1.81e-3));
//! assert_eq!(config.validate()?, 80); // physics steps per control step
//!
//! config.control_dt = 0.0501; // not a whole number of 6.25e-4 s steps
//! assert!(config.validate().is_err());
//! # Ok::<(), env_core::ModelError>(())
//! ```

use crate::error::ModelError;
use crate::math::Real;
use crate::model::params::Params;
use crate::model::terrain::{Surface, Terrain};
use crate::rng::Rng;
use crate::spatial::SpatialOptions;

/// A closed interval to draw a value uniformly from (`low == high` is a fixed value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformRange {
    /// Lower end.
    pub low: Real,
    /// Upper end (≥ `low`).
    pub high: Real,
}

impl UniformRange {
    /// The range [`low`, `high`].
    pub const fn new(low: Real, high: Real) -> Self {
        Self { low, high }
    }

    /// One draw from `rng` (always consumes exactly one draw).
    #[inline]
    pub fn sample(&self, rng: &mut Rng) -> Real {
        rng.uniform(self.low, self.high)
    }

    fn validate(&self, name: &str, min_exclusive: Option<Real>) -> Result<(), ModelError> {
        for v in [self.low, self.high] {
            if !v.is_finite() {
                return Err(ModelError::option(name, v, "range ends must be finite"));
            }
        }
        if self.low > self.high {
            return Err(ModelError::option(name, self.low, &format!("low must be <= high = {}", self.high)));
        }
        if let Some(min) = min_exclusive {
            if self.low <= min {
                return Err(ModelError::option(name, self.low, &format!("must be > {min}")));
            }
        }
        Ok(())
    }
}

/// Segment length ranges of the `mixed` track: ground, water, ground, each length drawn per
/// episode from the robot's RNG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedTrack {
    /// First (start) ground segment length (m) (default: 0.5 … 1.5).
    pub first_ground: UniformRange,
    /// Water segment length (m) (default: 1 … 3).
    pub water: UniformRange,
    /// Last ground segment length (m) (default: 0.5 … 1.5).
    pub last_ground: UniformRange,
}

impl Default for MixedTrack {
    fn default() -> Self {
        Self {
            first_ground: UniformRange::new(0.5, 1.5),
            water: UniformRange::new(1.0, 3.0),
            last_ground: UniformRange::new(0.5, 1.5),
        }
    }
}

impl MixedTrack {
    /// Segment lengths of one episode: three draws, in the order ground, water, ground.
    pub fn draw(&self, rng: &mut Rng) -> [(Surface, Real); 3] {
        let a = self.first_ground.sample(rng);
        let b = self.water.sample(rng);
        let c = self.last_ground.sample(rng);
        [(Surface::Ground, a), (Surface::Water, b), (Surface::Ground, c)]
    }
}

/// Which track the robots run on.
#[derive(Debug, Clone, PartialEq)]
pub enum TerrainPreset {
    /// Ground everywhere (no end: never a success).
    Ground,
    /// Water everywhere (no end: never a success).
    Water,
    /// Ground, water, ground with lengths drawn per episode (see [`MixedTrack`]); the track ends
    /// after the last ground segment.
    Mixed(MixedTrack),
    /// An explicit list of `(surface, length_m)` from x = 0, the same for every episode (see
    /// [`Terrain::from_segments`]); the track ends after the last one.
    Segments(Vec<(Surface, Real)>),
}

impl Default for TerrainPreset {
    fn default() -> Self {
        Self::mixed()
    }
}

impl TerrainPreset {
    /// The `mixed` track with its default ranges.
    pub fn mixed() -> Self {
        Self::Mixed(MixedTrack::default())
    }

    /// Whether each episode draws its own track.
    pub fn is_random(&self) -> bool {
        matches!(self, Self::Mixed(_))
    }

    /// The track of an episode, drawn from `rng` when the preset is random, written into
    /// `terrain`. Draws nothing for the fixed presets. `mixed` and `segments` reuse the
    /// terrain's storage; `ground` and `water` replace it (one small allocation), which is why a
    /// robot builds its track once at creation and redraws only a random one at each reset.
    pub fn build_into(&self, terrain: &mut Terrain, rng: &mut Rng) -> Result<(), ModelError> {
        match self {
            Self::Ground => *terrain = Terrain::uniform(Surface::Ground),
            Self::Water => *terrain = Terrain::uniform(Surface::Water),
            Self::Mixed(track) => terrain.set_segments(&track.draw(rng))?,
            Self::Segments(parts) => terrain.set_segments(parts)?,
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), ModelError> {
        match self {
            Self::Ground | Self::Water => Ok(()),
            Self::Mixed(t) => {
                t.first_ground.validate("terrain.mixed.first_ground", Some(0.0))?;
                t.water.validate("terrain.mixed.water", Some(0.0))?;
                t.last_ground.validate("terrain.mixed.last_ground", Some(0.0))
            }
            Self::Segments(parts) => Terrain::from_segments(parts).map(|_| ()),
        }
    }
}

impl std::str::FromStr for TerrainPreset {
    type Err = ModelError;
    /// `"ground"`, `"water"` or `"mixed"` (default ranges).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ground" => Ok(Self::Ground),
            "water" => Ok(Self::Water),
            "mixed" => Ok(Self::mixed()),
            other => Err(ModelError::option_text("terrain", other, "expected ground, water or mixed")),
        }
    }
}

/// Reward weights (see [`crate::env::reward`] for the terms). Each must be finite and ≥ 0; the
/// signs are fixed by the formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardWeights {
    /// w_v, per m/s of mean forward (+x) COM speed over the control step (default: 1.0).
    pub forward_speed: Real,
    /// w_e, per W of mean electrical power drawn over the control step (default: 0.05;
    /// the robot draws ≈ 4.5 W trotting on ground at 7 Hz, ≈ 4.8 W on water at 9 Hz).
    pub energy: Real,
    /// w_a, per rad² of roll² + pitch² at the end of the control step (default: 0.5).
    pub attitude: Real,
    /// Bonus per control step that does not end in a failure (flip, sinking, divergence)
    /// (default: 0.1).
    pub alive: Real,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self { forward_speed: 1.0, energy: 0.05, attitude: 0.5, alive: 0.1 }
    }
}

/// When an episode fails by tipping over. Sinking (the body's top more than the `sink_depth`
/// parameter under water, `StepReport::sunk`) and a non-finite state always end it too.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Termination {
    /// Largest |roll| (rad), in (0, π] (default: 60°).
    pub max_roll: Real,
    /// Largest |pitch| (rad), in (0, π/2] (default: 60°).
    pub max_pitch: Real,
}

impl Default for Termination {
    fn default() -> Self {
        Self { max_roll: 60.0_f64.to_radians(), max_pitch: 60.0_f64.to_radians() }
    }
}

/// Domain randomisation, opt-in (all `None` by default): each `Some(range)` replaces that
/// [`Params`] field by a uniform draw from `range` (absolute values, SI units) at every reset.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Randomization {
    /// Flexural rigidity EI of the footpads (N m²).
    pub ei: Option<UniformRange>,
    /// Pad joint damping K_d (N m s/rad).
    pub k_d: Option<UniformRange>,
    /// Kinetic friction coefficient μ_k (must stay ≤ `params.mu_s`).
    pub mu_k: Option<UniformRange>,
    /// Robot mass m_r (kg).
    pub robot_mass: Option<UniformRange>,
    /// Water drag coefficient C_D*.
    pub c_d_star: Option<UniformRange>,
}

impl Randomization {
    /// The randomisable [`Params`] fields, in the order they are drawn.
    pub const FIELDS: [&'static str; 5] = ["ei", "k_d", "mu_k", "robot_mass", "c_d_star"];

    /// The ranges in the order of [`Randomization::FIELDS`].
    pub fn ranges(&self) -> [Option<UniformRange>; 5] {
        [self.ei, self.k_d, self.mu_k, self.robot_mass, self.c_d_star]
    }

    /// Whether any field is randomised.
    pub fn is_enabled(&self) -> bool {
        self.ranges().iter().any(Option::is_some)
    }

    /// Draw the randomised fields into `params`. Always consumes exactly one draw per field of
    /// [`Randomization::FIELDS`], randomised or not, so that the rest of the episode's stream
    /// does not depend on which fields are on.
    pub fn apply(&self, params: &mut Params, rng: &mut Rng) {
        let fields =
            [&mut params.ei, &mut params.k_d, &mut params.mu_k, &mut params.robot_mass, &mut params.c_d_star];
        for (field, range) in fields.into_iter().zip(self.ranges()) {
            let u = rng.unit();
            if let Some(r) = range {
                *field = r.low + (r.high - r.low) * u;
            }
        }
    }

    fn validate(&self, base: &Params) -> Result<(), ModelError> {
        for (name, range) in Self::FIELDS.iter().zip(self.ranges()) {
            let Some(r) = range else { continue };
            let label = format!("randomization.{name}");
            r.validate(&label, None)?;
            // Every rule of these fields (and μ_k ≤ μ_s) holds on an interval: the ends suffice.
            for end in [r.low, r.high] {
                let mut p = base.clone();
                p.set(name, end)?;
                if let Err(e) = p.validate() {
                    return Err(ModelError::option(&label, end, &e.to_string()));
                }
            }
        }
        Ok(())
    }
}

/// Random perturbations of the start state, drawn from the robot's RNG at each reset (docs/model.md
/// §9.6: on by default, so that no two episodes start alike; [`ResetNoise::OFF`] turns them
/// off). Every amplitude must be finite and ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetNoise {
    /// Reference (FL crank) phase: uniform in ±this (rad) around 0 (default: π, anywhere in
    /// the turn).
    pub crank_phase: Real,
    /// Each crank's own phase error from the gait: uniform in ±this (rad) (default: 0.1).
    pub crank_jitter: Real,
    /// Heading (yaw): uniform in ±this (rad) (default: 0.05).
    pub yaw: Real,
    /// Horizontal COM velocity: each of v_x, v_y uniform in ±this (m/s) (default: 0).
    pub velocity: Real,
    /// Extra drop height of the lowest point: uniform in [0, this] (m) (default: 0.002).
    pub height: Real,
}

impl Default for ResetNoise {
    fn default() -> Self {
        Self { crank_phase: std::f64::consts::PI, crank_jitter: 0.1, yaw: 0.05, velocity: 0.0, height: 0.002 }
    }
}

impl ResetNoise {
    /// No perturbation: every episode of a fixed track starts the same.
    pub const OFF: Self = Self { crank_phase: 0.0, crank_jitter: 0.0, yaw: 0.0, velocity: 0.0, height: 0.0 };

    fn validate(&self) -> Result<(), ModelError> {
        let fields = [
            ("reset_noise.crank_phase", self.crank_phase),
            ("reset_noise.crank_jitter", self.crank_jitter),
            ("reset_noise.yaw", self.yaw),
            ("reset_noise.velocity", self.velocity),
            ("reset_noise.height", self.height),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::option(name, v, "must be finite and >= 0"));
            }
        }
        Ok(())
    }
}

/// Everything that defines the environment. Build with `EnvConfig::default()` and struct update
/// syntax; every constructor that takes one calls [`EnvConfig::validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    /// Robot parameters (default: [`Params::default`]); the randomised fields are redrawn per
    /// episode when [`EnvConfig::randomization`] says so.
    pub params: Params,
    /// Switches of the spatial model (default: [`SpatialOptions::default`]: free body, tail,
    /// body contact).
    pub options: SpatialOptions,
    /// The track (default: [`TerrainPreset::mixed`]).
    pub terrain: TerrainPreset,
    /// Control step (s): one action is held this long (default: 0.05).
    pub control_dt: Real,
    /// Physics step (s) (default: 6.25e-4, chosen by the spatial convergence study — README,
    /// `cargo run --release -p env-core --example spatial_convergence`: gait statistics on water
    /// within 2 % of a 50 µs reference; 2.5e-4 for 1 %). `control_dt` must be a whole multiple
    /// of it
    /// (checked to 1e-9 relative after rounding).
    pub dt: Real,
    /// Reward weights.
    pub reward: RewardWeights,
    /// Tip-over thresholds.
    pub termination: Termination,
    /// Domain randomisation (off by default).
    pub randomization: Randomization,
    /// Reset perturbations (on by default, see [`ResetNoise`]).
    pub reset_noise: ResetNoise,
    /// Frequency (Hz) of the trot that is the command at reset, before the first action. A
    /// start on ground is at rest with the cranks still (the policy spins the motors up); a
    /// start on water is a running start, the cranks already turning at this frequency
    /// (default: 9, a trot that runs on water; docs/model.md §9.6).
    pub initial_freq_hz: Real,
    /// Forward COM speed (m/s) of a running start on water (default: 1.0, about the speed a
    /// trot settles at there; a robot at rest on water sinks before its legs lift it).
    pub start_speed: Real,
    /// Clearance (m) of the robot's lowest point above the surface at reset (default: 0: just
    /// touching).
    pub reset_clearance: Real,
    /// Optional truncation after this many control steps (default: `None`; time limits are the
    /// Python vector env's job).
    pub max_steps: Option<u32>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            params: Params::default(),
            options: SpatialOptions::default(),
            terrain: TerrainPreset::default(),
            control_dt: 0.05,
            dt: 6.25e-4,
            reward: RewardWeights::default(),
            termination: Termination::default(),
            randomization: Randomization::default(),
            reset_noise: ResetNoise::default(),
            initial_freq_hz: 9.0,
            start_speed: 1.0,
            reset_clearance: 0.0,
            max_steps: None,
        }
    }
}

impl EnvConfig {
    /// Check every field; the error names the first bad one (`params` fields by their own name,
    /// the others as `control_dt`, `reward.energy`, `randomization.ei`, …). Returns the number
    /// of physics steps per control step.
    pub fn validate(&self) -> Result<u32, ModelError> {
        self.params.validate()?;
        let positive = |name: &str, v: Real| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ModelError::option(name, v, "must be finite and > 0"))
            }
        };
        positive("dt", self.dt)?;
        positive("control_dt", self.control_dt)?;
        let ratio = (self.control_dt / self.dt).round();
        if ratio < 1.0
            || ratio > u32::MAX as Real
            || (ratio * self.dt - self.control_dt).abs() > 1e-9 * self.control_dt
        {
            return Err(ModelError::option(
                "control_dt",
                self.control_dt,
                &format!("must be a whole multiple of dt = {} s", self.dt),
            ));
        }
        let w = &self.reward;
        let weights = [
            ("reward.forward_speed", w.forward_speed),
            ("reward.energy", w.energy),
            ("reward.attitude", w.attitude),
            ("reward.alive", w.alive),
        ];
        for (name, v) in weights {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::option(name, v, "must be finite and >= 0"));
            }
        }
        let t = &self.termination;
        if !(t.max_roll > 0.0 && t.max_roll <= std::f64::consts::PI) {
            return Err(ModelError::option("termination.max_roll", t.max_roll, "must be in (0, pi]"));
        }
        if !(t.max_pitch > 0.0 && t.max_pitch <= std::f64::consts::FRAC_PI_2) {
            return Err(ModelError::option("termination.max_pitch", t.max_pitch, "must be in (0, pi/2]"));
        }
        self.terrain.validate()?;
        self.randomization.validate(&self.params)?;
        self.reset_noise.validate()?;
        let f = self.initial_freq_hz;
        if !(f.is_finite() && f >= 0.0 && f <= self.params.motor_max_freq_hz) {
            return Err(ModelError::option(
                "initial_freq_hz",
                f,
                &format!("must be in [0, motor_max_freq_hz = {}]", self.params.motor_max_freq_hz),
            ));
        }
        if !(self.start_speed.is_finite() && self.start_speed >= 0.0) {
            return Err(ModelError::option("start_speed", self.start_speed, "must be finite and >= 0"));
        }
        if !(self.reset_clearance.is_finite() && self.reset_clearance >= 0.0) {
            return Err(ModelError::option(
                "reset_clearance",
                self.reset_clearance,
                "must be finite and >= 0",
            ));
        }
        if self.max_steps == Some(0) {
            return Err(ModelError::option("max_steps", 0.0, "must be >= 1 (or None)"));
        }
        Ok(ratio as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_with_80_physics_steps_per_action() {
        assert_eq!(EnvConfig::default().validate().unwrap(), 80);
    }

    #[test]
    fn control_dt_is_rounded_to_whole_steps() {
        // 0.05 / 2e-4 is 249.99999999999997 in floating point: rounding accepts it.
        let c = EnvConfig { dt: 2e-4, ..EnvConfig::default() };
        assert_eq!(c.validate().unwrap(), 250);
        let c = EnvConfig { control_dt: 0.01, dt: 1e-3, ..EnvConfig::default() };
        assert_eq!(c.validate().unwrap(), 10);
        let c = EnvConfig { control_dt: 1e-4, ..EnvConfig::default() };
        assert!(matches!(c.validate(), Err(ModelError::InvalidOption { name, .. }) if name == "control_dt"));
    }

    #[test]
    fn mixed_tracks_are_drawn_within_their_ranges() {
        let mut rng = Rng::new(3);
        let mut terrain = Terrain::default();
        for _ in 0..100 {
            TerrainPreset::mixed().build_into(&mut terrain, &mut rng).unwrap();
            let s = terrain.segments();
            assert_eq!(s.len(), 3);
            assert_eq!(s[0].surface, Surface::Ground);
            assert!((0.5..=1.5).contains(&s[0].end));
            assert!((1.0..=3.0).contains(&(s[1].end - s[1].start)));
            assert!((0.5..=1.5).contains(&(s[2].end - s[2].start)));
        }
        assert_eq!("water".parse::<TerrainPreset>().unwrap(), TerrainPreset::Water);
        assert!("lava".parse::<TerrainPreset>().is_err());
    }

    #[test]
    fn randomization_draws_one_number_per_field_and_checks_its_ends() {
        let r = Randomization { k_d: Some(UniformRange::new(1e-3, 5e-3)), ..Randomization::default() };
        let (mut a, mut b) = (Rng::new(9), Rng::new(9));
        let mut p = Params::default();
        r.apply(&mut p, &mut a);
        assert!((1e-3..=5e-3).contains(&p.k_d));
        assert_eq!(p.ei, Params::default().ei);
        Randomization::default().apply(&mut Params::default(), &mut b);
        assert_eq!(a, b, "same stream position whichever fields are on");
        let bad = Randomization { mu_k: Some(UniformRange::new(0.5, 0.9)), ..Randomization::default() };
        let c = EnvConfig { randomization: bad, ..EnvConfig::default() };
        assert!(
            matches!(c.validate(), Err(ModelError::InvalidOption { name, value, .. }) if name == "randomization.mu_k" && value == 0.9)
        );
    }
}
