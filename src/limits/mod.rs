//! Workspace and collision geometry on parry shapes (support module).

pub mod collision;
pub mod workspace;
