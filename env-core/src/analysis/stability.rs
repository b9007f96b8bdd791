//! The stability verdict on one run of a [`PeriodicSystem`] (paper §IV, docs/model.md §8): a transient
//! from the system's start, one of the two Floquet estimators of [`crate::analysis::floquet`], the
//! settling times, and the classification of what the run does — stable limit cycle, unstable
//! periodic orbit, a stable subharmonic (period k T), bounded non-periodic ("chaotic", as the
//! paper calls most unstable cases) or diverged.
//!
//! Decisions:
//! - The transient runs `transient_periods` periods from [`PeriodicSystem::start`] (default
//!   40; 8 s at 5 Hz, long enough for the paper's 0.8 s settling).
//! - Diverged: the core reports a non-finite state ([`ModelError::Diverged`]) or a section
//!   component exceeds 10⁶ of its scale.
//! - The run's tail period: the smallest k ≤ [`MAX_TAIL_PERIOD`] (8) such that the last 2k sections repeat with
//!   period k to within 10⁻⁶ of the scale. k = 1 is "settled".
//! - The class describes what the run does, using the period-T orbit when one is found (by
//!   Newton from the transient's [`closest_return`], or the least squares' fixed point). The
//!   run "settles" when its tail has period 1, or when its last section is within 1e-3 of its
//!   largest distance from the fixed point ([`converges`]; a slowly converging cycle whose tail
//!   is not yet periodic to 1e-6). (The 2 % rule of the settling time is too loose for this: a
//!   small bounded wandering near an unstable orbit passes it.)
//!   1. an orbit with max|λ| < 1 → stable limit cycle (for lstsq the run must also settle,
//!      since a fit alone does not prove that an orbit exists);
//!   2. a tail of period k ≥ 2 → subharmonic;
//!   3. an orbit with max|λ| ≥ 1 that the run leaves — its scaled distance from the orbit over
//!      the second half of the transient more than twice that over the first half ([`growth`])
//!      — or whose tail sits on it → unstable periodic;
//!   4. no orbit found (Newton failed) but a settled tail (should not happen) → stable, without
//!      multipliers;
//!   5. otherwise bounded, neither settling nor growing → chaotic (the multipliers of an
//!      unstable orbit found inside the chaotic set are still reported).
//! - The measured settling time compares the transient's sections with the method's fixed
//!   point (expressed in the sampled coordinates). From rest it includes the nonlinear start
//!   (touchdown, speeding up), so it also is measured from a small perturbation of the fixed
//!   point, where only the linearised map acts.

use crate::analysis::floquet::{
    lstsq, max_abs, measured_settling, settling_from_multiplier, shooting, ShootingOptions,
};
use crate::analysis::poincare::{PeriodicSystem, SectionState};
use crate::error::ModelError;
use crate::math::Real;
use crate::rng::splitmix64;
use nalgebra::{Complex, DMatrix};

/// Integration step for Floquet work on the planar robot (s): 5e-5, a quarter of the planar
/// default [`crate::planar::PlanarConfig::DEFAULT_DT_S`]. With the regularised friction
/// (v_s = 0.01 m/s) the stuck tip is a stiff mode for RK4 at 2e-4 s: the spectrum at the
/// paper's configuration jumps between 0.41 and 0.76 for steps of 1.5e-4…4e-4 s (it happens
/// to be within 0.4 % at 2e-4), and EI 1.22e-3, K_d 0.003 at 2 Hz even turns chaotic. From
/// 7.5e-5 s down it is converged (max|λ| = 0.5787…0.5791 for 7.5e-5…1.25e-5), and the stable
/// region of the map is the same at 1e-4, 5e-5 and 2.5e-5 (`benchmarks/floquet_convergence.py`).
pub const FLOQUET_DT_S: Real = 5e-5;

/// Size of the perturbation of the fixed point that the perturbed settling time starts from,
/// in scale units (uniform in ± this per component): small enough for the linearised map, large
/// enough against the fixed point's error (our choice).
pub const SETTLING_PERTURBATION: Real = 1e-2;

/// Longest tail period looked for (map iterations).
pub const MAX_TAIL_PERIOD: usize = 8;

