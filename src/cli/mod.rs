//! Subcommands of the `otg-servo` binary.

pub mod dynamics;
pub mod filter;
pub mod info;
pub mod otg;
pub mod run;
#[cfg(feature = "vision")]
pub mod vision;
