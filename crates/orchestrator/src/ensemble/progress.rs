//! Progress of an ensemble run on stderr.
//!
//! On a terminal (stderr is one and `TERM` is not `dumb`): an indicatif [`MultiProgress`] with
//! an overall bar (specimens done of total, elapsed, ETA, specimens per hour) and one line per
//! running specimen (its label and the simulated time reached of the end time); finished
//! specimens are printed above the bars. Otherwise (Slurm logs, CI, pipes — where indicatif
//! draws nothing) one plain log line per finished specimen: label, status, wall seconds,
//! done/total, rate and ETA. Both are safe to use from every worker thread.

use crate::ensemble::specimen::SpecimenId;
use crate::tables::SpecimenRow;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Per-specimen bars are updated at most this often (the solver reports every output time).
const LINE_REFRESH: Duration = Duration::from_millis(100);

/// Resolution of a specimen's bar: the simulated time in thousandths of the end time.
const LINE_STEPS: u64 = 1000;

/// The progress display of one run.
pub struct Progress {
    fancy: Option<Fancy>,
    start: Instant,
    end_time: f64,
    counts: Mutex<Counts>,
}

struct Fancy {
    multi: MultiProgress,
    overall: ProgressBar,
}

#[derive(Default)]
struct Counts {
    total: u64,
    done: u64,
}

/// The line of one running specimen.
pub struct SpecimenLine {
    bar: Option<ProgressBar>,
    last: Instant,
    end_time: f64,
}

impl SpecimenLine {
    /// The specimen reached simulated time `t`.
    pub fn reached(&mut self, t: f64) {
        let Some(bar) = &self.bar else { return };
        if self.last.elapsed() < LINE_REFRESH && t < self.end_time {
            return;
        }
        self.last = Instant::now();
        let frac = (t / self.end_time).clamp(0.0, 1.0);
        bar.set_position((frac * LINE_STEPS as f64).round() as u64);
        bar.set_message(format!("t = {t:.3e} of {:.3e} s", self.end_time));
    }
}

/// "1:02:03" or "2:03".
pub fn clock(d: Duration) -> String {
    let s = d.as_secs();
    if s >= 3600 {
        format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
    } else {
        format!("{}:{:02}", s / 60, s % 60)
    }
}

impl Progress {
    /// A display for `total` specimens of simulated length `end_time`; a terminal display if
    /// stderr is a terminal, plain lines otherwise.
    pub fn new(total: u64, end_time: f64) -> Progress {
        let term =
            std::io::stderr().is_terminal() && std::env::var("TERM").map_or(true, |t| t != "dumb");
        let fancy = term.then(|| {
            let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "{prefix:>12} [{bar:30}] {pos}/{len} specimens  {elapsed} elapsed, ETA {eta}, {rate} specimens/h",
            )
            .expect("a valid template")
            .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.0}", s.per_sec() * 3600.0);
            })
            .progress_chars("=> ");
            let overall = multi.add(
                ProgressBar::new(total)
                    .with_style(style)
                    .with_prefix("ensemble"),
            );
            overall.enable_steady_tick(Duration::from_millis(500));
            Fancy { multi, overall }
        });
        Progress {
            fancy,
            start: Instant::now(),
            end_time,
            counts: Mutex::new(Counts { total, done: 0 }),
        }
    }

    /// A display that shows nothing (library use, tests).
    pub fn hidden(total: u64, end_time: f64) -> Progress {
        Progress {
            fancy: None,
            start: Instant::now(),
            end_time,
            counts: Mutex::new(Counts { total, done: 0 }),
        }
    }

    /// More specimens were added to the run (`--until`).
    pub fn add_total(&self, more: u64) {
        let mut c = self.counts.lock().expect("progress counts");
        c.total += more;
        if let Some(f) = &self.fancy {
            f.overall.set_length(c.total);
        }
    }

    /// A log line (above the bars on a terminal).
    pub fn log(&self, line: &str) {
        match &self.fancy {
            Some(f) => {
                let _ = f.multi.println(line);
            }
            None => eprintln!("{line}"),
        }
    }

    /// A specimen starts.
    pub fn start(&self, id: SpecimenId) -> SpecimenLine {
        let bar = self.fancy.as_ref().map(|f| {
            let style = ProgressStyle::with_template("{prefix:>12} [{bar:30}] {msg}")
                .expect("a valid template")
                .progress_chars("=> ");
            let bar = f.multi.add(
                ProgressBar::new(LINE_STEPS)
                    .with_style(style)
                    .with_prefix(id.label())
                    .with_message("starting"),
            );
            bar.tick();
            bar
        });
        SpecimenLine {
            bar,
            last: Instant::now(),
            end_time: self.end_time,
        }
    }

    /// A specimen finished (committed) with `row`; `note` is appended to its line.
    pub fn finish(&self, line: SpecimenLine, id: SpecimenId, row: &SpecimenRow, note: &str) {
        let (done, total) = {
            let mut c = self.counts.lock().expect("progress counts");
            c.done += 1;
            (c.done, c.total)
        };
        let elapsed = self.start.elapsed();
        let per_hour = done as f64 / elapsed.as_secs_f64().max(1e-9) * 3600.0;
        let eta = Duration::from_secs_f64(
            (total.saturating_sub(done)) as f64 / (per_hour / 3600.0).max(1e-12),
        );
        let status = if row.message.is_empty() {
            row.status.to_string()
        } else {
            format!("{} ({})", row.status, row.message)
        };
        let text = format!(
            "sphmc run: {} {status} in {:.1} s; {done}/{total} done, {per_hour:.0} specimens/h, ETA {}{note}",
            id.label(),
            row.wall_seconds,
            clock(eta)
        );
        if let Some(bar) = line.bar {
            bar.finish_and_clear();
            if let Some(f) = &self.fancy {
                f.multi.remove(&bar);
            }
        }
        if let Some(f) = &self.fancy {
            f.overall.inc(1);
        }
        self.log(&text);
    }

    /// A specimen was abandoned (the run is stopping).
    pub fn abandon(&self, line: SpecimenLine) {
        if let (Some(bar), Some(f)) = (line.bar, &self.fancy) {
            bar.finish_and_clear();
            f.multi.remove(&bar);
        }
    }

    /// Remove the bars (before the final summary).
    pub fn close(&self) {
        if let Some(f) = &self.fancy {
            f.overall.finish_and_clear();
            let _ = f.multi.clear();
        }
    }

    /// Time since the display was created.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
}
