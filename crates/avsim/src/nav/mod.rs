//! The navigation grid graph: nodes on walkable floor, geodesic distances, oracle actions.
//!
//! Nodes sit on an x/z lattice aligned with the world axes, at integer multiples of the spacing
//! (`x = i·spacing_m`, `z = j·spacing_m`), on floor where the agent's body fits. Edges join
//! 4-neighbours where the body can walk from one node to the other (`docs/ARCHITECTURE.md`, "The task").

mod build;
pub mod config;
pub mod graph;
pub mod heading;
pub mod oracle;

pub use config::NavConfig;
pub use graph::{NavGraph, NO_NEIGHBOR};
pub use heading::{Action, Heading};
pub use oracle::OracleTable;
