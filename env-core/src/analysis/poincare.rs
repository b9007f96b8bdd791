//! Poincaré sections of systems driven by a periodic reference phase (Eqs. 16–18, docs/model.md §8).
//! Owns the [`PeriodicSystem`] trait — what the Floquet estimators need from any simulated
//! system: its period, a closed state, the one-period map and section samples of a run — and
//! its implementation for the planar robot, [`PlanarPoincare`], with the paper's state
//! X = [y ẏ y_i ẏ_i θ_t θ̇_t] beside the closed state.
//!
//! The section is stroboscopic: the reference phase Θ = 2π t/T (Eq. 17) crosses Θ0 every
//! T = 1/f, at t = kT. A system whose integration step divides T (the planar model's does)
//! samples its sections exactly, without interpolation.

use crate::dynamics::contact::FrictionMode;
use crate::error::ModelError;
use crate::math::Real;
use crate::model::linkage::LegKinematics;
use crate::planar::{PlanarConfig, PlanarModel, STATE_LEN};
use std::f64::consts::TAU;

/// Coordinates in which section samples are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SectionState {
    /// The system's closed state z: it determines the next section on its own, so the
    /// one-period map z ↦ P(z) is well defined (required by shooting).
    #[default]
    Closed,
    /// The paper's X = [y ẏ y_i ẏ_i θ_t θ̇_t] (Eq. 16 ff.), where the system has one. For the
    /// planar robot it is a projection of the closed state (it omits ẋ and the second pad), and
    /// at a stroboscopic section y_i − y and ẏ_i − ẏ are constants, so X has rank 4 in
    /// deviations: a least-squares fit on X is rank deficient (see [`crate::analysis::floquet::lstsq`]).
    Paper,
}

impl std::str::FromStr for SectionState {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "closed" => Ok(Self::Closed),
            "paper" => Ok(Self::Paper),
            other => Err(format!("unknown section state `{other}` (expected `closed` or `paper`)")),
        }
    }
}

/// A simulated system with a periodic reference phase of period T: the object the Floquet
/// estimators ([`crate::analysis::floquet`]) work on. States are closed states z (see
/// [`SectionState::Closed`]) sampled at the section Θ = Θ0.
pub trait PeriodicSystem {
    /// The reference period T (s).
    fn period(&self) -> Real;

    /// Dimension of the closed state z.
    fn dim(&self) -> usize;

    /// Names of the closed state's components, in order.
    fn names(&self) -> Vec<&'static str>;

    /// Typical magnitude of each closed-state component (its unit): finite-difference steps,
    /// perturbations, Newton residuals and divergence bounds are measured against it.
    fn scale(&self) -> Vec<Real>;

    /// The closed state a run starts from by default (e.g. the robot at rest on the ground).
    fn start(&self) -> Result<Vec<Real>, ModelError>;

    /// Section samples of one continuous run of `periods` periods from `z0` at phase Θ0:
    /// `periods + 1` closed states, the first being `z0`.
    fn orbit(&self, z0: &[Real], periods: usize) -> Result<Vec<Vec<Real>>, ModelError>;

    /// The one-period (Poincaré) map P(z) of Eq. 18.
    fn map(&self, z: &[Real]) -> Result<Vec<Real>, ModelError> {
        let mut run = self.orbit(z, 1)?;
        Ok(run.pop().expect("an orbit has periods + 1 samples"))
    }

    /// Whether [`PeriodicSystem::map`] is a smooth function of z alone, as Newton shooting and
    /// short perturbed runs need (a system with hidden discrete state, such as stick/slip
    /// anchors, is not; its [`PeriodicSystem::orbit`] still gives valid transient samples).
    fn smooth_map(&self) -> bool {
        true
    }

    /// A closed state expressed in `coords` (the identity for [`SectionState::Closed`]).
    fn observe(&self, z: &[Real], coords: SectionState) -> Result<Vec<Real>, ModelError> {
        match coords {
            SectionState::Closed => Ok(z.to_vec()),
            SectionState::Paper => Err(ModelError::Unsupported("this system has no paper state X".into())),
        }
    }

    /// Names of the components of [`PeriodicSystem::observe`] in `coords`.
    fn observed_names(&self, coords: SectionState) -> Result<Vec<&'static str>, ModelError> {
        match coords {
            SectionState::Closed => Ok(self.names()),
            SectionState::Paper => Err(ModelError::Unsupported("this system has no paper state X".into())),
        }
    }

    /// Typical magnitudes of the components of [`PeriodicSystem::observe`] in `coords`.
    fn observed_scale(&self, coords: SectionState) -> Result<Vec<Real>, ModelError> {
        match coords {
            SectionState::Closed => Ok(self.scale()),
            SectionState::Paper => Err(ModelError::Unsupported("this system has no paper state X".into())),
        }
    }
}

