//! The crank drives (docs/model.md §9.2): the phase controller that makes each crank track a
//! reference phase, and the two ways a crank follows it — a DC gearmotor, or kinematically as in
//! the paper.

pub mod motor;

pub use motor::{DcDrive, MotorState, PhaseController};
