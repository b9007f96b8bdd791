//! The paper's planar model (docs/model.md §1): the body translates in x and y only, trot gait,
//! each diagonal pair of identical legs acting as one leg with doubled forces. [`PlanarModel`]
//! (`model.rs`: the robot, its run options and run loop, and the decisions the paper leaves
//! open) integrates the equations of motion of `evaluation.rs` (Eqs. 6–13), with the stick/slip
//! friction of the `paper` mode in `stick_slip.rs` (Eqs. 9–10, docs/model.md §4); `recorder.rs`
//! keeps the trajectory and its summaries ([`PlanarRun`], [`PlanarSummary`]).

mod evaluation;
mod model;
mod recorder;
mod stick_slip;

pub use model::{PlanarConfig, PlanarModel, LEGS_PER_PAIR, PAIRS, STATE_LEN};
pub use recorder::{steady_state_index, PlanarRun, PlanarSummary};