/// Names of the planar closed state z.
pub const PLANAR_CLOSED_NAMES: [&str; 7] =
    ["y", "vy", "theta_t0", "dtheta_t0", "theta_t1", "dtheta_t1", "vx"];

/// Names of the paper's X for the planar robot (pair 0's foot joint and pad).
pub const PLANAR_PAPER_NAMES: [&str; 6] = ["y", "vy", "y_i", "vy_i", "theta_t", "dtheta_t"];

/// The planar robot seen through its stroboscopic section at pair 0's crank angle
/// θ2 = `crank_phase0` (every crank period, t = kT).
///
/// Closed state z = [y, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1, ẋ]: the full state less the forward
/// position x, which no force depends on (level ground), but with ẋ, on which friction depends
/// through the slip speed. [`PlanarPoincare::to_full`] puts z back at x = 0.
///
/// The paper's X uses y_i = height of pair 0's foot joint P above the ground,
/// y_i = y − h_COM + P_y(θ2), and ẏ_i = ẏ − ω P′_y(θ2) (the crank turns at θ̇2 = −ω).
///
/// ```
/// use env_core::prelude::*;
///
/// let params = Params { joint_contact: 0.0, ..Params::default() };
/// let model = PlanarModel::new(params, FrictionMode::Regularized)?;
/// let config = PlanarConfig { running_freq_hz: 5.0, ..PlanarConfig::default() };
/// let system = PlanarPoincare::new(model, config)?;
/// let z0 = system.start()?;
/// let z1 = system.map(&z0)?;
/// assert_eq!(z1.len(), 7);
/// assert_eq!(system.orbit(&z0, 3)?[1], z1);
/// # Ok::<(), env_core::ModelError>(())
/// ```
#[derive(Debug, Clone)]
pub struct PlanarPoincare {
    model: PlanarModel,
    config: PlanarConfig,
    section_leg: LegKinematics,
}

impl PlanarPoincare {
    /// The section of `model` run with `config` (its frequency, step and crank phase; the
    /// duration is ignored). Needs `running_freq_hz > 0`.
    pub fn new(model: PlanarModel, config: PlanarConfig) -> Result<Self, ModelError> {
        let f = config.running_freq_hz;
        if !(f.is_finite() && f > 0.0) {
            return Err(ModelError::option("running_freq_hz", f, "a Poincaré section needs f > 0"));
        }
        // Validates the rest of the options.
        model.initial_state(&config)?;
        let section_leg = model.linkage().eval(config.crank_phase0)?;
        Ok(Self { model, config, section_leg })
    }

    /// The planar model.
    pub fn model(&self) -> &PlanarModel {
        &self.model
    }

    /// The run options (frequency, step, crank phase).
    pub fn config(&self) -> &PlanarConfig {
        &self.config
    }

    /// The full planar state [x, y, ẋ, ẏ, θ_t,0, θ̇_t,0, θ_t,1, θ̇_t,1] of a closed state, at x = 0.
    pub fn to_full(z: &[Real]) -> [Real; STATE_LEN] {
        [0.0, z[0], z[6], z[1], z[2], z[3], z[4], z[5]]
    }

    /// The closed state of a full planar state.
    pub fn closed(full: &[Real; STATE_LEN]) -> Vec<Real> {
        vec![full[1], full[3], full[4], full[5], full[6], full[7], full[2]]
    }

    /// The paper's X of a full state with pair 0's crank at `crank_angle` (rad): usable all
    /// along a trajectory (phase plots), not only at the section.
    pub fn paper_state_at(
        &self,
        full: &[Real; STATE_LEN],
        crank_angle: Real,
    ) -> Result<[Real; 6], ModelError> {
        let k = self.model.linkage().eval(crank_angle)?;
        Ok(self.paper_state_with(full, &k))
    }

    fn paper_state_with(&self, full: &[Real; STATE_LEN], k: &LegKinematics) -> [Real; 6] {
        let omega = TAU * self.config.running_freq_hz;
        let h = self.model.params().h_com;
        [full[1], full[3], full[1] - h + k.p.y, full[3] - omega * k.dp.y, full[4], full[5]]
    }
}

impl PeriodicSystem for PlanarPoincare {
    fn period(&self) -> Real {
        1.0 / self.config.running_freq_hz
    }

    fn dim(&self) -> usize {
        PLANAR_CLOSED_NAMES.len()
    }

