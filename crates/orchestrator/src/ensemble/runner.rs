//! Running a list of specimens in parallel and committing each one to the output folder.
//!
//! Parallelism: one dedicated rayon pool of `jobs` threads (never the global pool, so
//! `RAYON_NUM_THREADS` and other users of rayon in the process do not change it). Each thread
//! runs one worker loop ([`rayon::ThreadPool::broadcast`] puts exactly one on every thread)
//! that takes the next specimen from a shared counter and runs it to the end: so exactly
//! `min(jobs, specimens)` specimens run at a time, in list order. The solver's own parallel
//! loops inside a specimen run on the same pool: while all workers are busy with their own
//! specimens, those loops mostly run on their own thread; a thread whose loop has run out of
//! specimens (the tail of the run) steals pieces of the others' loops and so shortens the
//! tail instead of idling. No specimen-level task can be stolen (the loops are broadcast, not
//! spawned), so no specimen ever waits inside another. Results do not depend on any of this:
//! a specimen is bit-identical on 1 or N threads (the solver's contract, docs/heterogeneity.md §4).
//!
//! Commit order per specimen (the shard is the commit point, see [`crate::ensemble::folder`]): final
//! fields, then the damage picture (if the ensemble asks for pictures), then the shard. A
//! failed write (full disk, a path that cannot be written) stops the run: no further specimen
//! starts, the running ones are abandoned uncommitted, and the error is returned. A picture
//! that cannot be drawn (e.g. the positions of an unstable specimen hold NaN) is only a note:
//! the result is committed anyway.

use crate::ensemble::config::Ensemble;
use crate::ensemble::folder::{Manifest, OutputDir, table_metadata};
use crate::ensemble::progress::Progress;
use crate::ensemble::result::SpecimenResult;
use crate::ensemble::specimen::{Observation, SpecimenId, run_specimen};
use crate::fsio::{WriteError, produce_atomically};
use crate::tables;
use crate::tables::{Status, field_rows};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// How a batch of specimens went.
#[derive(Clone, Debug, Default)]
pub struct BatchReport {
    /// The committed results (rows only: their time series are in the shards), in the order
    /// they finished.
    pub results: Vec<SpecimenResult>,
    /// Pictures that could not be drawn, as messages.
    pub picture_notes: Vec<String>,
}

impl BatchReport {
    /// (ok, unstable, error) counts.
    pub fn counts(&self) -> (usize, usize, usize) {
        count_statuses(self.results.iter())
    }

    /// Σ of the specimens' own wall times, s.
    pub fn specimen_seconds(&self) -> f64 {
        self.results.iter().map(|r| r.row.wall_seconds).sum()
    }
}

/// (ok, unstable, error) counts of results.
pub fn count_statuses<'a>(
    results: impl Iterator<Item = &'a SpecimenResult>,
) -> (usize, usize, usize) {
    let mut c = (0, 0, 0);
    for r in results {
        match r.row.status {
            Status::Ok => c.0 += 1,
            Status::Unstable => c.1 += 1,
            Status::Error => c.2 += 1,
        }
    }
    c
}

/// The default number of parallel specimens: `SLURM_CPUS_PER_TASK` inside a Slurm task,
/// else the CPUs this process may use.
pub fn default_jobs() -> usize {
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|&n| n >= 1)
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
}

/// Runs specimens of one ensemble into one output folder.
pub struct Runner<'a> {
    pub ens: &'a Ensemble,
    pub out: &'a OutputDir,
    pub manifest: &'a Manifest,
    pub progress: &'a Progress,
    pool: rayon::ThreadPool,
}

impl<'a> Runner<'a> {
    /// A runner with a pool of `jobs` threads.
    pub fn new(
        ens: &'a Ensemble,
        out: &'a OutputDir,
        manifest: &'a Manifest,
        progress: &'a Progress,
        jobs: usize,
    ) -> Result<Runner<'a>, String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .thread_name(|i| format!("sphmc-worker-{i}"))
            .build()
            .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
        Ok(Runner {
            ens,
            out,
            manifest,
            progress,
            pool,
        })
    }

    /// Run and commit `ids`, at most `jobs` at a time, in list order. Returns what was
    /// committed; on a failed write, the first error (after the running specimens stopped).
    pub fn run(&self, ids: &[SpecimenId]) -> Result<BatchReport, String> {
        let next = AtomicUsize::new(0);
        let stop = AtomicBool::new(false);
        let first_error: Mutex<Option<String>> = Mutex::new(None);
        let report = Mutex::new(BatchReport::default());
        self.pool.broadcast(|_| {
            loop {
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(&id) = ids.get(k) else { break };
                let mut line = self.progress.start(id);
                let mut run = run_specimen(self.ens, id, &mut |o: &Observation| {
                    line.reached(o.sample.t_s);
                    !stop.load(Ordering::SeqCst)
                });
                if stop.load(Ordering::SeqCst) {
                    // Cut short: not a result.
                    self.progress.abandon(line);
                    break;
                }
                if !self.ens.output.timeseries {
                    run.result.series.clear();
                }
                match self.commit(id, &run) {
                    Ok(note) => {
                        let note_text = note
                            .as_ref()
                            .map(|n| format!("; picture not drawn: {n}"))
                            .unwrap_or_default();
                        self.progress.finish(line, id, &run.result.row, &note_text);
                        let mut r = report.lock().expect("report");
                        // The row is what the summary needs; the series is in the shard.
                        run.result.series = Vec::new();
                        r.results.push(run.result);
                        r.picture_notes.extend(note);
                    }
                    Err(e) => {
                        self.progress.abandon(line);
                        stop.store(true, Ordering::SeqCst);
                        first_error.lock().expect("error slot").get_or_insert(e);
                        break;
                    }
                }
            }
        });
        match first_error.into_inner().expect("error slot") {
            Some(e) => Err(e),
            None => Ok(report.into_inner().expect("report")),
        }
    }

    /// Fields, picture, shard — in this order. Returns a note if the picture was not drawn.
    fn commit(
        &self,
        id: SpecimenId,
        run: &crate::ensemble::specimen::SpecimenRun,
    ) -> Result<Option<String>, String> {
        let mut note = None;
        if let Some(p) = &run.particles {
            let rows = field_rows(id.seed(), p);
            tables::write_fields(
                &self.out.fields_path(id),
                &rows,
                &table_metadata(self.manifest),
            )
            .map_err(|e| e.to_string())?;
            if self.ens.output.damage_pictures {
                let title = format!(
                    "{} of {}: damage at t = {:.3} ms ({})",
                    id.label(),
                    self.ens.ensemble.name,
                    run.result.row.end_time_s * 1e3,
                    run.result.row.status
                );
                let path = self.out.picture_path(id);
                let drawn = produce_atomically(&path, |tmp| {
                    crate::pictures::damage::draw_damage_picture(
                        &path,
                        tmp,
                        p,
                        self.ens.geometry.dx,
                        &title,
                        false,
                    )
                });
                match drawn {
                    Ok(()) => {}
                    // Drawing failed: a note. The rename or sync failed: an I/O error.
                    Err(WriteError::Content(e)) => note = Some(e),
                    Err(e) => return Err(e.describe(&path)),
                }
            }
        }
        self.out.write_shard(self.manifest, &run.result)?;
        Ok(note)
    }
}
