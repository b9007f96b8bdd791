//! The footpad stiffness study of §III-B/C: the pressure each running frequency puts on a pad
//! (Eq. 14, from the dynamic water model), the lift lost to the pad's deflection under it
//! (Fig. 10), the distance per step on ground (Fig. 9), the cost Ψ of Eq. 15 that trades them
//! off (Fig. 11), and the lowest frequency at which the planar robot stays up on water.
//!
//! Decisions (docs/model.md §7 and where it is silent):
//! - The pressure of a frequency is the peak of D (Eq. 14) over the steady window of the planar
//!   robot running on water with a rigid pad (`pressure_ei`, default 1 N m²), as the paper takes
//!   it from its rigid-foot water model (its ref. 8); the beam analysis then adds the compliance.
//! - The water term uses the lifting length ratio: l_d/l0 clipped to [0, 1], and 0 for a beam
//!   folded back past its clamp (a reduction of 100 %, as in Fig. 10).
//! - s_max of a frequency is the largest distance per step over the EI values of the sweep.
//! - Every (EI, frequency) run is independent and runs in parallel; results keep their order.

use crate::batch::parallel;
use crate::dynamics::contact::FrictionMode;
use crate::error::ModelError;
use crate::math::{self, Real};
use crate::model::cantilever::lifting_length_ratio;
use crate::model::params::Params;
use crate::model::terrain::{Surface, Terrain};
use crate::planar::{PlanarConfig, PlanarModel};

/// Settings of the footpad study.
#[derive(Debug, Clone, PartialEq)]
pub struct FootpadStudy {
    /// Frequencies of the ground term (Hz) (Eq. 15: 1…7).
    pub ground_freqs_hz: Vec<Real>,
    /// Frequencies of the water term (Hz) (Eq. 15: 7…11).
    pub water_freqs_hz: Vec<Real>,
    /// Simulated time of each ground run (s).
    pub ground_duration_s: Real,
    /// Simulated time of each water run (s).
    pub water_duration_s: Real,
    /// Rigidity of the "rigid" pad the water pressure is measured with (N m²).
    pub pressure_ei: Real,
    /// Friction law of the ground runs.
    pub friction: FrictionMode,
}

impl Default for FootpadStudy {
    fn default() -> Self {
        Self {
            ground_freqs_hz: (1..=7).map(Real::from).collect(),
            water_freqs_hz: (7..=11).map(Real::from).collect(),
            ground_duration_s: 6.0,
            water_duration_s: 2.0,
            pressure_ei: 1.0,
            friction: FrictionMode::Regularized,
        }
    }
}

/// Everything Ψ is made of, per EI value of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct FootpadCost {
    /// The EI values (N m²).
    pub ei: Vec<Real>,
    /// Distance per step (m), `[ei][ground frequency]`.
    pub distance_per_step: Vec<Vec<Real>>,
    /// s_max per ground frequency (m).
    pub s_max: Vec<Real>,
    /// Peak pad pressure per water frequency (Pa).
    pub peak_pressure: Vec<Real>,
    /// Projected length ratio l_d/l0 clipped to [0, 1], `[ei][water frequency]`.
    pub length_ratio: Vec<Vec<Real>>,
    /// Σ over water frequencies of (1 − l_d/l0)².
    pub water_term: Vec<Real>,
    /// Σ over ground frequencies of (1 − s/s_max)².
    pub ground_term: Vec<Real>,
}

impl FootpadCost {
    /// Ψ of Eq. 15 for weights (w_w, w_g), per EI.
    pub fn psi(&self, w_w: Real, w_g: Real) -> Vec<Real> {
        self.water_term
            .iter()
            .zip(&self.ground_term)
            .map(|(w, g)| (w_w * w + w_g * g) / (w_w + w_g))
            .collect()
    }

    /// The EI value of the sweep with the smallest Ψ, and that Ψ.
    pub fn minimiser(&self, w_w: Real, w_g: Real) -> (Real, Real) {
        let psi = self.psi(w_w, w_g);
        let i = (0..psi.len()).min_by(|&a, &b| psi[a].total_cmp(&psi[b])).unwrap_or(0);
        (self.ei[i], psi[i])
    }
}

