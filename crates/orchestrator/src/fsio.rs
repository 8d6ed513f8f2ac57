//! The one way sphmc writes a file, and the run lock.
//!
//! Every file sphmc leaves behind (tables, shards, manifests, pictures, VTK snapshots, CSV,
//! Markdown, job scripts) is written here: into a temporary file beside its final name,
//! fsynced, renamed onto the name, and the folder fsynced. A reader therefore sees the old
//! file or the whole new one, never a part (a rename within one folder is atomic on POSIX
//! file systems), and a finished file survives a crash of the machine. On failure the
//! temporary file is removed and the final name is untouched.
//!
//! Temporary names follow one scheme, `.<name>~<host>~<pid>~<n>.tmp[.<ext>]`: hidden (a dot
//! name, never read as a result), unique per process and write, naming the writer so that a
//! later run can tell a dead writer's leftovers from a live one's ([`is_stale_temporary`]),
//! and keeping the final extension (image encoders choose the format by it).
//!
//! The run lock ([`RunLock`]) makes one unsharded run own an output folder; it is here
//! because its staleness test is the same host-and-process check as the temporaries'.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// A temporary file older than this is garbage whoever wrote it (every file sphmc writes is
/// written in well under a minute once its content exists).
pub const TEMP_MAX_AGE: Duration = Duration::from_secs(15 * 60);

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Why an atomic write failed: the caller's own writing, or a file-system step.
#[derive(Debug)]
pub enum WriteError<E> {
    /// The content could not be produced (the caller's error).
    Content(E),
    /// A file-system step failed; `action` says which (`create`, `flush`, `sync`, `rename`).
    Io {
        action: &'static str,
        tmp: PathBuf,
        source: io::Error,
    },
}

impl<E: std::fmt::Display> WriteError<E> {
    /// One line: `cannot write PATH: …`.
    pub fn describe(&self, path: &Path) -> String {
        match self {
            WriteError::Content(e) => format!("cannot write {}: {e}", path.display()),
            WriteError::Io {
                action,
                tmp,
                source,
            } => format!(
                "cannot write {}: cannot {action} the temporary file {}: {source}",
                path.display(),
                tmp.display()
            ),
        }
    }
}

/// The temporary name for a write of `path` (see the module doc).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(
        ".{name}~{}~{}~{}.tmp{ext}",
        hostname(),
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ))
}

/// (host, pid) of one of our temporary names.
pub fn parse_temp_name(name: &str) -> Option<(String, u32)> {
    if !(name.starts_with('.') && name.contains(".tmp")) {
        return None;
    }
    let mut parts = name.split('~');
    let _name = parts.next()?;
    let host = parts.next()?;
    let pid = parts.next()?.parse().ok()?;
    Some((host.to_string(), pid))
}

/// Is the file `name` (in a folder, with metadata `meta`) a temporary file of a writer that
/// is gone: one of this host whose process no longer lives, or any older than
/// [`TEMP_MAX_AGE`]?
pub fn is_stale_temporary(name: &str, meta: &fs::Metadata) -> bool {
    if !(name.starts_with('.') && name.contains(".tmp")) {
        return false;
    }
    let old = meta
        .modified()
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .is_some_and(|age| age > TEMP_MAX_AGE);
    let dead_here =
        parse_temp_name(name).is_some_and(|(h, pid)| h == hostname() && !process_alive(pid, None));
    old || dead_here
}

