//! Workspace and collision geometry on parry shapes (support module).

pub mod workspace;
pub mod collision;