fn check_values(name: &str, values: &[Real]) -> Result<(), ModelError> {
    if values.is_empty() {
        return Err(ModelError::option(name, 0.0, "needs at least one value"));
    }
    match values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        Some(&v) => Err(ModelError::option(name, v, "every value must be finite and > 0")),
        None => Ok(()),
    }
}

/// Bytes a grid of [`distance_per_step_grid`] holds per cell, an estimate with room to spare:
/// the core's job and result (24 B) and the bindings' list of lists of floats (≈ 32 B).
pub const GRID_CELL_BYTES: usize = 64;

/// Distance per step (m) on ground for every EI × frequency, `[ei][freq]`. The grid must fit in
/// [`crate::budget::MAX_REQUEST_BYTES`] at [`GRID_CELL_BYTES`] a cell (the error names the
/// longer axis); each cell's run is checked on its own, one per worker thread at a time.
pub fn distance_per_step_grid(
    params: &Params,
    friction: FrictionMode,
    ei_values: &[Real],
    freqs_hz: &[Real],
    duration_s: Real,
) -> Result<Vec<Vec<Real>>, ModelError> {
    check_values("ei_values", ei_values)?;
    check_values("freqs_hz", freqs_hz)?;
    let (n_ei, n_f) = (ei_values.len(), freqs_hz.len());
    let (name, len) = if n_ei >= n_f { ("ei_values", n_ei) } else { ("freqs_hz", n_f) };
    let bytes = n_ei as Real * n_f as Real * GRID_CELL_BYTES as Real;
    crate::budget::check(name, format!("{len} values"), bytes, || {
        format!("a grid of {n_ei} EI × {n_f} frequencies is {:.3e} cells", n_ei as Real * n_f as Real)
    })?;
    let cells: Vec<(Real, Real)> =
        ei_values.iter().flat_map(|&ei| freqs_hz.iter().map(move |&f| (ei, f))).collect();
    let s = parallel::try_map(&cells, |&(ei, f)| {
        let model = PlanarModel::new(Params { ei, ..params.clone() }, friction)?;
        let config = PlanarConfig { running_freq_hz: f, duration_s, ..PlanarConfig::default() };
        Ok(model.run(&config)?.summary.distance_per_step_m)
    })?;
    Ok(s.chunks(freqs_hz.len()).map(<[Real]>::to_vec).collect())
}

/// Peak pad pressure D (Pa) of the planar robot running on water at each frequency with a pad
/// of rigidity `pressure_ei` (a sunk robot's pressure is its peak before sinking).
pub fn peak_pressures(
    params: &Params,
    freqs_hz: &[Real],
    duration_s: Real,
    pressure_ei: Real,
) -> Result<Vec<Real>, ModelError> {
    check_values("freqs_hz", freqs_hz)?;
    parallel::try_map(freqs_hz, |&f| {
        let model =
            PlanarModel::new(Params { ei: pressure_ei, ..params.clone() }, FrictionMode::Regularized)?
                .with_terrain(Terrain::uniform(Surface::Water));
        let config = PlanarConfig { running_freq_hz: f, duration_s, ..PlanarConfig::default() };
        Ok(model.run(&config)?.summary.peak_pressure_pa)
    })
}

/// Ψ's terms for every EI of `ei_values` (Eq. 15; docs/model.md §7). `params` supplies everything but
/// EI (pad length r_l and width 2 r_f for the beam).
pub fn footpad_cost(
    params: &Params,
    ei_values: &[Real],
    study: &FootpadStudy,
) -> Result<FootpadCost, ModelError> {
    let s = distance_per_step_grid(
        params,
        study.friction,
        ei_values,
        &study.ground_freqs_hz,
        study.ground_duration_s,
    )?;
    let pressure = peak_pressures(params, &study.water_freqs_hz, study.water_duration_s, study.pressure_ei)?;
    let n_g = study.ground_freqs_hz.len();
    let s_max: Vec<Real> =
        (0..n_g).map(|k| s.iter().map(|row| row[k]).fold(Real::NEG_INFINITY, Real::max)).collect();
    let mut length_ratio = Vec::with_capacity(ei_values.len());
    for &ei in ei_values {
        let row = pressure
            .iter()
            .map(|&d| lifting_length_ratio(ei, d, params.r_l, 2.0 * params.r_f))
            .collect::<Result<Vec<_>, _>>()?;
        length_ratio.push(row);
    }
    let water_term =
        length_ratio.iter().map(|row| row.iter().map(|r| math::powi(1.0 - r, 2)).sum()).collect();
    let ground_term = s
        .iter()
        .map(|row| {
            row.iter().zip(&s_max).map(|(s, m)| if *m > 0.0 { math::powi(1.0 - s / m, 2) } else { 1.0 }).sum()
        })
        .collect();
    Ok(FootpadCost {
        ei: ei_values.to_vec(),
        distance_per_step: s,
        s_max,
        peak_pressure: pressure,
        length_ratio,
        water_term,
        ground_term,
    })
}

