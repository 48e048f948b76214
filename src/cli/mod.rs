//! Subcommands of the `otg-servo` binary.

pub mod dynamics;
pub mod info;
pub mod run;
#[cfg(feature = "vision")]
pub mod vision;
