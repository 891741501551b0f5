//! The `mikado` binary's subcommands that need more than a few lines (one function each).

pub mod bench;
pub mod cost;
pub mod flags;
pub mod slurm;
