//! Figures as SVG: trajectories in rooms, prediction errors, posterior marginals and traces.

pub mod svg;

pub use svg::{Figure, Panel, PALETTE};
