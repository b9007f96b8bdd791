//! The crank motors (MODEL §9): a phase controller that makes each crank track a reference phase
//! advancing at 2π f plus its own offset Δφ_i, with the crank speed limited to 0 … f_max (cranks
//! turn one way) and the acceleration bounded. The cranks are driven kinematically, as in the
//! paper: the leg forces do not slow them; the torque they need is computed by virtual work.
//!
//! Crank angles are *progress* angles ψ (rad, increasing as the crank turns clockwise seen from
//! the robot's left, the running direction); the linkage angle is θ2 = −ψ. Within one physics
//! step the acceleration is held constant, so the crank angle is an exact quadratic in time
//! inside the step and needs no integration by the ODE solver.

use crate::math::Real;
use crate::params::Params;
use std::f64::consts::{PI, TAU};

/// One crank's kinematic state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Crank {
    /// Progress angle ψ (rad, unwrapped).
    pub angle: Real,
    /// Speed ψ̇ (rad/s), in [0, 2π f_max].
    pub speed: Real,
    /// Acceleration held over the current physics step (rad/s²).
    pub accel: Real,
}

impl Crank {
    /// Angle and speed `tau` seconds into the current step.
    #[inline]
    pub fn at(&self, tau: Real) -> (Real, Real) {
        (self.angle + self.speed * tau + 0.5 * self.accel * tau * tau, self.speed + self.accel * tau)
    }

    /// Advance by a whole step `dt` (s).
    #[inline]
    pub fn advance(&mut self, dt: Real) {
        let (angle, speed) = self.at(dt);
        self.angle = angle;
        self.speed = speed;
    }
}

/// Gains and limits of the crank controller, from [`Params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseController {
    max_speed: Real,
    max_accel: Real,
    phase_gain: Real,
    speed_gain: Real,
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap_pi(a: Real) -> Real {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

impl PhaseController {
    /// The controller of `params`.
    pub fn new(params: &Params) -> Self {
        Self {
            max_speed: TAU * params.motor_max_freq_hz,
            max_accel: params.motor_max_accel,
            phase_gain: params.phase_gain,
            speed_gain: params.speed_gain,
        }
    }

    /// Largest crank speed (rad/s).
    pub fn max_speed(&self) -> Real {
        self.max_speed
    }

    /// Set `crank.accel` for the next step of `dt` (s), so that the crank tracks the target phase
    /// `target` (rad) turning at `target_speed` (rad/s): the speed command
    /// clamp(target_speed + k_φ wrap(target − ψ), 0, ω_max) is approached at rate k_ω within
    /// ±a_max, never overshooting the command within the step and never leaving [0, ω_max].
    pub fn plan(&self, crank: &mut Crank, target: Real, target_speed: Real, dt: Real) {
        let error = wrap_pi(target - crank.angle);
        let command = (target_speed + self.phase_gain * error).clamp(0.0, self.max_speed);
        let wanted = self.speed_gain * (command - crank.speed);
        let mut accel = wanted.clamp(-self.max_accel, self.max_accel);
        // Do not overshoot the command within the step.
        if (crank.speed + accel * dt - command) * (crank.speed - command) < 0.0 {
            accel = (command - crank.speed) / dt;
        }
        crank.accel = accel;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crank_on_target_stays_on_target() {
        let c = PhaseController::new(&Params::default());
        let w = TAU * 9.0;
        let mut crank = Crank { angle: 1.0, speed: w, accel: 0.0 };
        let dt = 1e-4;
        for i in 0..10_000 {
            c.plan(&mut crank, 1.0 + w * i as Real * dt, w, dt);
            assert!(crank.accel.abs() < 1e-6, "{}", crank.accel);
            crank.advance(dt);
        }
        assert!((crank.angle - (1.0 + w)).abs() < 1e-9);
    }

    #[test]
    fn a_crank_catches_up_within_its_limits() {
        let p = Params::default();
        let c = PhaseController::new(&p);
        let w = TAU * 5.0;
        let mut crank = Crank::default(); // at rest, half a turn behind
        let dt = 1e-4;
        let mut ref_phase = PI;
        for _ in 0..20_000 {
            c.plan(&mut crank, ref_phase, w, dt);
            assert!(crank.accel.abs() <= p.motor_max_accel + 1e-9);
            crank.advance(dt);
            ref_phase += w * dt;
            assert!(crank.speed >= -1e-12 && crank.speed <= c.max_speed() + 1e-9);
        }
        assert!(wrap_pi(ref_phase - crank.angle).abs() < 1e-3, "locked on the reference phase");
        assert!((crank.speed - w).abs() < 1e-2);
    }

    #[test]
    fn commands_beyond_the_limits_saturate() {
        let p = Params::default();
        let c = PhaseController::new(&p);
        let mut crank = Crank { speed: 10.0, ..Crank::default() };
        c.plan(&mut crank, 0.0, 1e6, 1e-4);
        assert_eq!(crank.accel, p.motor_max_accel);
        let mut crank = Crank { speed: 0.0, ..Crank::default() };
        c.plan(&mut crank, 0.0, -50.0, 1e-4);
        assert_eq!(crank.accel, 0.0, "never turns backwards");
    }

    #[test]
    fn wrap_pi_is_in_range() {
        for a in [-7.0, -PI, -1.0, 0.0, PI, 4.0, 100.0] {
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI && ((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-12);
        }
    }
}
