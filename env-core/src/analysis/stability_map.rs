//! The stability map of the planar robot (paper Fig. 13, §IV; docs/model.md §8): every cell of a
//! sweep over footpad stiffness EI × joint damping K_d × running frequency is analysed by
//! [`analyse`] and keeps its multipliers and class. Cells run in parallel on rayon (the
//! `parallel` feature, through [`crate::batch::parallel`]) and are independent, each seeded
//! with `options.seed` + its index, so the map is bit-identical whatever the thread count, and
//! identical without the feature. [`stability_map_watched`] counts the finished cells in a
//! [`MapProgress`] that another thread may read (a progress bar) and stop (Ctrl-C).

use crate::analysis::poincare::PlanarPoincare;
use crate::analysis::stability::{analyse, Classification, FloquetOptions, FLOQUET_DT_S};
use crate::batch::parallel;
use crate::dynamics::contact::FrictionMode;
use crate::error::ModelError;
use crate::math::Real;
use crate::model::params::Params;
use crate::planar::{PlanarConfig, PlanarModel};
use nalgebra::Complex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// What to sweep.
///
/// ```
/// use env_core::prelude::*;
///
/// let spec = MapSpec {
///     base: Params { joint_contact: 0.0, ..Params::default() },
///     ei: vec![1.22e-3],
///     k_d: vec![0.003],
///     freq_hz: vec![5.0],
///     options: FloquetOptions { transient_periods: 10, ..FloquetOptions::default() },
///     ..MapSpec::default()
/// };
/// let map = stability_map(&spec)?;
/// assert!(map.stable_at_every_frequency(0, 0));
/// # Ok::<(), env_core::ModelError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    /// Every other parameter (default [`Params::default`]; the paper's model has
    /// `joint_contact = 0`).
    pub base: Params,
    /// Friction law (default regularized, a smooth map).
    pub friction: FrictionMode,
    /// Footpad stiffnesses EI (N m²).
    pub ei: Vec<Real>,
    /// Joint dampings K_d (N m s/rad).
    pub k_d: Vec<Real>,
    /// Running frequencies (Hz).
    pub freq_hz: Vec<Real>,
    /// Largest integration step (s) (default [`FLOQUET_DT_S`], finer than the planar default).
    pub dt_s: Real,
    /// Analysis of each cell.
    pub options: FloquetOptions,
}

impl Default for MapSpec {
    /// The paper's Fig. 13 axes: EI over the optimised range 7.65e-4…1.81e-3, K_d around the
    /// paper's 0.003, and every frequency 1…7 Hz.
    fn default() -> Self {
        Self {
            base: Params::default(),
            friction: FrictionMode::Regularized,
            ei: vec![7.65e-4, 1.0e-3, 1.22e-3, 1.5e-3, 1.81e-3],
            k_d: vec![0.001, 0.002, 0.003, 0.004, 0.005],
            freq_hz: (1..=7).map(Real::from).collect(),
            dt_s: FLOQUET_DT_S,
            options: FloquetOptions::default(),
        }
    }
}

/// One analysed cell.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    /// Footpad stiffness EI (N m²).
    pub ei: Real,
    /// Joint damping K_d (N m s/rad).
    pub k_d: Real,
    /// Running frequency (Hz).
    pub freq_hz: Real,
    /// The verdict.
    pub classification: Classification,
    /// max|λ| (NaN without multipliers).
    pub max_abs: Real,
    /// Floquet multipliers, by decreasing modulus.
    pub multipliers: Vec<Complex<Real>>,
    /// Settling time from max|λ| (s).
    pub settling_time_s: Option<Real>,
    /// Settling time measured on the transient from rest (s).
    pub measured_settling_s: Option<Real>,
    /// Settling time measured from a small perturbation of the fixed point (s).
    pub perturbed_settling_s: Option<Real>,
    /// Period of the transient's tail in map iterations, if it repeats.
    pub tail_period: Option<usize>,
}

/// The analysed sweep; cells in the order EI (outer), K_d, frequency (inner).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityMap {
    /// EI axis (N m²).
    pub ei: Vec<Real>,
    /// K_d axis (N m s/rad).
    pub k_d: Vec<Real>,
    /// Frequency axis (Hz).
    pub freq_hz: Vec<Real>,
    /// `ei.len() × k_d.len() × freq_hz.len()` cells.
    pub cells: Vec<MapCell>,
}

impl StabilityMap {
    /// The cell of EI index `i`, K_d index `j`, frequency index `k`.
    pub fn cell(&self, i: usize, j: usize, k: usize) -> &MapCell {
        &self.cells[(i * self.k_d.len() + j) * self.freq_hz.len() + k]
    }

    /// Fig. 13's criterion: a stable limit cycle at every frequency of the sweep.
    pub fn stable_at_every_frequency(&self, i: usize, j: usize) -> bool {
        (0..self.freq_hz.len()).all(|k| self.cell(i, j, k).classification.is_stable())
    }
}

/// Bytes a map holds per cell, an estimate with room to spare: the core's job, seed and cell
/// (≈ 0.3 kB with its multipliers), and the bindings' and the Python map's row of it (a dict of
/// seven values and a multiplier array, ≈ 1 kB).
pub const MAP_CELL_BYTES: usize = 2048;

