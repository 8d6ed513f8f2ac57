//! `sphmc report DIR [--out DIR2]`: `report.md` and its PNG figures for an ensemble's output
//! folder (see [`crate::pictures::report`]). The statistics are computed as `sphmc stats` computes them
//! (same default bootstrap seed), so the report and `summary.json` agree.

use std::path::PathBuf;

use crate::pictures::report::write_report;

/// Options of `sphmc report`.
#[derive(clap::Args, Debug, Clone)]
pub struct ReportArgs {
    /// The output folder of `sphmc run` (holds specimens.parquet, fields/, pictures/).
    #[arg(value_parser = crate::commands::path_arg)]
    pub dir: PathBuf,
    /// Where to write report.md and the figures (default: DIR/report).
    #[arg(value_parser = crate::commands::path_arg, long, value_name = "DIR2")]
    pub out: Option<PathBuf>,
    /// A second ensemble's output folder to compare with (a comparison section).
    #[arg(value_parser = crate::commands::path_arg, long, value_name = "DIR")]
    pub compare: Option<PathBuf>,
    /// Seed of the bootstrap intervals (default: the ensemble seed, as `sphmc stats`).
    #[arg(long, value_name = "SEED")]
    pub bootstrap_seed: Option<u64>,
}

/// Runs `sphmc report`; returns the text to print.
pub fn run(args: &ReportArgs) -> Result<String, String> {
    let (folder, summary) =
        crate::analysis::files::compute(&args.dir, args.compare.as_deref(), args.bootstrap_seed)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("report"));
    let r = write_report(&folder, &summary, &out)?;
    let written = r.figures.iter().filter(|f| f.outcome.is_ok()).count();
    let mut text = format!(
        "Wrote {} (report.md, summary.json and {written} figures)\n",
        out.display()
    );
    for f in r.figures.iter().filter(|f| f.outcome.is_err()) {
        text.push_str(&format!(
            "  left out {}: {}\n",
            f.file,
            f.outcome.as_ref().unwrap_err()
        ));
    }
    text.push_str("\nConclusion:\n");
    text.push_str(&crate::analysis::table::wrap(
        &summary.conclusion,
        100,
        "  ",
    ));
    Ok(text)
}

/// Run `sphmc report`.
pub fn command(args: &ReportArgs) -> Result<(), String> {
    print!("{}", run(args)?);
    Ok(())
}
