//! `sphmc bench`: the paper's disc (10,112 particles, 15 m/s onto the floor) for a number of
//! steps, reporting particle-steps per second and where the time goes.

use serde::Serialize;
use sphmc_solver::material::cscm::{Cscm, CscmInput};
use sphmc_solver::material::{Elastic, Material, StrainIncrement};
use sphmc_solver::tensor::{Spin, Sym3};
use sphmc_solver::{Floor, Geometry, Simulation, SolverSettings, Vec3};
use std::time::Instant;

/// `sphmc bench`: benchmark the solver on the paper's disc (10,112 particles, 15 m/s onto
/// the floor).
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// Timed steps (after 20 warm-up steps).
    #[arg(long, default_value_t = 500)]
    pub steps: u64,
    /// Threads (the headline figure is one core).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    #[arg(long, value_enum, default_value_t = BenchMaterial::Elastic)]
    pub material: BenchMaterial,
    /// Switch the kernel-gradient correction on.
    #[arg(long)]
    pub kernel_correction: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Most timed steps (about ten minutes of one core on the paper's disc).
const MAX_STEPS: u64 = 100_000;

/// Run `sphmc bench`.
pub fn command(a: &BenchArgs) -> Result<(), String> {
    if a.steps == 0 || a.steps > MAX_STEPS {
        return Err(format!(
            "--steps: must be between 1 and {MAX_STEPS}, got {}",
            a.steps
        ));
    }
    // More threads than CPUs only time the scheduler; the cap is the machine's own.
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    if a.threads == 0 || a.threads > cpus {
        return Err(format!(
            "--threads: must be between 1 and the {cpus} CPUs this process may use, got {}",
            a.threads
        ));
    }
    let settings = SolverSettings {
        kernel_correction: a.kernel_correction,
        ..Default::default()
    };
    let r = run(a.material, a.steps, a.threads, &settings)?;
    if a.json {
        println!("{}", serde_json::to_string(&r).expect("serialises"));
    } else {
        print!("{}", r.to_text());
    }
    Ok(())
}

/// Which material the disc is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchMaterial {
    Elastic,
    Cscm,
}

#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub material: &'static str,
    pub particles: usize,
    pub steps: u64,
    pub threads: usize,
    pub particle_steps_per_second: f64,
    pub seconds: f64,
    pub mean_neighbours: f64,
    /// Share of the step time per part.
    pub neighbour_search_fraction: f64,
    pub velocity_gradient_fraction: f64,
    pub material_fraction: f64,
    pub forces_fraction: f64,
    pub integration_fraction: f64,
    /// Cost of one material update of a particle in an elastic state and in a plastic
    /// (yielding, damaging) state, ns (single-threaded micro-benchmark); no plastic state for
    /// the elastic material.
    pub material_update_elastic_ns: f64,
    pub material_update_plastic_ns: Option<f64>,
    pub kernel_correction: bool,
}

/// The elastic moduli of the paper's Table 1 (K = 14.15 GPa, G = 12.92 GPa, ρ = 2400 kg/m³).
pub fn paper_elastic() -> Elastic {
    Elastic::from_bulk_shear(2400.0, 14.15e9, 12.92e9)
}

fn disc<M: Material>(material: M, settings: &SolverSettings) -> Simulation<M> {
    let dx = 2.5e-3;
    let x = Geometry::paper_disc(dx)
        .lattice(dx)
        .expect("the paper's disc");
    let m = vec![material.density() * dx * dx * dx; x.len()];
    let mut sim = Simulation::new(
        material,
        x,
        m,
        dx,
        settings.clone(),
        Some(Floor::default()),
        Vec3::new(0.0, 0.0, -9.81),
    )
    .expect("a valid set-up");
    sim.place_on_floor(0.0);
    sim.set_velocity(|_| Vec3::new(0.0, 0.0, -15.0));
    sim
}

fn time_steps<M: Material>(
    mut sim: Simulation<M>,
    warmup: u64,
    steps: u64,
) -> Result<(f64, Simulation<M>), String> {
    for _ in 0..warmup {
        sim.step().map_err(|e| e.to_string())?;
    }
    sim.timing = Default::default();
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
    }
    Ok((t.elapsed().as_secs_f64(), sim))
}