/// Which estimator gives the multipliers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The paper's least squares on section samples (Eqs. 20–23).
    Lstsq,
    /// Newton shooting and a central-difference Jacobian of the one-period map.
    #[default]
    Shooting,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lstsq" => Ok(Self::Lstsq),
            "shooting" => Ok(Self::Shooting),
            other => Err(format!("unknown method `{other}` (expected `lstsq` or `shooting`)")),
        }
    }
}

/// Which section samples the least squares fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Samples {
    /// The transient from the start (the paper's data), less `skip_periods` leading sections.
    Transient,
    /// Short runs from small random perturbations of the transient's last section (default:
    /// every pair is close to the fixed point, so the fit sees the linearised map).
    #[default]
    Perturbed,
}

impl std::str::FromStr for Samples {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "transient" => Ok(Self::Transient),
            "perturbed" => Ok(Self::Perturbed),
            other => Err(format!("unknown samples `{other}` (expected `transient` or `perturbed`)")),
        }
    }
}

/// What a run does, judged from its sections and multipliers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Classification {
    /// A fixed point of the map with max|λ| < 1: an asymptotically stable limit cycle of period T.
    StableLimitCycle,
    /// A fixed point of the map with max|λ| ≥ 1: a periodic orbit that perturbations leave.
    UnstablePeriodic,
    /// No fixed point, but the sections settle onto a cycle of `periods` ≥ 2 map iterations (a
    /// period-doubled or longer limit cycle; not stable in the paper's Fig. 13 sense).
    Subharmonic {
        /// Map iterations per repetition.
        periods: usize,
    },
    /// Bounded but neither periodic nor converging (the paper's "chaotic").
    Chaotic,
    /// The state became non-finite or grew without bound.
    Diverged,
}

impl Classification {
    /// The snake-case name used by the bindings and CSV files.
    pub fn name(&self) -> &'static str {
        match self {
            Self::StableLimitCycle => "stable_limit_cycle",
            Self::UnstablePeriodic => "unstable_periodic",
            Self::Subharmonic { .. } => "subharmonic",
            Self::Chaotic => "chaotic",
            Self::Diverged => "diverged",
        }
    }

    /// Stable in the paper's sense: a period-T limit cycle with max|λ| < 1.
    pub fn is_stable(&self) -> bool {
        *self == Self::StableLimitCycle
    }
}

/// Options of [`analyse`] (defaults in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetOptions {
    /// Estimator [shooting].
    pub method: Method,
    /// Coordinates the least squares fits (shooting always works in the closed state)
    /// [closed].
    pub coords: SectionState,
    /// Samples the least squares fits [perturbed].
    pub samples: Samples,
    /// Periods of the transient from the start [40].
    pub transient_periods: usize,
    /// Leading transient sections left out of a transient fit [0].
    pub skip_periods: usize,
    /// Size of the random perturbations, in scale units (uniform in ±this per component) [1e-4].
    pub perturbation: Real,
    /// Number of perturbed runs; 0 means 3 × dim [0].
    pub perturbed_runs: usize,
    /// Periods per perturbed run [1].
    pub perturbed_periods: usize,
    /// Seed of the perturbations [0].
    pub seed: u64,
    /// Relative singular-value cut-off of the least squares [1e-9].
    pub rcond: Real,
    /// Newton and difference-step options of the shooting.
    pub shooting: ShootingOptions,
}

impl Default for FloquetOptions {
    fn default() -> Self {
        Self {
            method: Method::Shooting,
            coords: SectionState::Closed,
            samples: Samples::Perturbed,
            transient_periods: 40,
            skip_periods: 0,
            perturbation: 1e-4,
            perturbed_runs: 0,
            perturbed_periods: 1,
            seed: 0,
            rcond: 1e-9,
            shooting: ShootingOptions::default(),
        }
    }
}

