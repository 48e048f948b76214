//! Subcommands of the `otg-servo` binary.

pub mod dynamics;
pub mod filter;
pub mod info;
pub mod otg;
#[cfg(feature = "vision")]
pub mod vision;