    fn names(&self) -> Vec<&'static str> {
        PLANAR_CLOSED_NAMES.to_vec()
    }

    /// Our choice, from the limit cycles of EI 7.65e-4…1.81e-3 at 1…7 Hz: heights 1 cm, body
    /// speeds 0.1 m/s, pad angles 0.1 rad, pad rates 10 rad/s.
    fn scale(&self) -> Vec<Real> {
        vec![1e-2, 0.1, 0.1, 10.0, 0.1, 10.0, 0.1]
    }

    fn start(&self) -> Result<Vec<Real>, ModelError> {
        Ok(Self::closed(&self.model.initial_state(&self.config)?))
    }

    fn orbit(&self, z0: &[Real], periods: usize) -> Result<Vec<Vec<Real>>, ModelError> {
        if z0.len() != self.dim() {
            return Err(ModelError::option(
                "z0",
                z0.len() as Real,
                "the planar closed state has 7 components",
            ));
        }
        let full = self.model.sections(&self.config, Self::to_full(z0), periods)?;
        Ok(full.iter().map(Self::closed).collect())
    }

    /// Smooth only with [`FrictionMode::Regularized`]: the `paper` mode's stick anchors are
    /// hidden state (each call of `map` would restart them free).
    fn smooth_map(&self) -> bool {
        self.model.friction() == FrictionMode::Regularized
    }

    fn observe(&self, z: &[Real], coords: SectionState) -> Result<Vec<Real>, ModelError> {
        match coords {
            SectionState::Closed => Ok(z.to_vec()),
            SectionState::Paper => Ok(self.paper_state_with(&Self::to_full(z), &self.section_leg).to_vec()),
        }
    }

    fn observed_names(&self, coords: SectionState) -> Result<Vec<&'static str>, ModelError> {
        Ok(match coords {
            SectionState::Closed => PLANAR_CLOSED_NAMES.to_vec(),
            SectionState::Paper => PLANAR_PAPER_NAMES.to_vec(),
        })
    }

    fn observed_scale(&self, coords: SectionState) -> Result<Vec<Real>, ModelError> {
        Ok(match coords {
            SectionState::Closed => self.scale(),
            SectionState::Paper => vec![1e-2, 0.1, 1e-2, 0.1, 0.1, 10.0],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    fn system(f: Real) -> PlanarPoincare {
        let model =
            PlanarModel::new(Params { joint_contact: 0.0, ..Params::default() }, FrictionMode::Regularized)
                .unwrap();
        PlanarPoincare::new(model, PlanarConfig { running_freq_hz: f, ..PlanarConfig::default() }).unwrap()
    }

    #[test]
    fn closed_and_full_states_round_trip() {
        let full = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        assert_eq!(PlanarPoincare::to_full(&PlanarPoincare::closed(&full)), full);
    }

    /// The map is translation invariant: the section after a period does not depend on x.
    #[test]
    fn the_map_ignores_the_forward_position() {
        let s = system(5.0);
        let z0 = s.start().unwrap();
        let mut shifted = PlanarPoincare::to_full(&z0);
        shifted[0] = 0.37;
        let from_shifted = s.model.sections(&s.config, shifted, 1).unwrap();
        assert_eq!(PlanarPoincare::closed(&from_shifted[1]), s.map(&z0).unwrap());
    }

    #[test]
    fn the_paper_state_tracks_the_foot_joint() {
        let s = system(5.0);
        let z = s.map(&s.start().unwrap()).unwrap();
        let x = s.observe(&z, SectionState::Paper).unwrap();
        let k = s.model.linkage().eval(0.0).unwrap();
        assert_eq!(x[0], z[0]);
        assert!((x[2] - (z[0] - s.model.params().h_com + k.p.y)).abs() < 1e-15);
        assert!((x[3] - (z[1] - TAU * 5.0 * k.dp.y)).abs() < 1e-12);
        assert_eq!(&x[4..], &z[2..4]);
        // At the section phase, the generic form agrees.
        let full = PlanarPoincare::to_full(&z);
        assert!((s.paper_state_at(&full, TAU * -3.0).unwrap()[2] - x[2]).abs() < 1e-14);
    }

    #[test]
    fn a_still_crank_has_no_section() {
        let model = PlanarModel::new(Params::default(), FrictionMode::Regularized).unwrap();
        let config = PlanarConfig { running_freq_hz: 0.0, ..PlanarConfig::default() };
        assert!(matches!(
            PlanarPoincare::new(model, config),
            Err(ModelError::InvalidOption { name, .. }) if name == "running_freq_hz"
        ));
    }
}
