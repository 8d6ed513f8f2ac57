//! Bad input, the eleven reproducers of the hardening issue, one test each: every bad file or
//! flag gets one line naming the field and what is allowed (exit 2); no panic (101), abort or
//! hang; every accepted file runs, or fails as a row. Each command runs under a time limit,
//! so a hang fails the test instead of stalling the suite.

mod common;

use common::{sphmc, stderr, stdout, tempdir, write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// `sphmc ARGS` killed after `secs` seconds (a hang is a failure).
fn limited(args: &[&str], secs: u64) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sphmc"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sphmc runs");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("sphmc {args:?} did not finish within {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The quick ensemble's text with `from` replaced by `to` (which must be there).
fn quick_with(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(common::repo_file("ensembles/quick.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "quick.toml has no {from:?}");
        text = text.replacen(from, to, 1);
    }
    text
}

/// One line on stderr, exit 2, naming `field`; returns the line.
fn refused(o: &Output, field: &str) -> String {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let err = stderr(o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line expected: {err}");
    assert!(lines[0].contains(field), "{field:?} not in {:?}", lines[0]);
    assert!(
        lines[0].len() < 300,
        "{} characters: {}",
        lines[0].len(),
        lines[0]
    );
    lines[0].to_string()
}

fn check_file(dir: &Path, name: &str, text: &str) -> Output {
    let f = write(dir, name, text);
    limited(&["check", f.to_str().unwrap(), "--no-calibrate"], 30)
}

const CORRELATED: &str = "distribution = \"correlated\"\nfield = \"lognormal\"\nsd = 0.2\n";

/// Reproducer 1: A correlation length of 1e300 m saturated the kernel radius and `extent + 2r` wrapped:
/// an index out of bounds in `specimen`. Now `check` (and so every command) refuses it.
#[test]
fn r01_huge_correlation_length_is_refused_not_a_panic() {
    let d = tempdir();
    for field in ["lognormal", "gaussian"] {
        let het = format!(
            "distribution = \"correlated\"\nfield = \"{field}\"\nsd = 0.2\ncorrelation_length = 1e300\n"
        );
        let text = quick_with(&[(
            "distribution = \"uniform\"   # the paper's law\nlow = 0.0                  # relative to the mean particle mass\nhigh = 2.0",
            &het,
        )]);
        let o = check_file(d.path(), "c.toml", &text);
        refused(&o, "heterogeneity.correlation_length");
        let f = d.path().join("c.toml");
        let o = limited(
            &[
                "specimen",
                f.to_str().unwrap(),
                "--seed",
                "1",
                "--mass-digest",
            ],
            30,
        );
        refused(&o, "heterogeneity.correlation_length");
    }
}

/// Reproducer 2: Size guards in f64: 2^64 cells no longer wrap to 0 (an abort on a 6 GB allocation)
/// nor loop for ever; the count is stated in short form.
#[test]
fn r02_oversized_lattices_are_refused_at_once_with_their_count() {
    let d = tempdir();
    let shapes = [
        (
            "shape = \"box\"\ndx = 0.001\nsize = [4194.304, 4194.304, 1048.576]",
            "1.84467e19",
        ),
        (
            "shape = \"sphere\"\ndx = 0.005\ndiameter = 20971.52",
            "7.3787e19",
        ),
        (
            "shape = \"disc\"\ndx = 0.001\ndiameter = 4194.304\nthickness = 1048.576",
            "1.84467e19",
        ),
        (
            "shape = \"cylinder\"\ndx = 0.001\ndiameter = 4194.304\nlength = 1048.576\naxis = \"y\"",
            "1.84467e19",
        ),
        ("shape = \"sphere\"\ndx = 0.005\ndiameter = 20000", "6.4e19"),
    ];
    for (geometry, count) in shapes {
        let text = quick_with(&[(
            "shape = \"disc\"       # axis horizontal (y); falls along -z, edge-first\ndx = 0.005           # twice the paper's spacing: 20 particles across, 4 layers (1,264 particles)\ndiameter = 0.1       # 20 dx\nthickness = 0.02     # 4 dx",
            geometry,
        )]);
        let t = Instant::now();
        let o = check_file(d.path(), "g.toml", &text);
        let line = refused(&o, "dx");
        assert!(line.contains(count), "{count} not in {line}");
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{geometry}: {:?}",
            t.elapsed()
        );
    }
}

/// Reproducer 3: Hangs on accepted files: an output interval far below the time step ends; a floor
/// or gap at 1e308 m, a CFL of 1e-300 and a stiffness of 1e308 Pa are refused up front
/// with the numbers.
#[test]
fn r03_no_hang_on_tiny_intervals_and_impossible_runs_are_refused() {
    let d = tempdir();
    for t in ["1e-20", "1e-300", "1e-320"] {
        let text = quick_with(&[
            ("end_time = 3.0e-4", &format!("end_time = {t}")),
            (
                "output_interval = 1.0e-5",
                &format!("output_interval = {t}"),
            ),
        ]);
        let f = write(d.path(), "t.toml", &text);
        let o = limited(
            &["specimen", f.to_str().unwrap(), "--seed", "1", "--json"],
            60,
        );
        assert!(o.status.success(), "{t}: {}", stderr(&o));
    }
    for (edit, field) in [
        (("height = 0.0", "height = 1e308"), "floor.height"),
        (("height = 0.0", "height = -1e308"), "floor.height"),
        (("gap = 0.0 ", "gap = 1e308 "), "impact.gap"),
        (("cfl = 0.3", "cfl = 1e-300"), "solver.max_steps"),
    ] {
        let o = check_file(d.path(), "h.toml", &quick_with(&[edit]));
        refused(&o, field);
    }
    let elastic = quick_with(&[(
        "model = \"cscm\"       # LS-DYNA *MAT_159, parameters generated from f'c and aggregate size\ndensity = 2400.0\nfc = 43.1e6\naggregate_size = 0.008\n\n[material.overrides]\ngft = 83.25",
        "model = \"elastic\"\nyoung = 1e308\npoisson = 0.2",
    )]);
    let line = refused(&check_file(d.path(), "e.toml", &elastic), "run.end_time");
    assert!(line.contains("solver.max_steps = 10000000"), "{line}");
}

/// Reproducer 4: A result holding non-finite numbers (gravity 1e308 m/s²) is a row with status
/// "unstable"; the run goes on and ends with exit 0.
#[test]
fn r04_non_finite_results_are_unstable_rows_not_an_aborted_run() {
    let d = tempdir();
    let text = quick_with(&[
        ("gravity = 9.81", "gravity = 1e308"),
        ("end_time = 3.0e-4", "end_time = 2.0e-5"),
    ]);
    let f = write(d.path(), "g.toml", &text);
    let out = d.path().join("out");
    let o = limited(
        &[
            "run",
            f.to_str().unwrap(),
            "--count",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        120,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (rows, _) = sphmc::tables::read_specimens(&out.join("specimens.parquet")).unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r.status, sphmc::tables::Status::Unstable, "{}", r.message);
        assert!(r.message.contains("non-finite"), "{}", r.message);
    }
}

/// Reproducer 5: Arrays have their exact length; `distribution = "none"` takes no keys.
#[test]
fn r05_no_input_is_silently_dropped() {
    let d = tempdir();
    let o = check_file(
        d.path(),
        "a.toml",
        &quick_with(&[("cfl = 0.3", "cfl = 0.3\nh_bounds = [0.2, 2.0, 3.0]")]),
    );
    let line = refused(&o, "solver.h_bounds");
    assert!(line.contains("expected exactly 2 numbers, got 3"), "{line}");
    let boxed = |size: &str| {
        quick_with(&[(
            "shape = \"disc\"       # axis horizontal (y); falls along -z, edge-first\ndx = 0.005           # twice the paper's spacing: 20 particles across, 4 layers (1,264 particles)\ndiameter = 0.1       # 20 dx\nthickness = 0.02     # 4 dx",
            &format!("shape = \"box\"\ndx = 0.005\nsize = {size}"),
        )])
    };
    for size in ["[0.1, 0.1, 0.1, 99.0]", "[0.1, 0.1, 0.1, \"x\"]"] {
        let o = check_file(d.path(), "b.toml", &boxed(size));
        refused(&o, "geometry.size");
    }
    for extra in ["low = 0.5", "sd = 0.1", "zzz = 1"] {
        let text = quick_with(&[(
            "distribution = \"uniform\"   # the paper's law\nlow = 0.0                  # relative to the mean particle mass\nhigh = 2.0",
            &format!("distribution = \"none\"\n{extra}"),
        )]);
        let key = extra.split(' ').next().unwrap();
        refused(
            &check_file(d.path(), "n.toml", &text),
            &format!("heterogeneity.{key}"),
        );
    }
}

/// Reproducer 6: A material point driven to a meaningless strain or confinement is refused, not a
/// "peak stress 0 Pa" and a CSV of infinite times.
#[test]
fn r06_material_paths_beyond_meaning_are_refused() {
    let o = limited(
        &["material", "uniaxial-compression", "--strain", "1e308"],
        30,
    );
    refused(&o, "--strain");
    let o = limited(
        &["material", "triaxial-compression", "--confinement", "1e308"],
        30,
    );
    refused(&o, "--confinement");
}

/// Reproducer 7: `bench --threads` is bounded by the machine; `check` states the memory a specimen
/// needs.
#[test]
fn r07_resources_are_bounded_and_stated() {
    let o = limited(&["bench", "--threads", "100000", "--steps", "1"], 30);
    refused(&o, "--threads");
    let f = common::repo_file("ensembles/quick.toml");
    let o = limited(&["check", f.to_str().unwrap(), "--no-calibrate"], 30);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("MB per specimen"), "{}", stdout(&o));
}

/// Reproducer 8: A write that fails (the CSV path is a folder) leaves no temporary file behind.
#[test]
fn r08_failed_writes_leave_nothing_behind() {
    let d = tempdir();
    let text = quick_with(&[("end_time = 3.0e-4", "end_time = 2.0e-5")]);
    let f = write(d.path(), "q.toml", &text);
    let target = d.path().join("series");
    std::fs::create_dir(&target).unwrap();
    let before = listing(d.path());
    let o = limited(
        &[
            "specimen",
            f.to_str().unwrap(),
            "--seed",
            "1",
            "--timeseries",
            target.to_str().unwrap(),
        ],
        60,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(listing(d.path()), before);
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Reproducer 9: Errors name the field the user wrote, in words, with short numbers, on one line.
#[test]
fn r09_errors_name_the_field_in_words_on_one_line() {
    let d = tempdir();
    let over = |key: &str| quick_with(&[("gft = 83.25", &format!("gft = 83.25\n{key} = 1e308"))]);
    let line = refused(
        &check_file(d.path(), "o.toml", &over("g")),
        "material.overrides.",
    );
    assert!(line.contains("generated from the overrides g"), "{line}");
    let line = refused(
        &check_file(d.path(), "o.toml", &over("k")),
        "material.overrides.",
    );
    assert!(line.contains("overrides"), "{line}");
    let text = quick_with(&[("gft = 83.25", "gft = 1e308")]);
    let line = refused(
        &check_file(d.path(), "o.toml", &text),
        "material.overrides.",
    );
    assert!(line.contains("gft"), "{line}");
    let text = quick_with(&[("dx = 0.005 ", "dx = \"abc\" ")]);
    let line = refused(&check_file(d.path(), "t.toml", &text), "geometry.dx");
    assert!(
        line.contains("expected a number, got the string \"abc\""),
        "{line}"
    );
    let text = quick_with(&[("speed = 15.0", "speed = 1e308")]);
    let o = check_file(d.path(), "s.toml", &text);
    if !o.status.success() {
        refused(&o, "");
    }
    let text = quick_with(&[("name = \"quick\"", "name = \"a\\nb\"")]);
    refused(&check_file(d.path(), "n.toml", &text), "ensemble.name");
    // Usage errors: one line with the flag and what is allowed.
    refused(
        &limited(&["bench", "--material", "foo"], 10),
        "elastic, cscm",
    );
    refused(&limited(&["check"], 10), "<FILE>");
    refused(&limited(&["run", "x.toml", "--zzz"], 10), "--zzz");
    // A picture that cannot be written: a sentence, not a Debug chain.
    let q = write(
        d.path(),
        "q.toml",
        &quick_with(&[("end_time = 3.0e-4", "end_time = 2.0e-5")]),
    );
    let o = limited(
        &[
            "specimen",
            q.to_str().unwrap(),
            "--seed",
            "1",
            "--picture",
            "/proc/x.png",
        ],
        60,
    );
    let line = refused(&o, "/proc/x.png");
    assert!(!line.contains("Error("), "{line}");
}

/// Reproducer 10: What would fail in `run` fails in `check`: a correlation length the disc cannot hold
/// and a 300-character name; `check` of a valid file with a small `max_steps` works (its
/// timing is not the run); `--out ''` is refused.
#[test]
fn r10_check_refuses_what_run_would() {
    let d = tempdir();
    let het = format!("{CORRELATED}correlation_length = 1.0\n");
    let text = quick_with(&[(
        "distribution = \"uniform\"   # the paper's law\nlow = 0.0                  # relative to the mean particle mass\nhigh = 2.0",
        &het,
    )]);
    refused(
        &check_file(d.path(), "c.toml", &text),
        "heterogeneity.correlation_length",
    );
    let long = "n".repeat(300);
    let text = quick_with(&[("name = \"quick\"", &format!("name = \"{long}\""))]);
    refused(&check_file(d.path(), "l.toml", &text), "ensemble.name");
    let text = quick_with(&[
        ("end_time = 3.0e-4", "end_time = 5.0e-6"),
        ("output_interval = 1.0e-5", "output_interval = 1.0e-6"),
        ("cfl = 0.3", "cfl = 0.3\nmax_steps = 15"),
    ]);
    let f = write(d.path(), "m.toml", &text);
    let o = limited(&["check", f.to_str().unwrap()], 60);
    assert!(o.status.success(), "{}", stderr(&o));
    let q = common::repo_file("ensembles/quick.toml");
    refused(
        &limited(&["run", q.to_str().unwrap(), "--out", ""], 10),
        "--out",
    );
}

/// Reproducer 11: `merge` range-checks every value of a shard and names the shard at fault.
#[test]
fn r11_merge_refuses_edited_shards_naming_them() {
    let d = tempdir();
    let text = quick_with(&[("end_time = 3.0e-4", "end_time = 2.0e-5")]);
    let f = write(d.path(), "q.toml", &text);
    let out = d.path().join("out");
    let o = limited(
        &[
            "run",
            f.to_str().unwrap(),
            "--count",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        120,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let shard: PathBuf = out.join("shards/heterogeneous_1.json");
    let good = std::fs::read_to_string(&shard).unwrap();
    let edits = [
        ("\"crack_count\":", "-5", "crack_count"),
        ("\"max_damage\":", "7.5", "max_damage"),
        ("\"status\":", "\"broken\"", "broken"),
    ];
    for (key, bad, needle) in edits {
        let at = good.find(key).unwrap() + key.len();
        let end = at + good[at..].find([',', '}']).unwrap();
        std::fs::write(&shard, format!("{}{bad}{}", &good[..at], &good[end..])).unwrap();
        let o = limited(&["merge", out.to_str().unwrap()], 30);
        let line = refused(&o, "heterogeneous_1.json");
        assert!(line.contains(needle), "{line}");
    }
    std::fs::write(&shard, good).unwrap();
    let o = sphmc(&["merge", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}
