//! The water-runner environment of one robot (issue 5): configuration, action → command map,
//! observation, reward and the functional reset/step. [`crate::batch::Batch`] runs N of them in
//! parallel.

pub mod action;
pub mod config;
pub mod observation;
pub mod policy;
pub mod reward;
pub mod robot;
pub mod schema;

pub use action::{command_of, ACTION_DIM, ACTION_NAMES, FREQ_MAX_HZ, FREQ_MIN_HZ};
pub use config::{
    config_keys, EnvConfig, MixedTrack, Randomization, ResetNoise, RewardWeights, SchemaRow, Termination,
    TerrainPreset, UniformRange, GROUPS,
};
pub use observation::{obs_idx, LOOKAHEAD_CLIP_M, OBS_DIM, OBS_NAMES};
pub use reward::{RewardTerms, StepOutcome};
pub use robot::{EpisodeEnd, MotorInfo, RobotEnv, RobotState, StepInfo};
pub use schema::{Field, Group, Kind, Rule, Value};
