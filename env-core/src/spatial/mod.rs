//! The spatial robot (docs/model.md §9): a 6-DoF rigid body carrying four legs whose cranks are
//! driven independently by DC gearmotors under the phase controller of [`crate::drive`] (or
//! kinematically), a passive tail with its pad, and the open-frame body, on a
//! [`Terrain`](crate::model::Terrain) of ground and water that meet at beaches. [`SpatialModel`]
//! (`model.rs`: options, derived geometry, the physics step) advances a [`SpatialState`]
//! (`state.rs`: the state layout); the equations of motion are the stage evaluation
//! (`stage.rs`), summing the parts — each leg (`legs.rs`, its water forces in `leg_water.rs`),
//! the tail (`tail.rs`), the body box (`body.rs`), every ground contact through `ground.rs` —
//! and handing every force to a sink (`forces.rs`: [`AppliedForce`] for inspection and
//! rendering).

mod body;
mod forces;
mod ground;
mod leg_water;
mod legs;
mod model;
mod stage;
mod state;
mod tail;

pub use forces::{AppliedForce, ForceSite};
pub use model::{SpatialModel, SpatialOptions, StepReport};
pub use state::{idx, SpatialState, LEGS, LEG_NAMES, MAX_SPEED, MAX_SPIN, PADS, STATE_LEN};
