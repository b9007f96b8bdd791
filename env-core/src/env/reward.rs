//! The reward of one control step, as the sum of eight separately reported terms:
//!
//! r = w_v v̄_x − w_e P̄ − w_a (roll² + pitch²) + w_alive [no failure]
//!     + w_success [success] − w_failure [failure] + w_p Δx_max − w_Δ ⟨Δa²⟩
//!
//! - v̄_x = Δx / control_dt: mean forward (+x, world) COM speed over the control step (m/s);
//! - P̄: mean electrical power drawn from the supply over the control step (W), the energy
//!   ∫max(Σ_i V_i i_i, 0) dt the robot integrates with its state (docs/model.md §9.2), over
//!   `control_dt` (kinematic cranks: the mean absolute mechanical power Σ|P_i|);
//! - roll, pitch (rad): the body's attitude at the end of the control step;
//! - the alive bonus is paid unless the step ends the episode by a failure (flip, sinking,
//!   divergence); a success or a truncation still earns it.
//!
//! - Δx_max (m): how much further the COM got than it ever had in the episode (≥ 0);
//! - ⟨Δa²⟩: the mean over the four action entries of the squared change from the previous
//!   control step's command, in action units (frequency 2Δf/11, offsets Δφ/π wrapped to
//!   (−1, 1]); the first step compares with the command at reset.
//!
//! Both rates divide by the nominal `control_dt`, also when the episode ends part-way through
//! the control step. The weights are [`RewardWeights`]; the success, failure, progress and
//! action-rate weights are 0 by default (the four-term reward).

use crate::env::config::RewardWeights;
use crate::math::Real;

/// What one control step did, as the reward reads it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// Mean forward COM speed over the step (m/s).
    pub forward_speed: Real,
    /// Mean electrical power drawn (W).
    pub power: Real,
    /// Roll at the end of the step (rad).
    pub roll: Real,
    /// Pitch at the end of the step (rad).
    pub pitch: Real,
    /// The step ended the episode in a failure.
    pub failed: bool,
    /// The step reached the end of the track.
    pub succeeded: bool,
    /// Gain of the episode's furthest COM x (m, ≥ 0).
    pub new_ground: Real,
    /// Mean squared change of the action from the previous step (action units²).
    pub action_change: Real,
}

/// The eight weighted terms of one control step's reward (their sum is the reward).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms {
    /// w_v v̄_x (≥ 0 when moving forward).
    pub forward: Real,
    /// −w_e P̄ (≤ 0).
    pub energy: Real,
    /// −w_a (roll² + pitch²) (≤ 0).
    pub attitude: Real,
    /// w_alive, or 0 on a failure.
    pub alive: Real,
    /// w_success on the step that reaches the end, else 0.
    pub success: Real,
    /// −w_failure on the step that fails, else 0 (≤ 0).
    pub failure: Real,
    /// w_p Δx_max (≥ 0).
    pub progress: Real,
    /// −w_Δ ⟨Δa²⟩ (≤ 0).
    pub action_rate: Real,
}

impl RewardTerms {
    /// The terms of a step with outcome `o`.
    pub fn new(w: &RewardWeights, o: &StepOutcome) -> Self {
        Self {
            forward: w.forward_speed * o.forward_speed,
            energy: -w.energy * o.power,
            attitude: -w.attitude * (o.roll * o.roll + o.pitch * o.pitch),
            alive: if o.failed { 0.0 } else { w.alive },
            success: if o.succeeded { w.success } else { 0.0 },
            failure: if o.failed { -w.failure } else { 0.0 },
            progress: w.progress * o.new_ground,
            action_rate: -w.action_rate * o.action_change,
        }
    }

    /// The terms in the order of the info keys: forward, energy, attitude, alive, success,
    /// failure, progress, action rate.
    pub fn to_array(&self) -> [Real; 8] {
        [
            self.forward,
            self.energy,
            self.attitude,
            self.alive,
            self.success,
            self.failure,
            self.progress,
            self.action_rate,
        ]
    }

    /// The reward: the sum of the terms.
    pub fn total(&self) -> Real {
        self.to_array().iter().sum()
    }

    /// Whether every term is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|t| t.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_have_their_signs_and_add_up() {
        let w = RewardWeights::default();
        let o =
            StepOutcome { forward_speed: 1.5, power: 2.0, roll: 0.1, pitch: -0.2, ..StepOutcome::default() };
        let t = RewardTerms::new(&w, &o);
        assert_eq!(t.forward, 1.5);
        assert_eq!(t.energy, -0.1);
        assert!((t.attitude + 0.5 * 0.05).abs() < 1e-15);
        assert_eq!(t.alive, 0.1);
        assert_eq!(t.total(), t.forward + t.energy + t.attitude + t.alive);
        assert_eq!(RewardTerms::new(&w, &StepOutcome { failed: true, ..o }).alive, 0.0);
        // The new terms are off by default: the four-term reward.
        let all = StepOutcome { succeeded: true, new_ground: 0.3, action_change: 0.5, ..o };
        assert_eq!(RewardTerms::new(&w, &all).total(), t.total());
    }

    #[test]
    fn success_failure_progress_and_action_rate_pay_what_they_say() {
        let w = RewardWeights {
            success: 10.0,
            failure: 5.0,
            progress: 2.0,
            action_rate: 0.4,
            ..Default::default()
        };
        let o = StepOutcome { new_ground: 0.25, action_change: 0.5, ..StepOutcome::default() };
        let t = RewardTerms::new(&w, &o);
        assert_eq!((t.success, t.failure, t.progress, t.action_rate), (0.0, 0.0, 0.5, -0.2));
        let won = RewardTerms::new(&w, &StepOutcome { succeeded: true, ..o });
        assert_eq!((won.success, won.failure, won.alive), (10.0, 0.0, w.alive));
        let lost = RewardTerms::new(&w, &StepOutcome { failed: true, ..o });
        assert_eq!((lost.success, lost.failure, lost.alive), (0.0, -5.0, 0.0));
        assert_eq!(lost.total(), lost.to_array().iter().sum::<Real>());
    }
}