/// Everything [`analyse`] finds about one run.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetAnalysis {
    /// The options used.
    pub options: FloquetOptions,
    /// The reference period T (s).
    pub period: Real,
    /// Names of the coordinates of `fixed_point`, `jacobian` and `sections`.
    pub names: Vec<&'static str>,
    /// The verdict.
    pub classification: Classification,
    /// Floquet multipliers, by decreasing modulus (empty if none were estimated).
    pub multipliers: Vec<Complex<Real>>,
    /// max|λ| (NaN if there are no multipliers).
    pub max_abs: Real,
    /// The fixed point, in `names` coordinates.
    pub fixed_point: Option<Vec<Real>>,
    /// The Jacobian of the map, in `names` coordinates.
    pub jacobian: Option<DMatrix<Real>>,
    /// Settling time T ln 0.02 / ln max|λ| (s), if max|λ| < 1.
    pub settling_time_s: Option<Real>,
    /// Settling time measured on the transient from the start by the 2 % criterion (s).
    pub measured_settling_s: Option<Real>,
    /// Settling time measured by the same criterion on a run of `transient_periods` from a
    /// small random perturbation ([`SETTLING_PERTURBATION`] scale units, seeded by `seed`) of
    /// the fixed point, for stable cycles (s): the linear regime, where it should be close to
    /// `settling_time_s` (longer when the fast modes first cancel the slow one in a component).
    pub perturbed_settling_s: Option<Real>,
    /// Least squares: condition number of the centred, scaled regressor.
    pub condition: Option<Real>,
    /// Least squares: rank used.
    pub rank: Option<usize>,
    /// Least squares: relative residual of the fit.
    pub relative_residual: Option<Real>,
    /// Shooting: Newton iterations.
    pub iterations: Option<usize>,
    /// Shooting: final scaled residual |P(z) − z|.
    pub residual: Option<Real>,
    /// Shooting: relative change of the scaled Jacobian with a 10× difference step.
    pub fd_sensitivity: Option<Real>,
    /// Shooting: change of max|λ| with a 10× difference step.
    pub fd_max_abs_change: Option<Real>,
    /// The period (in map iterations) the transient's tail repeats with, if any.
    pub tail_period: Option<usize>,
    /// The transient's sections, in `names` coordinates (empty if it diverged at once).
    pub sections: Vec<Vec<Real>>,
    /// Why the run counts as diverged.
    pub diverged: Option<String>,
}

/// Smallest k ≤ `max_k` with the last 2k samples repeating with period k to within `tol` of
/// `scale` (max norm); `None` if there is none.
pub fn tail_period(samples: &[Vec<Real>], scale: &[Real], tol: Real, max_k: usize) -> Option<usize> {
    let n = samples.len();
    (1..=max_k).find(|&k| {
        n >= 3 * k
            && (n - 2 * k..n).all(|i| {
                samples[i].iter().zip(&samples[i - k]).zip(scale).all(|((a, b), s)| (a - b).abs() <= tol * s)
            })
    })
}

/// The measured settling time of the transient onto the analysis' fixed point, if any.
fn settling_on<S: PeriodicSystem + ?Sized>(
    system: &S,
    a: &FloquetAnalysis,
    coords: SectionState,
) -> Result<Option<Real>, ModelError> {
    let Some(xf) = a.fixed_point.as_deref().filter(|x| x.iter().all(|v| v.is_finite())) else {
        return Ok(None);
    };
    let floor: Vec<Real> = system.observed_scale(coords)?.iter().map(|v| 1e-9 * v).collect();
    Ok(measured_settling(&a.sections, xf, &floor, a.period))
}

/// The section z_i whose next section is closest to it (least scaled max |z_{i+1} − z_i|, the
/// latest on ties): the Newton start. For a converging run it is the last; for a chaotic or
/// diverging one, the closest return to a period-T orbit.
pub fn closest_return(samples: &[Vec<Real>], scale: &[Real]) -> Vec<Real> {
    let dist = |a: &Vec<Real>, b: &Vec<Real>| {
        a.iter().zip(b).zip(scale).map(|((a, b), w)| ((a - b) / w).abs()).fold(0.0, Real::max)
    };
    let mut best = (Real::INFINITY, samples.len().saturating_sub(1));
    for i in 0..samples.len().saturating_sub(1) {
        let d = dist(&samples[i + 1], &samples[i]);
        if d <= best.0 {
            best = (d, i);
        }
    }
    samples[best.1].clone()
}

