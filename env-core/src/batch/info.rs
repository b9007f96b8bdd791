//! Per-robot step information as a struct of arrays, filled by [`crate::batch::Batch::write_info`]
//! into preallocated vectors (no allocation when filling).

use crate::env::StepInfo;
use crate::error::ModelError;

/// One entry per robot in each array, for the last control step (or the reset). Reward terms
/// are the weighted ones, whose sum is the reward ([`crate::env::reward`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchInfo {
    /// w_v × mean forward speed.
    pub reward_forward: Vec<f32>,
    /// −w_e × mean absolute crank power.
    pub reward_energy: Vec<f32>,
    /// −w_a × (roll² + pitch²).
    pub reward_attitude: Vec<f32>,
    /// Alive bonus (0 on a failure).
    pub reward_alive: Vec<f32>,
    /// Mean forward COM speed (m/s).
    pub forward_speed: Vec<f32>,
    /// Mean absolute crank power Σ|P_i| (W).
    pub power: Vec<f32>,
    /// COM x travelled since the reset (m).
    pub distance: Vec<f32>,
    /// Surface under the COM: 0 ground, 1 water.
    pub body_surface: Vec<u8>,
    /// Reached the end of the track.
    pub is_success: Vec<bool>,
    /// Tipped over.
    pub flipped: Vec<bool>,
    /// Sank.
    pub sank: Vec<bool>,
    /// The state went non-finite.
    pub diverged: Vec<bool>,
    /// Control steps since the reset.
    pub steps: Vec<u32>,
}

impl BatchInfo {
    /// Arrays for `n` robots (zeros).
    pub fn new(n: usize) -> Self {
        Self {
            reward_forward: vec![0.0; n],
            reward_energy: vec![0.0; n],
            reward_attitude: vec![0.0; n],
            reward_alive: vec![0.0; n],
            forward_speed: vec![0.0; n],
            power: vec![0.0; n],
            distance: vec![0.0; n],
            body_surface: vec![0; n],
            is_success: vec![false; n],
            flipped: vec![false; n],
            sank: vec![false; n],
            diverged: vec![false; n],
            steps: vec![0; n],
        }
    }

    /// Check that every array has `n` entries (the error names the first that does not).
    pub(crate) fn check_len(&self, n: usize) -> Result<(), ModelError> {
        let lens = [
            ("info.reward_forward", self.reward_forward.len()),
            ("info.reward_energy", self.reward_energy.len()),
            ("info.reward_attitude", self.reward_attitude.len()),
            ("info.reward_alive", self.reward_alive.len()),
            ("info.forward_speed", self.forward_speed.len()),
            ("info.power", self.power.len()),
            ("info.distance", self.distance.len()),
            ("info.body_surface", self.body_surface.len()),
            ("info.is_success", self.is_success.len()),
            ("info.flipped", self.flipped.len()),
            ("info.sank", self.sank.len()),
            ("info.diverged", self.diverged.len()),
            ("info.steps", self.steps.len()),
        ];
        match lens.iter().find(|(_, len)| *len != n) {
            Some(&(name, len)) => Err(ModelError::buffer(name, n, len)),
            None => Ok(()),
        }
    }

    /// Write robot `i`'s entries.
    pub(crate) fn set(&mut self, i: usize, info: &StepInfo) {
        use crate::env::EpisodeEnd;
        self.reward_forward[i] = info.terms.forward as f32;
        self.reward_energy[i] = info.terms.energy as f32;
        self.reward_attitude[i] = info.terms.attitude as f32;
        self.reward_alive[i] = info.terms.alive as f32;
        self.forward_speed[i] = info.forward_speed as f32;
        self.power[i] = info.power as f32;
        self.distance[i] = info.distance as f32;
        self.body_surface[i] = crate::env::observation::surface_code(info.body_surface) as u8;
        self.is_success[i] = info.end == Some(EpisodeEnd::Success);
        self.flipped[i] = info.end == Some(EpisodeEnd::Flipped);
        self.sank[i] = info.end == Some(EpisodeEnd::Sank);
        self.diverged[i] = info.end == Some(EpisodeEnd::Diverged);
        self.steps[i] = info.steps;
    }
}