/// Whether a map of `ei` × `k_d` × `freq_hz` values fits in
/// [`crate::budget::MAX_REQUEST_BYTES`] at [`MAP_CELL_BYTES`] a cell; the error names the
/// longest axis (the first of equals: shortening it shrinks the map most). The cells' own runs are checked by
/// [`analyse`], one per worker thread at a time.
pub fn check_grid(ei: usize, k_d: usize, freq_hz: usize) -> Result<(), ModelError> {
    let cells = ei as Real * k_d as Real * freq_hz as Real;
    let (name, len) = [("ei", ei), ("k_d", k_d), ("freq_hz", freq_hz)]
        .into_iter()
        .min_by_key(|&(_, len)| std::cmp::Reverse(len))
        .expect("three axes");
    crate::budget::check(name, format!("{len} values"), cells * MAP_CELL_BYTES as Real, || {
        format!(
            "a map of {ei} EI × {k_d} K_d × {freq_hz} frequencies is {cells:.3e} cells of {}",
            crate::budget::shown(MAP_CELL_BYTES as Real)
        )
    })
}

/// Analyse one cell: the planar robot with `spec.base`, EI `ei`, K_d `k_d` at `freq_hz`.
pub fn analyse_cell(
    spec: &MapSpec,
    ei: Real,
    k_d: Real,
    freq_hz: Real,
    seed: u64,
) -> Result<MapCell, ModelError> {
    let params = Params { ei, k_d, ..spec.base.clone() };
    let model = PlanarModel::new(params, spec.friction)?;
    let config = PlanarConfig { running_freq_hz: freq_hz, dt_s: spec.dt_s, ..PlanarConfig::default() };
    let system = PlanarPoincare::new(model, config)?;
    let a = analyse(&system, &FloquetOptions { seed, ..spec.options })?;
    Ok(MapCell {
        ei,
        k_d,
        freq_hz,
        classification: a.classification,
        max_abs: a.max_abs,
        multipliers: a.multipliers,
        settling_time_s: a.settling_time_s,
        measured_settling_s: a.measured_settling_s,
        perturbed_settling_s: a.perturbed_settling_s,
        tail_period: a.tail_period,
    })
}

/// Analyse every cell of `spec` (in parallel with the `parallel` feature).
pub fn stability_map(spec: &MapSpec) -> Result<StabilityMap, ModelError> {
    let map = stability_map_watched(spec, &MapProgress::default())?;
    Ok(map.expect("nothing stops an unwatched map"))
}

/// What a running [`stability_map_watched`] shares with other threads: the count of finished
/// cells, and a flag that stops it.
#[derive(Debug, Default)]
pub struct MapProgress {
    done: AtomicUsize,
    stop: AtomicBool,
}

impl MapProgress {
    /// Cells finished so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Skip every cell not yet started: the map then returns `Ok(None)` once the running cells
    /// have finished.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether [`MapProgress::stop`] was called.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// [`stability_map`], counting each finished cell in `progress`; `Ok(None)` if
/// [`MapProgress::stop`] was called before the last cell started. The cells and their order are
/// those of [`stability_map`]: the watch changes nothing but when the map ends.
///
/// ```
/// use env_core::analysis::stability_map::{stability_map_watched, MapProgress};
/// use env_core::prelude::*;
///
/// let spec = MapSpec {
///     base: Params { joint_contact: 0.0, ..Params::default() },
///     ei: vec![1.22e-3],
///     k_d: vec![0.003],
///     freq_hz: vec![7.0],
///     options: FloquetOptions { transient_periods: 8, ..FloquetOptions::default() },
///     ..MapSpec::default()
/// };
/// let progress = MapProgress::default();
/// assert!(stability_map_watched(&spec, &progress)?.is_some());
/// assert_eq!(progress.done(), 1);
/// progress.stop();
/// assert!(stability_map_watched(&spec, &progress)?.is_none());
/// # Ok::<(), env_core::ModelError>(())
/// ```
pub fn stability_map_watched(
    spec: &MapSpec,
    progress: &MapProgress,
) -> Result<Option<StabilityMap>, ModelError> {
    for (name, axis) in [("ei", &spec.ei), ("k_d", &spec.k_d), ("freq_hz", &spec.freq_hz)] {
        if axis.is_empty() {
            return Err(ModelError::option(name, 0.0, "the sweep needs at least one value"));
        }
    }
    check_grid(spec.ei.len(), spec.k_d.len(), spec.freq_hz.len())?;
    let jobs: Vec<(Real, Real, Real)> = spec
        .ei
        .iter()
        .flat_map(|&ei| spec.k_d.iter().flat_map(move |&kd| spec.freq_hz.iter().map(move |&f| (ei, kd, f))))
        .collect();
    let seeds: Vec<u64> = (0..jobs.len() as u64).map(|i| spec.options.seed.wrapping_add(i)).collect();
    let work: Vec<((Real, Real, Real), u64)> = jobs.into_iter().zip(seeds).collect();
    let cells = parallel::try_map(&work, |&((ei, kd, f), seed)| {
        if progress.stopped() {
            return Ok(None);
        }
        let cell = analyse_cell(spec, ei, kd, f, seed)?;
        progress.done.fetch_add(1, Ordering::Relaxed);
        Ok(Some(cell))
    })?;
    let Some(cells) = cells.into_iter().collect::<Option<Vec<MapCell>>>() else {
        return Ok(None);
    };
    Ok(Some(StabilityMap {
        ei: spec.ei.clone(),
        k_d: spec.k_d.clone(),
        freq_hz: spec.freq_hz.clone(),
        cells,
    }))
}