/// Whether the last of `samples` is within 1e-3 of the largest scaled distance of any sample
/// from `center` (a run converging onto it).
pub fn converges(samples: &[Vec<Real>], center: &[Real], scale: &[Real]) -> bool {
    let dist = |s: &Vec<Real>| scaled_distance(s, center, scale);
    let largest = samples.iter().map(dist).fold(0.0, Real::max);
    samples.last().is_some_and(|s| largest > 0.0 && dist(s) <= 1e-3 * largest)
}

/// Ratio of the largest scaled distance from `center` over the second half of `samples` to
/// that over the first half (∞ if the first half sits on `center`).
pub fn growth(samples: &[Vec<Real>], center: &[Real], scale: &[Real]) -> Real {
    let dist = |s: &Vec<Real>| scaled_distance(s, center, scale);
    let half = samples.len() / 2;
    let first = samples[..half].iter().map(dist).fold(0.0, Real::max);
    let second = samples[half..].iter().map(dist).fold(0.0, Real::max);
    ratio(second, first)
}

/// The distance of `sample` from `center` in the max norm, each component over its `scale`.
pub fn scaled_distance(sample: &[Real], center: &[Real], scale: &[Real]) -> Real {
    sample.iter().zip(center).zip(scale).map(|((a, b), w)| ((a - b) / w).abs()).fold(0.0, Real::max)
}

/// `later / earlier` of two distances: ∞ if only the later is off the centre, 1 if neither is.
pub fn ratio(later: Real, earlier: Real) -> Real {
    if earlier > 0.0 {
        later / earlier
    } else if later > 0.0 {
        Real::INFINITY
    } else {
        1.0
    }
}

/// The class of a run from its transient sections, the tail period, the period-T orbit
/// (fixed point, max|λ|) if one was found, and whether the run settles (a tail of period 1, or
/// [`converges`] onto the orbit); the rules are in the module docs. `proven` says
/// whether the orbit is a solution of P(z) = z (shooting) rather than a fit (lstsq).
pub fn classify(
    samples: &[Vec<Real>],
    scale: &[Real],
    tail: Option<usize>,
    orbit: Option<(&[Real], Real)>,
    settles: bool,
    proven: bool,
) -> Classification {
    match (orbit, tail) {
        (Some((_, m)), _) if m < 1.0 && (proven || settles) => Classification::StableLimitCycle,
        (_, Some(k)) if k >= 2 => Classification::Subharmonic { periods: k },
        (Some((z, m)), t) if m >= 1.0 && (t == Some(1) || growth(samples, z, scale) > 2.0) => {
            Classification::UnstablePeriodic
        }
        (None, _) if settles => Classification::StableLimitCycle,
        _ => Classification::Chaotic,
    }
}

/// Deterministic uniform numbers in [−1, 1) (the SplitMix64 stream of [`crate::rng`]), for the
/// perturbed samples.
struct SplitMix(u64);

impl SplitMix {
    fn next_signed(&mut self) -> Real {
        (splitmix64(&mut self.0) >> 11) as Real / (1u64 << 52) as Real - 1.0
    }
}

fn check(o: &FloquetOptions) -> Result<(), ModelError> {
    if o.transient_periods < 4 {
        return Err(ModelError::option("transient_periods", o.transient_periods as Real, "must be >= 4"));
    }
    if o.skip_periods >= o.transient_periods {
        return Err(ModelError::option(
            "skip_periods",
            o.skip_periods as Real,
            "must be < transient_periods",
        ));
    }
    if !(o.perturbation.is_finite() && o.perturbation > 0.0) {
        return Err(ModelError::option("perturbation", o.perturbation, "must be finite and > 0"));
    }
    if o.perturbed_periods == 0 {
        return Err(ModelError::option("perturbed_periods", 0.0, "must be >= 1"));
    }
    Ok(())
}

/// Copies of a transient section held at once: the system's own record of the run, the
/// orbit's, the sections in the sampled coordinates, and the bindings' array of them.
const TRANSIENT_COPIES: Real = 4.0;

