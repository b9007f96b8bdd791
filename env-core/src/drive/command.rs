//! The gait command (docs/model.md §9.2): the reference crank frequency and the phase offsets of
//! FR, HL, HR relative to FL that the phase controller of [`crate::drive::motor`] makes the
//! cranks track, held for a control step; with the named gaits (trot, pace, bound, pronk). The
//! environment maps its actions to it ([`crate::env::action`]).

use crate::math::Real;
use std::f64::consts::PI;

/// The gait command: running frequency and the phase offsets of FR, HL, HR relative to FL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Reference crank frequency (Hz), clamped to [0, motor_max_freq_hz].
    pub freq_hz: Real,
    /// Phase offsets Δφ of FR, HL, HR relative to FL (rad).
    pub offsets: [Real; 3],
}

impl Command {
    /// The trot: diagonals in phase, the two diagonals half a turn apart.
    pub fn trot(freq_hz: Real) -> Self {
        Self { freq_hz, offsets: [PI, PI, 0.0] }
    }
    /// The pace: left legs in phase, right legs half a turn later.
    pub fn pace(freq_hz: Real) -> Self {
        Self { freq_hz, offsets: [PI, 0.0, PI] }
    }
    /// The bound: front legs in phase, hind legs half a turn later.
    pub fn bound(freq_hz: Real) -> Self {
        Self { freq_hz, offsets: [0.0, PI, PI] }
    }
    /// The pronk: all legs in phase.
    pub fn pronk(freq_hz: Real) -> Self {
        Self { freq_hz, offsets: [0.0; 3] }
    }
    /// Phase offset of leg `i` (FL = 0).
    pub fn offset(&self, leg: usize) -> Real {
        if leg == 0 {
            0.0
        } else {
            self.offsets[leg - 1]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaits_have_their_phase_patterns() {
        let t = Command::trot(5.0);
        assert_eq!([t.offset(0), t.offset(1), t.offset(2), t.offset(3)], [0.0, PI, PI, 0.0]);
        let p = Command::pace(5.0);
        assert_eq!([p.offset(0), p.offset(2)], [0.0, 0.0]);
    }
}
