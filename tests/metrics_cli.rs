//! `sphmc metrics`: a finished run's end-state metrics recomputed from its saved fields. With
//! the run's own thresholds the specimens and cracks tables come back value for value; with
//! other thresholds only the end-state metrics (cracks, crack topology, crushing, fragments,
//! damage) change, the time-history ones keep the run's values, and the metadata records both
//! sets of thresholds.

mod common;

use common::{sphmc, stderr, tempdir};
use sphmc::tables::metrics::METRICS;
use sphmc::tables::{read_cracks, read_specimens};

#[test]
fn metrics_from_fields_reproduce_the_run_and_follow_new_thresholds() {
    let tmp = tempdir();
    let run = tmp.path().join("run");
    let quick = common::repo_file("ensembles/quick.toml");
    let o = sphmc(&[
        "run",
        quick.to_str().unwrap(),
        "--count",
        "3",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (rows, meta) = read_specimens(&run.join("specimens.parquet")).unwrap();
    let (cracks, _) = read_cracks(&run.join("cracks.parquet")).unwrap();
    assert!(!cracks.is_empty(), "the quick disc cracks");

    // Own thresholds, into another folder: the same rows and crack paths.
    let same = tmp.path().join("same");
    let o = sphmc(&[
        "metrics",
        run.to_str().unwrap(),
        "--out",
        same.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (again, again_meta) = read_specimens(&same.join("specimens.parquet")).unwrap();
    assert_eq!(again, rows);
    assert_eq!(again_meta.thresholds, meta.thresholds);
    assert_eq!(read_cracks(&same.join("cracks.parquet")).unwrap().0, cracks);
    assert!(same.join("timeseries.parquet").is_file());

    // Lower thresholds: more cracked particles, the time history untouched.
    let low = tmp.path().join("low");
    let o = sphmc(&[
        "metrics",
        run.to_str().unwrap(),
        "--out",
        low.to_str().unwrap(),
        "--crack-threshold",
        "0.5",
        "--min-crack-length",
        "0.1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (low_rows, low_meta) = read_specimens(&low.join("specimens.parquet")).unwrap();
    assert!(
        low_meta.thresholds.contains("\"crack_threshold\":0.5"),
        "{}",
        low_meta.thresholds
    );
    assert_eq!(low_meta.extra["sphmc.run_thresholds"], meta.thresholds);
    let mut changed = std::collections::BTreeSet::new();
    for (a, b) in rows.iter().zip(&low_rows) {
        assert_eq!((a.seed, a.variant, a.status), (b.seed, b.variant, b.status));
        assert!(
            b.metrics.count("cracked_particles") >= a.metrics.count("cracked_particles"),
            "seed {}",
            a.seed
        );
        for m in METRICS {
            if a.metrics.get(m.column) != b.metrics.get(m.column) {
                changed.insert(m.column);
                assert!(
                    m.end_state,
                    "{} changed but is a time-history metric",
                    m.column
                );
            }
        }
    }
    assert!(changed.contains("cracked_particles"), "{changed:?}");

    // Bad flags: one line naming the flag.
    let o = sphmc(&["metrics", run.to_str().unwrap(), "--crack-threshold", "2"]);
    common::assert_one_line_error(&o, "--crack-threshold");
}