/// The memory (bytes) an analysis of a system of dimension `dim` holds for its section samples
/// at its peak: the transient's ([`TRANSIENT_COPIES`] copies), then the perturbed runs' (two:
/// the run and its sampled coordinates) with the least squares. Each section is a `Vec` of
/// `dim` numbers.
fn request_bytes(o: &FloquetOptions, dim: usize) -> (Real, Real) {
    let section = (std::mem::size_of::<Vec<Real>>() + dim * std::mem::size_of::<Real>()) as Real;
    let transient = TRANSIENT_COPIES * (o.transient_periods as Real + 1.0) * section;
    let runs = if o.perturbed_runs == 0 { 3 * dim } else { o.perturbed_runs } as Real;
    let perturbed = match (o.method, o.samples) {
        (Method::Lstsq, Samples::Perturbed) => 2.0 * runs * (o.perturbed_periods as Real + 1.0) * section,
        _ => 0.0,
    };
    (transient, perturbed)
}

/// The analysis' samples must fit in [`crate::budget::MAX_REQUEST_BYTES`]: the error names
/// `transient_periods`, or for the perturbed runs the larger of `perturbed_runs` and
/// `perturbed_periods`.
fn check_memory(o: &FloquetOptions, dim: usize) -> Result<(), ModelError> {
    let (transient, perturbed) = request_bytes(o, dim);
    let section = (std::mem::size_of::<Vec<Real>>() + dim * std::mem::size_of::<Real>()) as Real;
    if transient >= perturbed {
        let periods = o.transient_periods;
        return crate::budget::check("transient_periods", periods, transient + perturbed, || {
            format!(
                "a transient of {periods} periods: {} sections of {dim} numbers, {} each, held in \
                 {TRANSIENT_COPIES} copies",
                periods + 1,
                crate::budget::shown(section)
            )
        });
    }
    let runs = if o.perturbed_runs == 0 { 3 * dim } else { o.perturbed_runs };
    let (name, value) = if o.perturbed_runs >= o.perturbed_periods {
        ("perturbed_runs", o.perturbed_runs)
    } else {
        ("perturbed_periods", o.perturbed_periods)
    };
    crate::budget::check(name, value, transient + perturbed, || {
        format!(
            "{runs} perturbed runs of {} periods: {} sections of {dim} numbers, {} each, held in two copies",
            o.perturbed_periods,
            runs as Real * (o.perturbed_periods as Real + 1.0),
            crate::budget::shown(section)
        )
    })
}

