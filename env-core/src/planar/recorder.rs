//! What a planar run returns (Figs. 6–9): the trajectory, one row per recorded step
//! ([`PlanarRun`]), and its summaries over the steady window ([`PlanarSummary`]: distance per
//! step, contact and double-support fractions, lift and pressure on water, the time to steady
//! state by the paper's 2 % rule of §IV-B), collected step by step by the run loop's recorder.

use super::evaluation::Eval;
use super::model::{PlanarConfig, PlanarModel, LEGS_PER_PAIR, PAIRS, STATE_LEN};
use crate::dynamics::contact::normal_energy;
use crate::dynamics::leg_contact::{point_stiffness, POINTS};
use crate::math::{Real, Vec2};
use std::f64::consts::{PI, TAU};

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

/// Collects one row per step during a run, then downsamples and summarises.
pub(super) struct Recorder {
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
    /// Bytes the recorder holds per integration step (its eight columns).
    pub(super) const BYTES_PER_STEP: usize = size_of::<Real>() * 3
        + size_of::<[Real; STATE_LEN]>()
        + size_of::<[Real; PAIRS]>() * 2
        + size_of::<[Vec2; PAIRS]>()
        + size_of::<[bool; PAIRS]>();

    /// Bytes of one kept sample of a [`PlanarRun`] (its eleven columns and its index).
    pub(super) const BYTES_PER_SAMPLE: usize = size_of::<Real>() * 3
        + size_of::<[Real; STATE_LEN]>()
        + size_of::<[Real; PAIRS]>() * 6
        + size_of::<[bool; PAIRS]>()
        + size_of::<usize>();

    pub(super) fn with_capacity(n: usize) -> Self {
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
    pub(super) fn push(&mut self, model: &PlanarModel, t: Real, x: &[Real; STATE_LEN], ev: &Eval) -> bool {
        let p = &model.params;
        let stiffness = point_stiffness(p);
        let pad = &model.pad;
        let mut e = 0.5 * model.mass * (x[2] * x[2] + x[3] * x[3]) + model.mass * p.gravity * x[1];
        for j in 0..PAIRS {
            let (th, dth) = (x[4 + 2 * j], x[5 + 2 * j]);
            let pad_e = 0.5 * pad.inertia_eff * dth * dth
                + pad.elastic_energy(th)
                + pad.weight_potential(ev.phi[j], th)
                + (0..POINTS)
                    .filter(|_| !ev.over_water[j])
                    .map(|i| normal_energy(-ev.point_y[j][i], stiffness[i]))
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

    pub(super) fn summary(&self, config: &PlanarConfig, dt: Real, spp: usize) -> PlanarSummary {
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

    pub(super) fn finish(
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
    use crate::math;

    #[test]
    fn steady_state_index_follows_the_two_percent_rule() {
        // Geometric convergence 0.5^i toward 1: below 2 % of the first deviation from i = 6.
        let s: Vec<[Real; 6]> = (0..30).map(|i| [1.0 + math::powi(0.5, i); 6]).collect();
        assert_eq!(steady_state_index(&s), Some(6));
        // Alternating, never settling.
        let s: Vec<[Real; 6]> = (0..30).map(|i| [if i % 2 == 0 { 1.0 } else { -1.0 }; 6]).collect();
        assert_eq!(steady_state_index(&s), None);
    }
}
