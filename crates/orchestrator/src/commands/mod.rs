//! The subcommands of `sphmc`, one file each, named after the subcommand: argument parsing
//! (clap) and a thin layer over the library. No command imports another; what two commands
//! share lives in the library (`ensemble`, `analysis`, `tables`, `pictures`, `fsio`).

pub mod bench;
pub mod check;
pub mod material;
pub mod merge;
pub mod report;
pub mod run;
pub mod slurm;
pub mod specimen;
pub mod stats;