/// Write `path` through `write`, which gets the open temporary file; then fsync, rename,
/// fsync the folder.
pub fn write_atomically<E>(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), E>,
) -> Result<(), WriteError<E>> {
    let tmp = temp_path(path);
    let io = |action: &'static str, tmp: &Path| {
        let tmp = tmp.to_path_buf();
        move |source| WriteError::Io {
            action,
            tmp,
            source,
        }
    };
    let result = (|| {
        let mut f = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(io("create", &tmp))?;
        write(&mut f).map_err(WriteError::Content)?;
        f.flush().map_err(io("flush", &tmp))?;
        f.sync_all().map_err(io("sync", &tmp))?;
        drop(f);
        commit(&tmp, path).map_err(io("rename", &tmp))
    })();
    if result.is_err() {
        // Best effort: after a successful rename the name is gone and this does nothing.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Let `produce` create the file itself at a temporary path (same folder and extension as
/// `path`), for writers that insist on a path (image encoders); then fsync, rename, fsync
/// the folder.
pub fn produce_atomically<E>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), WriteError<E>> {
    let tmp = temp_path(path);
    let result = produce(&tmp).map_err(WriteError::Content).and_then(|()| {
        let io = |action: &'static str| {
            let tmp = tmp.clone();
            move |source| WriteError::Io {
                action,
                tmp,
                source,
            }
        };
        File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(io("sync"))?;
        commit(&tmp, path).map_err(io("rename"))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Write `bytes` to `path` atomically; the error is one line naming the path.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), String> {
    write_atomically(path, |f| f.write_all(bytes)).map_err(|e| e.describe(path))
}

/// Rename the synced temporary file onto `path` and make the rename durable.
fn commit(tmp: &Path, path: &Path) -> io::Result<()> {
    fs::rename(tmp, path)?;
    sync_parent(path)
}

/// fsync the folder holding `path` (POSIX: the name lives in the folder). Windows cannot
/// open a folder as a file; its rename is durable with the file.
fn sync_parent(path: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        File::open(dir)?.sync_all()?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// This machine's host name (`/proc/sys/kernel/hostname`), or "localhost"; '~' (the temporary
/// names' separator) becomes '-'.
pub fn hostname() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().replace('~', "-"))
        .ok()
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// The start time of process `pid` (clock ticks since boot, field 22 of /proc/PID/stat).
fn process_start(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let after = &stat[stat.rfind(')')? + 1..];
    after.split_whitespace().nth(19)?.parse().ok()
}

/// Is process `pid` alive on this host (and, if `start` is given, the same process, not a
/// later one that reused the pid)? Without /proc (not Linux) every process counts as alive,
/// so nothing is ever taken for stale.
fn process_alive(pid: u32, start: Option<u64>) -> bool {
    if !Path::new("/proc/self/stat").exists() {
        return true;
    }
    match (process_start(pid), start) {
        (None, _) => false,
        (Some(now), Some(then)) => now == then,
        (Some(_), None) => true,
    }
}

/// The lock of an unsharded run on a folder (`DIR/<name>`, created with `create_new`, holding
/// host, pid and the process's start time), removed when dropped.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

impl RunLock {
    /// Take `dir/name`, replacing a stale lock (same host, and its process gone or its pid
    /// reused by a process that started later). Fails, naming the holder, while another
    /// process holds it; a lock of another host is never taken for stale (that host may be
    /// alive, and cannot be checked from here).
    pub fn acquire(dir: &Path, name: &str) -> Result<RunLock, String> {
        let path = dir.join(name);
        let host = hostname();
        let pid = std::process::id();
        let content = format!(
            "host={host}\npid={pid}\nstart={}\n",
            process_start(pid).unwrap_or(0)
        );
        for attempt in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(content.as_bytes())
                        .and_then(|()| f.sync_all())
                        .and_then(|()| sync_parent(&path))
                        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                    return Ok(RunLock { path });
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt == 0 => {
                    let held = fs::read_to_string(&path).unwrap_or_default();
                    let field = |k: &str| {
                        held.lines()
                            .find_map(|l| l.strip_prefix(&format!("{k}=")))
                            .unwrap_or("")
                            .to_string()
                    };
                    let (h, p, s) = (field("host"), field("pid"), field("start"));
                    let their_pid: Option<u32> = p.parse().ok();
                    let stale =
                        h == host && their_pid.is_some_and(|p| !process_alive(p, s.parse().ok()));
                    if !stale {
                        let whom = if h == host {
                            format!("pid {p} on this host")
                        } else {
                            format!("pid {p} on host {h}, which cannot be checked from here")
                        };
                        return Err(format!(
                            "{} is in use by another sphmc run ({whom}, lock file {}); wait for it to end, or delete the lock file if that process is gone",
                            dir.display(),
                            path.display()
                        ));
                    }
                    let _ = fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(format!("--out: cannot write into {}: {e}", dir.display()));
                }
            }
        }
        Err(format!(
            "{}: another run took the lock while a stale one was being replaced",
            path.display()
        ))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_hidden_and_parse() {
        let t = temp_path(Path::new("/d/pictures/heterogeneous_7.png"));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".heterogeneous_7.png~"), "{name}");
        assert!(name.ends_with(".tmp.png"), "{name}");
        assert_eq!(
            parse_temp_name(&name),
            Some((hostname(), std::process::id()))
        );
        assert_eq!(parse_temp_name("heterogeneous_7.png"), None);
    }

    #[test]
    fn this_process_is_alive_and_a_reused_pid_is_not() {
        let me = std::process::id();
        let start = process_start(me);
        assert!(start.is_some());
        assert!(process_alive(me, start));
        assert!(!process_alive(me, start.map(|s| s + 1)));
        assert!(!process_alive(u32::MAX - 1, None));
    }

    #[test]
    fn writes_replace_whole_and_failures_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_bytes(&path, b"first").unwrap();
        write_bytes(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        // The content fails half-way: the old file stays, no temporary is left.
        let e = write_atomically(&path, |f| {
            f.write_all(b"par").unwrap();
            Err::<(), _>("no more data")
        })
        .unwrap_err();
        assert!(e.describe(&path).contains("no more data"));
        assert_eq!(fs::read(&path).unwrap(), b"second");
        // A folder where the file should be: the rename fails, nothing is left behind.
        let folder = dir.path().join("b.csv");
        fs::create_dir(&folder).unwrap();
        fs::write(folder.join("x"), "x").unwrap();
        let e = write_bytes(&folder, b"x").unwrap_err();
        assert!(e.contains("cannot rename the temporary file"), "{e}");
        let left: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        let mut left = left;
        left.sort();
        assert_eq!(left, ["a.txt", "b.csv"]);
        // produce_atomically: the producer's error is reported and its file removed.
        let img = dir.path().join("p.png");
        let e = produce_atomically(&img, |tmp| {
            fs::write(tmp, "half").unwrap();
            Err::<(), _>("encoder failed")
        })
        .unwrap_err();
        assert!(e.describe(&img).contains("encoder failed"));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn stale_temporaries_are_those_of_dead_writers() {
        let dir = tempfile::tempdir().unwrap();
        let mine = temp_path(&dir.path().join("x.json"));
        fs::write(&mine, "").unwrap();
        let dead = dir.path().join(format!(
            ".x.json~{}~{}~0.tmp.json",
            hostname(),
            u32::MAX - 1
        ));
        fs::write(&dead, "").unwrap();
        let elsewhere = dir.path().join(".x.json~elsewhere~1~0.tmp.json");
        fs::write(&elsewhere, "").unwrap();
        let name = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
        let meta = |p: &Path| fs::metadata(p).unwrap();
        assert!(!is_stale_temporary(&name(&mine), &meta(&mine)));
        assert!(is_stale_temporary(&name(&dead), &meta(&dead)));
        assert!(!is_stale_temporary(&name(&elsewhere), &meta(&elsewhere)));
    }

    #[test]
    fn lock_is_exclusive_and_stale_locks_are_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let a = RunLock::acquire(dir.path(), "run.lock").unwrap();
        let e = RunLock::acquire(dir.path(), "run.lock").unwrap_err();
        assert!(e.contains("in use by another sphmc run"), "{e}");
        drop(a);
        assert!(!dir.path().join("run.lock").exists());
        // A lock of a process that no longer exists on this host.
        fs::write(
            dir.path().join("run.lock"),
            format!("host={}\npid={}\nstart=1\n", hostname(), u32::MAX - 1),
        )
        .unwrap();
        let b = RunLock::acquire(dir.path(), "run.lock").unwrap();
        drop(b);
        // A lock of another host is never taken for stale.
        fs::write(
            dir.path().join("run.lock"),
            "host=elsewhere\npid=1\nstart=1\n",
        )
        .unwrap();
        let e = RunLock::acquire(dir.path(), "run.lock").unwrap_err();
        assert!(e.contains("host elsewhere"), "{e}");
    }
}