/// Whether the planar robot with `params` stays up (its body never meets the water) for
/// `duration_s` running on water at `freq_hz`.
pub fn stays_up_on_water(params: &Params, freq_hz: Real, duration_s: Real) -> Result<bool, ModelError> {
    let model = PlanarModel::new(params.clone(), FrictionMode::Regularized)?
        .with_terrain(Terrain::uniform(Surface::Water));
    let config = PlanarConfig { running_freq_hz: freq_hz, duration_s, ..PlanarConfig::default() };
    Ok(model.run(&config)?.summary.sank_time_s.is_none())
}

/// The lowest crank frequency in [`lo_hz`, `hi_hz`] at which the planar robot stays up on
/// water for `duration_s`, by bisection to within `tol_hz` (the returned frequency stays up;
/// one `tol_hz` below it did not). `None` if it sinks even at `hi_hz`. Assumes that staying up
/// is monotone in the frequency over the bracket.
pub fn min_running_frequency(
    params: &Params,
    lo_hz: Real,
    hi_hz: Real,
    tol_hz: Real,
    duration_s: Real,
) -> Result<Option<Real>, ModelError> {
    if !(lo_hz.is_finite() && lo_hz > 0.0) {
        return Err(ModelError::option("lo_hz", lo_hz, "must be finite and > 0"));
    }
    if !(hi_hz.is_finite() && hi_hz > lo_hz) {
        return Err(ModelError::option("hi_hz", hi_hz, "must be finite and > lo_hz"));
    }
    if hi_hz > params.motor_max_freq_hz {
        let f_max = params.motor_max_freq_hz;
        let why = format!("must be <= params.motor_max_freq_hz = {f_max} (the cranks' limit)");
        return Err(ModelError::option("hi_hz", hi_hz, &why));
    }
    if !(tol_hz.is_finite() && tol_hz > 0.0) {
        return Err(ModelError::option("tol_hz", tol_hz, "must be finite and > 0"));
    }
    if !stays_up_on_water(params, hi_hz, duration_s)? {
        return Ok(None);
    }
    if stays_up_on_water(params, lo_hz, duration_s)? {
        return Ok(Some(lo_hz));
    }
    let (mut lo, mut hi) = (lo_hz, hi_hz);
    while hi - lo > tol_hz {
        let mid = 0.5 * (lo + hi);
        if stays_up_on_water(params, mid, duration_s)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psi_weights_the_terms_as_eq_15() {
        let c = FootpadCost {
            ei: vec![1.0, 2.0],
            distance_per_step: vec![],
            s_max: vec![],
            peak_pressure: vec![],
            length_ratio: vec![],
            water_term: vec![0.2, 0.0],
            ground_term: vec![0.0, 0.4],
        };
        assert_eq!(c.psi(1.0, 1.0), vec![0.1, 0.2]);
        assert_eq!(c.psi(2.0, 1.0), vec![0.4 / 3.0, 0.4 / 3.0]);
        assert_eq!(c.minimiser(1.0, 1.0), (1.0, 0.1));
    }

    #[test]
    fn bad_sweeps_name_themselves() {
        let p = Params::default();
        assert!(matches!(distance_per_step_grid(&p, FrictionMode::Regularized, &[], &[1.0], 1.0),
            Err(ModelError::InvalidOption { name, .. }) if name == "ei_values"));
        assert!(matches!(peak_pressures(&p, &[-1.0], 1.0, 1.0),
            Err(ModelError::InvalidOption { name, .. }) if name == "freqs_hz"));
        assert!(matches!(min_running_frequency(&p, 5.0, 2.0, 0.1, 1.0),
            Err(ModelError::InvalidOption { name, .. }) if name == "hi_hz"));
    }
}
