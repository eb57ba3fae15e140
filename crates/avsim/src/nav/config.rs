//! How the navigation graph is sampled: grid spacing and the agent's body.

use crate::error::{Error, Result};

/// Parameters of [`NavGraph::build`](super::NavGraph::build). All lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavConfig {
    /// Distance between neighbouring grid nodes in metres (0.5 Replica, 1.0 Matterport3D).
    pub spacing_m: f32,
    /// Radius of the agent's body (a vertical capsule) in metres.
    pub agent_radius_m: f32,
    /// Height of the agent's body in metres; a floor needs this much free space above it.
    pub agent_height_m: f32,
    /// Largest floor height change between neighbouring nodes, in metres (a step).
    /// Obstacles lower than this under the body are stepped over.
    pub max_step_m: f32,
    /// Keep every connected component with at least this many nodes as well as the largest;
    /// `None` keeps the largest only (ties: the one with the lowest node).
    pub min_component_nodes: Option<usize>,
}

impl Default for NavConfig {
    fn default() -> Self {
        NavConfig {
            spacing_m: 0.5,
            agent_radius_m: 0.2,
            agent_height_m: 1.5,
            max_step_m: 0.2,
            min_component_nodes: None,
        }
    }
}

impl NavConfig {
    /// The default body with the given spacing.
    pub fn with_spacing(spacing_m: f32) -> Self {
        NavConfig { spacing_m, ..NavConfig::default() }
    }

    /// Checks that every length is finite and positive, and that the body is taller than wide.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "must be a finite, positive number of metres"))
            }
        };
        positive("spacing", self.spacing_m)?;
        positive("agent_radius", self.agent_radius_m)?;
        positive("agent_height", self.agent_height_m)?;
        positive("max_step", self.max_step_m)?;
        if self.spacing_m < 0.05 {
            return Err(Error::invalid("spacing", self.spacing_m, "must be at least 0.05 m"));
        }
        if self.agent_height_m < 2.0 * self.agent_radius_m + self.max_step_m {
            return Err(Error::invalid(
                "agent_height",
                self.agent_height_m,
                format!("must be at least 2·agent_radius + max_step = {}", 2.0 * self.agent_radius_m + self.max_step_m),
            ));
        }
        Ok(())
    }
}
