//! Small numeric helpers shared by the stages.

/// The scalar type of the whole crate (as in parry / rapier: a concrete alias, not a generic).
pub type Real = f64;

mod splitmix;
pub use splitmix::SplitMix;
