//! `sphmc check`: print the resolved set-up of an ensemble file and what a specimen costs.

use crate::ensemble::config::{Ensemble, MaterialModel};
use crate::ensemble::material::UseMaterial;
use crate::ensemble::specimen::{SpecimenId, lattice_and_masses, simulation};
use sphmc_solver::Vec3;
use sphmc_solver::material::Material;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// `sphmc check FILE`: print the resolved set-up of an ensemble file (particles, material
/// parameters, time step, steps, cost).
#[derive(clap::Args, Debug, Clone)]
pub struct CheckArgs {
    /// The ensemble file (TOML).
    pub file: PathBuf,
    /// Skip the short calibration run that measures the cost per step here.
    #[arg(long)]
    pub no_calibrate: bool,
}

/// Run `sphmc check`.
pub fn command(args: &CheckArgs) -> Result<(), String> {
    let ens = Ensemble::load(&args.file).map_err(|e| e.to_string())?;
    print!("{}", run(&ens, !args.no_calibrate)?);
    Ok(())
}

/// Steps of the calibration run that measures the cost of a step of this very specimen.
const CALIBRATION_STEPS: u64 = 20;

/// The resolved set-up as text. With `calibrate`, run a few steps of the homogeneous specimen
/// on one thread to estimate the cost from this machine's actual speed.
pub fn run(ens: &Ensemble, calibrate: bool) -> Result<String, String> {
    let mut s = String::new();
    let dx = ens.geometry.dx;
    let (x, m) = lattice_and_masses(ens, SpecimenId::Homogeneous)?;
    let n = x.len();
    let mass: f64 = m.iter().sum();
    let e = &ens.ensemble;
    writeln!(
        s,
        "ensemble          {} (ensemble seed {}, specimens {}..={}, physics sha256 {})",
        e.name,
        e.seed,
        e.first_seed,
        e.first_seed + e.specimens - 1,
        &ens.physics_hash()[..16]
    )
    .unwrap();
    writeln!(s, "geometry          {:?}", ens.geometry()).unwrap();
    writeln!(
        s,
        "particles         {n} (dx = {dx} m, h0 = {} m, total mass {mass:.6} kg)",
        ens.solver.h_factor * dx
    )
    .unwrap();
    writeln!(s, "heterogeneity     {:?}", ens.heterogeneity).unwrap();
    writeln!(
        s,
        "impact            {} m/s downwards, gap {} m, gravity {} m/s2",
        ens.impact.speed, ens.impact.gap, ens.impact.gravity
    )
    .unwrap();
    writeln!(s, "floor             {:?}", ens.floor).unwrap();
    writeln!(s, "solver            {:?}", ens.solver).unwrap();
    writeln!(s, "metrics           {:?}", ens.metrics).unwrap();
    let material = ens.resolve_material().map_err(|e| e.0)?;
    s.push_str(&material.describe());
    let (c0, rho0) = (material.wave_speed(), material.density());
    let h0 = ens.solver.h_factor * dx;
    let dt0 = ens.solver.cfl * h0 / (c0 + ens.impact.speed);
    let steps = (ens.run.end_time / dt0).ceil();
    writeln!(s, "time step         {dt0:.4e} s at the start (CFL {} · h0 / (c {c0:.1} m/s + v)); rho0 {rho0} kg/m3", ens.solver.cfl).unwrap();
    writeln!(
        s,
        "steps             about {steps:.0} to the end time {} s ({:.3e} particle-steps)",
        ens.run.end_time,
        steps * n as f64
    )
    .unwrap();
    writeln!(
        s,
        "samples           every {} s: {:.0} per specimen",
        ens.run.output_interval,
        (ens.run.end_time / ens.run.output_interval).floor() + 1.0
    )
    .unwrap();
    if calibrate {
        let rate = calibration_rate(ens, &material, x, m)?;
        let secs = steps * n as f64 / rate;
        writeln!(
            s,
            "cost              {rate:.3e} particle-steps/s on one thread here ({CALIBRATION_STEPS} steps): about {secs:.0} s per specimen, {:.1} h for the {} specimens + baseline on one core",
            secs * (e.specimens + 1) as f64 / 3600.0,
            e.specimens
        )
        .unwrap();
    }
    Ok(s)
}

fn calibration_rate(
    ens: &Ensemble,
    material: &MaterialModel,
    x: Vec<Vec3>,
    m: Vec<f64>,
) -> Result<f64, String> {
    /// Particle-steps per second of [`CALIBRATION_STEPS`] steps after the first.
    struct Calibrate<'a> {
        ens: &'a Ensemble,
        x: Vec<Vec3>,
        m: Vec<f64>,
    }
    impl UseMaterial for Calibrate<'_> {
        type Output = Result<f64, String>;
        fn with<M: Material>(self, material: M) -> Result<f64, String> {
            let mut sim = simulation(self.ens, material, self.x, self.m)?;
            sim.step().map_err(|e| e.to_string())?; // set-up and first neighbour search
            let t = Instant::now();
            for _ in 0..CALIBRATION_STEPS {
                sim.step().map_err(|e| e.to_string())?;
            }
            Ok(sim.len() as f64 * CALIBRATION_STEPS as f64 / t.elapsed().as_secs_f64())
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| material.clone().apply(Calibrate { ens, x, m }))
}
