//! The `mikado` binary's subcommands that need more than a few lines (one function each).

pub mod audit;
pub mod bench;
pub mod cost;
pub mod flags;
pub mod network;
pub mod pipeline;
pub mod shear;
pub mod slurm;
