//! # env-core
//!
//! The physics of the basilisk-lizard-inspired *water runner* (Park & Sitti, "Compliant footpad
//! design analysis for a bio-inspired quadruped amphibious robot"): four-bar legs driven by DC
//! gearmotors (or kinematically, as in the paper), pseudo-rigid-body (PRBM) compliant footpads,
//! visco-elastic ground contact with stick/slip friction, water-surface forces; and the stability analysis of its gaits (Poincaré sections, Floquet
//! multipliers, the stability map of Fig. 13) on any system with a periodic reference phase.
//!
//! Equation numbers in doc comments, written "Eq. N", refer to that paper; section numbers
//! written "docs/model.md §N" refer to the project's model document, which states every equation,
//! constant and decision of the model with its source, including what the paper leaves open.
//!
//! Units are SI everywhere. Frames: x forward (running direction), y up in the planar model.
//!
//! The crate is grouped by concept: [`model`] (what the robots are built from: parameters,
//! linkage, pad, terrain), [`drive`] (the gait command and the crank drives), [`dynamics`] (the
//! force laws, the leg contact and the integrators both robots share), [`planar`] and
//! [`spatial`] (the two robots), [`analysis`] (the paper's footpad and stability analyses),
//! [`env`](mod@env) and [`batch`] (the RL environment, N robots in parallel) and [`render`] (what a
//! viewer draws); [`prelude`] holds the names most users need.
//!
//! ```
//! use env_core::prelude::*;
//!
//! let params = Params { ei: 7.65e-4, ..Params::default() };
//! let config = PlanarConfig { running_freq_hz: 3.0, duration_s: 1.0, ..PlanarConfig::default() };
//! let run = PlanarModel::new(params, FrictionMode::Regularized)?.run(&config)?;
//! assert!(run.summary.mean_speed_m_s > 0.0);
//! # Ok::<(), env_core::ModelError>(())
//! ```
#![warn(missing_docs)]

pub mod analysis;
pub mod batch;
pub mod budget;
pub mod drive;
pub mod dynamics;
pub mod env;
pub mod error;
pub mod math;
pub mod model;
pub mod planar;
pub mod render;
pub mod rng;
pub mod spatial;

pub use error::ModelError;

/// The names most users need, in one import.
pub mod prelude {
    pub use crate::analysis::floquet::{
        lstsq, map_jacobian, shooting, LstsqFit, ShootingFit, ShootingOptions,
    };
    pub use crate::analysis::oscillator::ForcedOscillator;
    pub use crate::analysis::poincare::{PeriodicSystem, PlanarPoincare, SectionState};
    pub use crate::analysis::stability::{
        analyse, Classification, FloquetAnalysis, FloquetOptions, Method, Samples,
    };
    pub use crate::analysis::stability_map::{stability_map, MapCell, MapSpec, StabilityMap};
    pub use crate::batch::{Batch, BatchInfo};
    pub use crate::drive::Command;
    pub use crate::dynamics::contact::FrictionMode;
    pub use crate::env::{
        EnvConfig, EpisodeEnd, RobotEnv, RobotState, StepInfo, TerrainPreset, ACTION_DIM, OBS_DIM, OBS_NAMES,
    };
    pub use crate::error::ModelError;
    pub use crate::model::linkage::{LegKinematics, Linkage};
    pub use crate::model::params::Params;
    pub use crate::model::terrain::{Surface, Terrain};
    pub use crate::planar::{PlanarConfig, PlanarModel, PlanarRun, PlanarSummary};
    pub use crate::rng::Rng;
    pub use crate::spatial::{SpatialModel, SpatialOptions};
}
