//! The force laws and the time step both robots share: the visco-elastic ground contact and its
//! friction laws (Eqs. 8–10, docs/model.md §4) with their assembly on a leg's contact points, the
//! water-surface forces (Eq. 14, docs/model.md §5) and the fixed-step integrators
//! (docs/model.md §10).

pub mod contact;
pub mod integrator;
pub mod leg_contact;
pub mod water;

pub use contact::FrictionMode;
pub use water::{Cavity, Water};
