//! The `sphmc` command line: a thin layer over the `sphmc` library. Every subcommand's
//! options and implementation live in its own library module.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "sphmc", version, about = "Monte Carlo ensembles of heterogeneous SPH concrete specimens", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the resolved set-up of an ensemble file (particles, material parameters, time
    /// step, steps, cost).
    Check(sphmc::commands::check::CheckArgs),
    /// Run one specimen of an ensemble file and print its failure metrics.
    Specimen(sphmc::commands::specimen::SpecimenOptions),
    /// Benchmark the solver on the paper's disc (10,112 particles, 15 m/s onto the floor).
    Bench(sphmc::commands::bench::BenchArgs),
    /// Drive one material point of the concrete model along a stress path (uniaxial
    /// compression, tension, triaxial compression, hydrostatic, pure shear,
    /// tension-then-compression).
    Material(sphmc::commands::material::MaterialArgs),
    /// Run an ensemble: the homogeneous baseline and a sweep of seeds, in parallel, into
    /// Parquet tables; rerunning resumes.
    Run(sphmc::commands::run::RunArgs),
    /// Write a Slurm job-array script that runs the ensemble in shards.
    Slurm(sphmc::commands::slurm::SlurmArgs),
    /// Build the tables of an output folder from all its shards.
    Merge(sphmc::commands::merge::MergeArgs),
    /// Statistics of an ensemble against its homogeneous baseline (and another ensemble).
    Stats(sphmc::commands::stats::StatsArgs),
    /// Write a report (Markdown and PNG figures) of an ensemble's results.
    Report(sphmc::commands::report::ReportArgs),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Check(a) => sphmc::commands::check::command(&a),
        Command::Specimen(a) => sphmc::commands::specimen::command(&a),
        Command::Bench(a) => sphmc::commands::bench::command(&a),
        Command::Material(a) => sphmc::commands::material::command(&a),
        Command::Run(a) => sphmc::commands::run::command(&a),
        Command::Slurm(a) => sphmc::commands::slurm::command(&a),
        Command::Merge(a) => sphmc::commands::merge::command(&a),
        Command::Stats(a) => sphmc::commands::stats::command(&a),
        Command::Report(a) => sphmc::commands::report::command(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sphmc: error: {e}");
            ExitCode::from(2)
        }
    }
}
