//! Ensemble output folders for the `sphmc stats` and `sphmc report` tests: the quick ensemble
//! run by `sphmc run` (the homogeneous baseline and the first few seeds, a few seconds each),
//! built once per test binary, and folders derived from it by rewriting its specimens table
//! (other statuses, no baseline, shifted values for a second ensemble). Derived folders carry
//! the manifest but no fields or pictures, on purpose.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use sphmc::tables::SpecimenRow;
use sphmc::tables::{read_specimens, write_specimens};

use crate::common::{repo_file, sphmc, stderr};

/// Heterogeneous specimens of the shared quick folder.
pub const QUICK_COUNT: usize = 3;

/// A folder of this test binary under Cargo's temporary folder, emptied.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(env!("CARGO_CRATE_NAME"))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// `sphmc run ensembles/quick.toml --count QUICK_COUNT` into a folder of this test binary,
/// once; later calls return the same folder. Treat it as read-only (derive to change it).
pub fn quick_folder() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("quick");
        let quick = repo_file("ensembles/quick.toml");
        let count = QUICK_COUNT.to_string();
        let o = sphmc(&[
            "run",
            quick.to_str().unwrap(),
            "--count",
            &count,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "sphmc run failed: {}", stderr(&o));
        dir
    })
}

/// The specimens of a folder.
pub fn specimens(dir: &Path) -> Vec<SpecimenRow> {
    read_specimens(&dir.join("specimens.parquet"))
        .expect("specimens.parquet")
        .0
}

/// A copy of `src`'s specimens table (same metadata) and manifest in a new folder `name`,
/// with the rows edited by `edit`.
pub fn derive(src: &Path, name: &str, edit: impl FnOnce(&mut Vec<SpecimenRow>)) -> PathBuf {
    let dst = scratch(name);
    let (mut rows, meta) = read_specimens(&src.join("specimens.parquet")).expect("specimens");
    edit(&mut rows);
    write_specimens(&dst.join("specimens.parquet"), &rows, &meta).expect("write specimens");
    let manifest = src.join("ensemble.json");
    if manifest.is_file() {
        std::fs::copy(&manifest, dst.join("ensemble.json")).expect("copy manifest");
    }
    dst
}
