//! `sphmc stats DIR [--compare DIR2]`: the statistics of an ensemble against its homogeneous
//! baseline, written as `DIR/summary.parquet` (one row per metric), `DIR/km.parquet` (the
//! Kaplan–Meier curve of the failure time) and `DIR/summary.json` (everything, including the
//! failure probability, the convergence and the comparison), and printed as a table of at
//! most 100 columns.

use std::path::PathBuf;

use crate::analysis::files::{compute, write_summary_files};
use crate::analysis::table::terminal;

/// Options of `sphmc stats`.
#[derive(clap::Args, Debug, Clone)]
pub struct StatsArgs {
    /// The output folder of `sphmc run` (holds specimens.parquet).
    #[arg(value_parser = crate::commands::path_arg)]
    pub dir: PathBuf,
    /// A second ensemble's output folder: compare the two metric by metric (Welch t,
    /// Mann-Whitney U, Kolmogorov-Smirnov).
    #[arg(value_parser = crate::commands::path_arg, long, value_name = "DIR2")]
    pub compare: Option<PathBuf>,
    /// Seed of the bootstrap intervals, 0..2^53 (default: the ensemble seed, so that the
    /// same folder always gives the same summary).
    #[arg(long, value_name = "SEED")]
    pub bootstrap_seed: Option<u64>,
}

/// Runs `sphmc stats`; returns the text to print.
pub fn run(args: &StatsArgs) -> Result<String, String> {
    let (folder, summary) = compute(&args.dir, args.compare.as_deref(), args.bootstrap_seed)?;
    write_summary_files(&args.dir, &folder.meta, &summary)?;
    let mut text = terminal(&summary);
    text.push_str(&format!(
        "\nWrote summary.parquet, km.parquet and summary.json into\n  {}\n",
        args.dir.display()
    ));
    Ok(text)
}

/// Run `sphmc stats`.
pub fn command(args: &StatsArgs) -> Result<(), String> {
    print!("{}", run(args)?);
    Ok(())
}
