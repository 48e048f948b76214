//! Subcommands of the `otg-servo` binary.

pub mod dynamics;
pub mod info;
#[cfg(feature = "vision")]
pub mod vision;
pub mod otg;
