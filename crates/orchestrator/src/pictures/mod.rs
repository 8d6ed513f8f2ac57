//! Everything drawn or written for people and viewers: face maps (the plotting base and its
//! font), damage and mass pictures, statistical plots, the Markdown report, VTK snapshots.

pub mod canvas;
pub mod crack_overlay;
pub mod damage;
pub mod face_map;
pub mod mass;
pub mod plots;
pub mod report;
pub mod vtk;
