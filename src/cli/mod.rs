//! Subcommands of the `otg-servo` binary.

pub mod dynamics;
pub mod info;
