//! What the models are built from (Table I, docs/model.md §2, §3, §6): the parameters with their
//! defaults, validation and by-name access, the four-bar leg, the PRBM footpad and the
//! large-deflection elastica of its pad (Fig. 10), and the terrain of ground and water segments
//! the robots run on. No dynamics here: the forces live in [`crate::dynamics`], the robots in
//! [`crate::planar`] and [`crate::spatial`].

pub mod cantilever;
pub mod linkage;
pub mod pad;
pub mod params;
pub mod terrain;

pub use linkage::{LegKinematics, Linkage};
pub use pad::{Pad, PadPoints};
pub use params::Params;
pub use terrain::{Surface, Terrain};