/// Nanoseconds per `update` of one material point, for increments that stay elastic and for
/// increments that keep the point yielding.
pub fn material_update_cost<M: Material>(m: &M) -> (f64, f64) {
    let n = 200_000;
    let inc = |deps: Sym3| StrainIncrement {
        sigma_rotated: Sym3::ZERO,
        deps,
        spin: Spin {
            xy: 1e-6,
            yz: 0.0,
            xz: -2e-6,
        },
        dt: 2e-7,
        rho: m.density(),
    };
    // Elastic: tiny alternating strains around the virgin state.
    let mut s = m.initial_state();
    let small = [
        inc(Sym3::diag(-1e-7, 2e-8, 2e-8)),
        inc(Sym3::diag(1e-7, -2e-8, -2e-8)),
    ];
    let t = Instant::now();
    let mut sink = 0.0;
    for k in 0..n {
        sink += m.update(&mut s, &small[k & 1]).xx();
    }
    let elastic = t.elapsed().as_secs_f64() / n as f64 * 1e9;
    // Plastic: drive a point well past yield in compression with shear, then time further
    // yielding increments from copies of that state.
    let mut s = m.initial_state();
    let load = inc(Sym3::new(-2e-5, 5e-6, 5e-6, 4e-6, 0.0, 0.0));
    for _ in 0..400 {
        m.update(&mut s, &load);
    }
    let base = s;
    let t = Instant::now();
    for k in 0..n {
        if k % 64 == 0 {
            s = base;
        }
        sink += m.update(&mut s, &load).xx();
    }
    let plastic = t.elapsed().as_secs_f64() / n as f64 * 1e9;
    std::hint::black_box(sink);
    (elastic, plastic)
}

/// Run the benchmark on `threads` threads (a dedicated rayon pool).
pub fn run(
    material: BenchMaterial,
    steps: u64,
    threads: usize,
    settings: &SolverSettings,
) -> Result<BenchReport, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let warmup = 20.min(steps);
    pool.install(|| match material {
        BenchMaterial::Elastic => {
            let m = paper_elastic();
            let (secs, sim) = time_steps(disc(m, settings), warmup, steps)?;
            let (e, _) = material_update_cost(&m);
            Ok(report("elastic", secs, steps, threads, &sim, e, None))
        }
        BenchMaterial::Cscm => {
            let m: Cscm = CscmInput::paper()
                .resolve(2.5e-3)
                .map_err(|e| e.to_string())?;
            let (e, p) = material_update_cost(&m);
            let (secs, sim) = time_steps(disc(m, settings), warmup, steps)?;
            Ok(report("cscm", secs, steps, threads, &sim, e, Some(p)))
        }
    })
}

fn report<M: Material>(
    name: &'static str,
    secs: f64,
    steps: u64,
    threads: usize,
    sim: &Simulation<M>,
    e_ns: f64,
    p_ns: Option<f64>,
) -> BenchReport {
    let t = sim.timing;
    let total = t.total().as_secs_f64().max(1e-12);
    BenchReport {
        material: name,
        particles: sim.len(),
        steps,
        threads,
        particle_steps_per_second: sim.len() as f64 * steps as f64 / secs,
        seconds: secs,
        mean_neighbours: sim.mean_neighbours(),
        neighbour_search_fraction: t.neighbour_search.as_secs_f64() / total,
        velocity_gradient_fraction: t.velocity_gradient.as_secs_f64() / total,
        material_fraction: t.material.as_secs_f64() / total,
        forces_fraction: t.forces.as_secs_f64() / total,
        integration_fraction: t.integration.as_secs_f64() / total,
        material_update_elastic_ns: e_ns,
        material_update_plastic_ns: p_ns,
        kernel_correction: sim.settings.kernel_correction,
    }
}

impl BenchReport {
    pub fn to_text(&self) -> String {
        format!(
            "paper disc, {} particles, {} material, {} steps on {} thread(s){}\n\
             {:.3e} particle-steps/s ({:.2} s; mean neighbours {:.1})\n\
             time: neighbour search {:.1} %, velocity gradient {:.1} %, material {:.1} %, forces {:.1} %, integration {:.1} %\n\
                          one material update: {:.0} ns elastic, {} plastic\n",
            self.particles,
            self.material,
            self.steps,
            self.threads,
            if self.kernel_correction {
                ", kernel correction on"
            } else {
                ""
            },
            self.particle_steps_per_second,
            self.seconds,
            self.mean_neighbours,
            100.0 * self.neighbour_search_fraction,
            100.0 * self.velocity_gradient_fraction,
            100.0 * self.material_fraction,
            100.0 * self.forces_fraction,
            100.0 * self.integration_fraction,
            self.material_update_elastic_ns,
            self.material_update_plastic_ns
                .map_or("—".to_string(), |p| format!("{p:.0} ns")),
        )
    }
}
