//! Subcommands of the `otg-servo` binary.

pub mod info;
pub mod otg;
