//! sphmc-solver: a 3-D updated-Lagrangian SPH solver for solids.
//!
//! Kernel in spatial coordinates (an "Eulerian" kernel), density by the continuity equation,
//! variable smoothing length, Jaumann stress rate, symmetric momentum equation with Monaghan
//! artificial viscosity and Gray–Monaghan artificial stress, leapfrog time integration, a rigid
//! floor, and materials behind one trait (elastic; the CSCM concrete model).
//!
//! One concept per module: [`kernel`], [`neighbours`], [`equations`] (the SPH equations as
//! pure functions), [`loops`] (the parallel neighbour loops), [`integrator`], [`wall`] (the
//! floor), [`platen`] (moving rigid platens), [`splitting`] (what a platen test measures), [`material`], [`geometry`], [`heterogeneity`],
//! [`guard`].

pub mod crack_topology;
pub mod equations;
pub mod exact_array;
pub mod geometry;
pub mod guard;
pub mod heterogeneity;
pub mod integrator;
pub mod kernel;
pub mod lanes;
pub mod loops;
mod loops_avx;
pub mod material;
pub mod metrics;
pub mod neighbours;
pub mod particles;
pub mod platen;
pub mod records;
pub mod run;
pub mod settings;
pub mod simulation;
pub mod splitting;
pub mod tensor;
mod tensor_avx;
pub mod wall;

pub use geometry::Geometry;
pub use guard::SimError;
pub use settings::{Floor, SolverSettings};
pub use simulation::{Energies, SetupError, Simulation};
pub use tensor::{Mat3, Sym3, Vec3};
