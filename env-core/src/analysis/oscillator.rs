//! A reference [`PeriodicSystem`] with known answers: the periodically forced Duffing
//! oscillator ẍ + c ẋ + k x + β x³ = F cos(2π f t). With β = 0 it is linear, and its Floquet
//! multipliers are the eigenvalues of e^{A T}, A = [[0, 1], [−k, −c]]: the test bench of the
//! estimators in [`crate::analysis::floquet`]. With c < 0 its periodic orbit is unstable; the classic
//! c = 0.3, k = −1, β = 1, F = 0.5, 2π f = 1.2 is chaotic.
//!
//! Integrated with the same fixed-step RK4 as the robot, the step dividing the period so that
//! the sections t = kT fall on steps.

use crate::analysis::poincare::PeriodicSystem;
use crate::dynamics::integrator::{rk4_step, OdeSystem};
use crate::error::ModelError;
use crate::math::{self, Real};
use std::f64::consts::TAU;

/// The forced Duffing oscillator (unit mass). Closed state z = [x, ẋ].
///
/// ```
/// use env_core::prelude::*;
///
/// let osc = ForcedOscillator { damping: 0.2, stiffness: 4.0, ..ForcedOscillator::default() };
/// let z1 = osc.map(&[0.0, 0.0])?;
/// assert!(z1[0].is_finite() && z1[1].is_finite());
/// # Ok::<(), env_core::ModelError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedOscillator {
    /// Damping c (1/s) (default 0.2); negative values pump energy in.
    pub damping: Real,
    /// Linear stiffness k (1/s²) (default 4: ω0 = 2 rad/s).
    pub stiffness: Real,
    /// Cubic stiffness β (1/(m² s²)) (default 0: linear).
    pub cubic: Real,
    /// Forcing amplitude F (m/s²) (default 1).
    pub force: Real,
    /// Forcing frequency f (Hz) (default 0.5): the period is T = 1/f.
    pub freq_hz: Real,
    /// RK4 steps per period (default 1000).
    pub steps_per_period: usize,
    /// Start state z at t = 0 (default at rest at the origin).
    pub z0: [Real; 2],
}

impl Default for ForcedOscillator {
    fn default() -> Self {
        Self {
            damping: 0.2,
            stiffness: 4.0,
            cubic: 0.0,
            force: 1.0,
            freq_hz: 0.5,
            steps_per_period: 1000,
            z0: [0.0, 0.0],
        }
    }
}

impl OdeSystem<2> for ForcedOscillator {
    fn derivative(&self, t: Real, z: &[Real; 2]) -> [Real; 2] {
        let [x, v] = *z;
        let forcing = self.force * math::cos(TAU * self.freq_hz * t);
        [v, forcing - self.damping * v - self.stiffness * x - self.cubic * x * x * x]
    }
}

impl ForcedOscillator {
    fn check(&self) -> Result<(), ModelError> {
        for (name, v) in [("damping", self.damping), ("stiffness", self.stiffness), ("cubic", self.cubic)] {
            if !v.is_finite() {
                return Err(ModelError::option(name, v, "must be finite"));
            }
        }
        if !self.force.is_finite() {
            return Err(ModelError::option("force", self.force, "must be finite"));
        }
        if !(self.freq_hz.is_finite() && self.freq_hz > 0.0) {
            return Err(ModelError::option("freq_hz", self.freq_hz, "must be finite and > 0"));
        }
        if self.steps_per_period == 0 {
            return Err(ModelError::option("steps_per_period", 0.0, "must be >= 1"));
        }
        Ok(())
    }
}

impl PeriodicSystem for ForcedOscillator {
    fn period(&self) -> Real {
        1.0 / self.freq_hz
    }

    fn dim(&self) -> usize {
        2
    }

    fn names(&self) -> Vec<&'static str> {
        vec!["x", "v"]
    }

    fn scale(&self) -> Vec<Real> {
        vec![1.0, 1.0]
    }

    fn start(&self) -> Result<Vec<Real>, ModelError> {
        self.check()?;
        Ok(self.z0.to_vec())
    }

    fn orbit(&self, z0: &[Real], periods: usize) -> Result<Vec<Vec<Real>>, ModelError> {
        self.check()?;
        if z0.len() != 2 || z0.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::option("z0", z0.len() as Real, "needs 2 finite components"));
        }
        let dt = self.period() / self.steps_per_period as Real;
        let mut z = [z0[0], z0[1]];
        let mut out = Vec::with_capacity(periods + 1);
        out.push(z.to_vec());
        for k in 0..periods {
            for i in 0..self.steps_per_period {
                // Time from the section, so that every period integrates the same way.
                z = rk4_step(self, i as Real * dt, &z, dt);
            }
            if let Some(i) = z.iter().position(|v| !v.is_finite()) {
                let what = format!("non-finite {}", ["x", "v"][i]);
                return Err(ModelError::Diverged { t: (k + 1) as Real * self.period(), what });
            }
            out.push(z.to_vec());
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The free, undamped oscillator returns to its start after a whole number of its periods.
    #[test]
    fn an_undamped_free_oscillator_keeps_its_period() {
        let osc = ForcedOscillator {
            damping: 0.0,
            force: 0.0,
            stiffness: TAU * TAU,
            freq_hz: 1.0,
            ..Default::default()
        };
        let z = osc.map(&[1.0, 0.0]).unwrap();
        assert!((z[0] - 1.0).abs() < 1e-9 && z[1].abs() < 1e-8, "{z:?}");
    }

    #[test]
    fn bad_options_name_themselves() {
        let osc = ForcedOscillator { freq_hz: 0.0, ..Default::default() };
        assert!(matches!(osc.start(), Err(ModelError::InvalidOption { name, .. }) if name == "freq_hz"));
    }
}