/// Run the transient, estimate the multipliers with `options.method` and classify the run
/// (see the module docs for the rules). Errors are bad options (samples too many to hold in
/// [`crate::budget::MAX_REQUEST_BYTES`] among them, refused first) or an unsupported combination
/// (shooting or perturbed samples on a system without a smooth map, the paper state on a
/// system without one); a blow-up is a [`Classification::Diverged`] result, not an error.
pub fn analyse<S: PeriodicSystem + ?Sized>(
    system: &S,
    options: &FloquetOptions,
) -> Result<FloquetAnalysis, ModelError> {
    let o = *options;
    check(&o)?;
    check_memory(&o, system.dim())?;
    let needs_map = o.method == Method::Shooting || o.samples == Samples::Perturbed;
    if needs_map && !system.smooth_map() {
        return Err(ModelError::Unsupported(
            "this method needs a smooth one-period map (for the planar robot: regularized friction); \
             use lstsq with transient samples"
                .into(),
        ));
    }
    let coords = if o.method == Method::Shooting { SectionState::Closed } else { o.coords };
    let names = system.observed_names(coords)?;
    let period = system.period();
    let scale = system.scale();
    let observe_all =
        |zs: &[Vec<Real>]| zs.iter().map(|z| system.observe(z, coords)).collect::<Result<Vec<_>, _>>();
    let mut out = FloquetAnalysis {
        options: o,
        period,
        names,
        classification: Classification::Diverged,
        multipliers: Vec::new(),
        max_abs: Real::NAN,
        fixed_point: None,
        jacobian: None,
        settling_time_s: None,
        measured_settling_s: None,
        perturbed_settling_s: None,
        condition: None,
        rank: None,
        relative_residual: None,
        iterations: None,
        residual: None,
        fd_sensitivity: None,
        fd_max_abs_change: None,
        tail_period: None,
        sections: Vec::new(),
        diverged: None,
    };

    let start = system.start()?;
    let transient = match system.orbit(&start, o.transient_periods) {
        Ok(t) => t,
        Err(e @ ModelError::Diverged { .. }) => {
            out.diverged = Some(e.to_string());
            return Ok(out);
        }
        Err(e) => return Err(e),
    };
    out.sections = observe_all(&transient)?;
    let unbounded = transient.iter().flatten().zip(scale.iter().cycle()).any(|(v, s)| v.abs() > 1e6 * s);
    if unbounded {
        out.diverged = Some("a section state exceeded 1e6 times its scale".into());
        return Ok(out);
    }
    let tail = tail_period(&transient, &scale, 1e-6, MAX_TAIL_PERIOD);
    out.tail_period = tail;
    let last = transient.last().expect("an orbit has periods + 1 samples").clone();
    // The closed state the perturbed runs start around.
    let mut reference = last.clone();
    match o.method {
        Method::Shooting => {
            let fit = match shooting(system, &closest_return(&transient, &scale), &o.shooting) {
                Ok(fit) => fit,
                Err(e @ ModelError::Diverged { .. }) => {
                    out.diverged = Some(e.to_string());
                    return Ok(out);
                }
                Err(e) => return Err(e),
            };
            reference = fit.fixed_point.clone();
            out.iterations = Some(fit.iterations);
            out.residual = Some(fit.residual);
            if fit.converged {
                out.max_abs = max_abs(&fit.multipliers);
                out.fd_sensitivity = fit.fd_sensitivity;
                out.fd_max_abs_change = fit.fd_max_abs_change;
                out.multipliers = fit.multipliers;
                out.jacobian = Some(fit.jacobian);
                out.fixed_point = Some(fit.fixed_point);
            }
            out.measured_settling_s = settling_on(system, &out, coords)?;
            let orbit = out.fixed_point.as_deref().map(|z| (z, out.max_abs));
            let settles = tail == Some(1) || orbit.is_some_and(|(z, _)| converges(&transient, z, &scale));
            out.classification = classify(&transient, &scale, tail, orbit, settles, true);
        }
        Method::Lstsq => {
            let runs = match o.samples {
                Samples::Transient => vec![out.sections[o.skip_periods..].to_vec()],
                Samples::Perturbed => {
                    let n_runs = if o.perturbed_runs == 0 { 3 * system.dim() } else { o.perturbed_runs };
                    let mut rng = SplitMix(o.seed);
                    let mut runs = Vec::with_capacity(n_runs);
                    for _ in 0..n_runs {
                        let z0: Vec<Real> = last
                            .iter()
                            .zip(&scale)
                            .map(|(v, s)| v + o.perturbation * s * rng.next_signed())
                            .collect();
                        match system.orbit(&z0, o.perturbed_periods) {
                            Ok(run) => runs.push(observe_all(&run)?),
                            Err(e @ ModelError::Diverged { .. }) => {
                                out.diverged = Some(e.to_string());
                                return Ok(out);
                            }
                            Err(e) => return Err(e),
                        }
                    }
                    runs
                }
            };
            let fit = lstsq(&runs, o.rcond)?;
            out.max_abs = max_abs(&fit.multipliers);
            out.condition = Some(fit.condition);
            out.rank = Some(fit.rank);
            out.relative_residual = Some(fit.relative_residual);
            out.multipliers = fit.multipliers;
            out.jacobian = Some(fit.jacobian);
            out.fixed_point = Some(fit.fixed_point.as_slice().to_vec());
            out.measured_settling_s = settling_on(system, &out, coords)?;
            let obs_scale = system.observed_scale(coords)?;
            let xf = out.fixed_point.as_deref().filter(|x| x.iter().all(|v| v.is_finite()));
            let orbit = xf.map(|x| (x, out.max_abs));
            let settles = tail == Some(1) || xf.is_some_and(|x| converges(&out.sections, x, &obs_scale));
            out.classification = classify(&out.sections, &obs_scale, tail, orbit, settles, false);
        }
    }
    if out.classification.is_stable() {
        out.settling_time_s = settling_from_multiplier(out.max_abs, period);
        if out.fixed_point.is_some() {
            let mut rng = SplitMix(o.seed.wrapping_add(0x005E_771E));
            let z0: Vec<Real> = reference
                .iter()
                .zip(&scale)
                .map(|(v, s)| v + SETTLING_PERTURBATION * s * rng.next_signed())
                .collect();
            if let Ok(run) = system.orbit(&z0, o.transient_periods) {
                let sections = observe_all(&run)?;
                let floor: Vec<Real> = system.observed_scale(coords)?.iter().map(|v| 1e-9 * v).collect();
                let xf = out.fixed_point.as_deref().expect("checked");
                out.perturbed_settling_s = measured_settling(&sections, xf, &floor, period);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;

    #[test]
    fn tail_period_finds_the_smallest_repetition() {
        let scale = [1.0];
        let p1: Vec<Vec<Real>> = (0..10).map(|i| vec![1.0 + math::powi(0.1, i)]).collect();
        assert_eq!(tail_period(&p1, &scale, 1e-6, 4), Some(1));
        let p2: Vec<Vec<Real>> = (0..10).map(|i| vec![(i % 2) as Real]).collect();
        assert_eq!(tail_period(&p2, &scale, 1e-6, 4), Some(2));
        let p3: Vec<Vec<Real>> = (0..12).map(|i| vec![(i % 3) as Real]).collect();
        assert_eq!(tail_period(&p3, &scale, 1e-6, 4), Some(3));
        let none: Vec<Vec<Real>> = (0..12).map(|i| vec![math::sin(i as Real)]).collect();
        assert_eq!(tail_period(&none, &scale, 1e-6, 4), None);
    }

    #[test]
    fn classification_rules() {
        let scale = [1.0];
        let center = [0.0];
        let decaying: Vec<Vec<Real>> = (0..30).map(|i| vec![math::powi(0.7, i)]).collect();
        let growing: Vec<Vec<Real>> = (0..20).map(|i| vec![math::powi(1.3, i)]).collect();
        // Wandering at 2 % of the first deviation: passes the 2 % settling rule, not `converges`.
        let wandering: Vec<Vec<Real>> =
            (0..20).map(|i| vec![if i == 0 { 1.0 } else { 0.015 * math::sin(i as Real) }]).collect();
        assert!(converges(&decaying, &center, &scale));
        assert!(!converges(&wandering, &center, &scale));
        let orbit = |m: Real| Some((&center[..], m));
        use Classification::*;
        assert_eq!(classify(&decaying, &scale, None, orbit(0.7), false, true), StableLimitCycle);
        assert_eq!(classify(&decaying, &scale, None, orbit(0.7), false, false), Chaotic, "an unproven fit");
        assert_eq!(classify(&decaying, &scale, None, orbit(0.7), true, false), StableLimitCycle);
        assert_eq!(classify(&growing, &scale, None, orbit(1.3), false, true), UnstablePeriodic);
        assert_eq!(classify(&wandering, &scale, None, orbit(1.2), false, true), Chaotic);
        assert_eq!(
            classify(&wandering, &scale, Some(2), orbit(1.2), false, true),
            Subharmonic { periods: 2 }
        );
        assert_eq!(classify(&wandering, &scale, None, None, false, true), Chaotic);
        assert_eq!(classify(&decaying, &scale, Some(1), None, true, true), StableLimitCycle);
    }

    #[test]
    fn splitmix_is_uniform_in_the_signed_unit_interval() {
        let mut r = SplitMix(7);
        let v: Vec<Real> = (0..10_000).map(|_| r.next_signed()).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<Real>() / v.len() as Real;
        assert!(mean.abs() < 0.03, "{mean}");
        let mut again = SplitMix(7);
        assert_eq!(again.next_signed(), v[0]);
    }
}
