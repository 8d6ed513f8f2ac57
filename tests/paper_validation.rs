//! The paper's drop test at full resolution (ensembles/paper.toml: 10,112 particles, CSCM,
//! 15 m/s), the homogeneous specimen and ten heterogeneous ones — the physics checks of the
//! drop-test issue (done-when 1–3). About 7 minutes on 2 cores, so it is `#[ignore]`d: run it
//! with `just validate` (or `cargo test --release -p sphmc --test paper_validation --
//! --ignored --nocapture`).
//!
//! What the paper reports (Hušek et al., section 5): the homogeneous disc shows a crushed
//! region at the contact and one marginal crack through the centre, symmetric, which does not
//! open further; the heterogeneous discs fail more, several with more than one marginal crack
//! at once.

mod common;
use common::*;
use std::collections::HashMap;

#[test]
#[ignore]
fn paper_drop_test_homogeneous_and_ten_heterogeneous_specimens() {
    let file = repo_file("ensembles/paper.toml");
    let ens = sphmc::ensemble::config::Ensemble::load(&file).unwrap();
    let dx = ens.geometry.dx;
    let dir = tempdir();
    let out = dir.path().join("paper");
    let o = sphmc(&[
        "run",
        file.to_str().unwrap(),
        "--count",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (rows, _) = sphmc::tables::read_specimens(&out.join("specimens.parquet")).unwrap();
    assert_eq!(rows.len(), 11);
    for r in &rows {
        assert_eq!(
            r.status,
            sphmc::tables::Status::Ok,
            "seed {}: {}",
            r.seed,
            r.message
        );
        // Done-when 3: energy balance within 5 %, wall impulse = momentum change within 1 %.
        assert!(
            r.metrics.real("energy_balance_error").unwrap().abs() < 0.05,
            "seed {}",
            r.seed
        );
        assert!(
            r.metrics.real("impulse_balance_error").unwrap() < 0.01,
            "seed {}",
            r.seed
        );
    }
    let hom = rows
        .iter()
        .find(|r| r.variant == sphmc::tables::Variant::Homogeneous)
        .unwrap();
    let het: Vec<_> = rows
        .iter()
        .filter(|r| r.variant == sphmc::tables::Variant::Heterogeneous)
        .collect();
    let het_mean = |f: &dyn Fn(&sphmc::tables::SpecimenRow) -> f64| {
        het.iter().map(|r| f(r)).sum::<f64>() / het.len() as f64
    };
    println!(
        "seed  cracks  failed  failure time [ms]  crushed [cm3]  largest crack: extent, mean x [mm]"
    );
    for r in &rows {
        println!(
            "{:4}  {:6}  {:6}  {:>17}  {:13.2}  {:.2}, {:+.2}",
            r.seed,
            r.crack_count().unwrap(),
            r.failed(),
            r.failure_time_s()
                .map_or("—".into(), |t| format!("{:.3}", t * 1e3)),
            r.metrics.real("crushed_volume_m3").unwrap() * 1e6,
            r.metrics.real("largest_crack_extent_fraction").unwrap(),
            r.metrics.real("largest_crack_mean_x_m").unwrap_or(f64::NAN) * 1e3
        );
    }

    // Done-when 1: the homogeneous specimen crushes at the contact and has one crack, through
    // the centre along the impact direction (mean horizontal position within 2 dx of the
    // axis), and mirror-symmetric.
    assert!(
        hom.metrics.count("crushed_particles").unwrap() > 0,
        "no crushed zone"
    );
    assert_eq!(hom.crack_count(), Some(1));
    assert!(hom.metrics.real("largest_crack_mean_x_m").unwrap().abs() < 2.0 * dx);
    assert!(
        hom.metrics.real("largest_crack_extent_fraction").unwrap() > 0.5,
        "the crack must reach through the centre"
    );
    let (fields, _) =
        sphmc::tables::read_fields(&out.join("fields/homogeneous_0.parquet")).unwrap();
    let key = |x: f64, y: f64, z: f64| {
        (
            (x / (0.5 * dx)).round() as i64,
            (y / (0.5 * dx)).round() as i64,
            (z / (0.5 * dx)).round() as i64,
        )
    };
    let at: HashMap<_, usize> = fields
        .iter()
        .enumerate()
        .map(|(k, f)| (key(f.x0_m, f.y0_m, f.z0_m), k))
        .collect();
    let cracked = |b: f64| b >= ens.metrics.crack_threshold;
    let mismatched = fields
        .iter()
        .filter(|f| {
            cracked(f.d_brittle) != cracked(fields[at[&key(-f.x0_m, f.y0_m, f.z0_m)]].d_brittle)
        })
        .count();
    let n_cracked = fields.iter().filter(|f| cracked(f.d_brittle)).count();
    println!(
        "homogeneous: {mismatched} of {n_cracked} cracked particles have an uncracked mirror image"
    );
    assert!(
        (mismatched as f64) < 0.05 * n_cracked as f64,
        "not mirror-symmetric"
    );

    // Done-when 2: on average more cracks than the homogeneous specimen, several specimens with
    // more than one crack at once.
    let mean = het_mean(&|r| r.crack_count().unwrap() as f64);
    let several = het.iter().filter(|r| r.crack_count().unwrap() > 1).count();
    println!(
        "heterogeneous: mean crack count {mean:.2} against {}; {several} of 10 with more than one crack",
        hom.crack_count().unwrap()
    );
    assert!(mean > hom.crack_count().unwrap() as f64);
    assert!(several >= 2);
    // And they are more prone to failure: more crushing, and through cracks where the
    // homogeneous specimen has none.
    let crushed = het_mean(&|r| r.metrics.real("crushed_volume_m3").unwrap());
    assert!(crushed > hom.metrics.real("crushed_volume_m3").unwrap());
    assert!(!hom.failed());
    assert!(het.iter().filter(|r| r.failed()).count() > het.len() / 2);
}
