//! Episode metrics with SoundSpaces' definitions (`docs/ARCHITECTURE.md`, "The task").

/// What an episode achieved, reported when it ends.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeMetrics {
    /// STOP was called on the goal node.
    pub success: bool,
    /// Success weighted by path length: `S · l / max(p, l)`.
    pub spl: f32,
    /// Success weighted by number of actions: `S · a* / max(a*, a)`.
    pub sna: f32,
    /// Geodesic distance from the final node to the goal, metres.
    pub distance_to_goal: f32,
    /// Actions taken, including turns, collisions and the STOP (`a`).
    pub num_actions: u32,
    /// Forward actions that did not move the agent.
    pub collisions: u32,
    /// Sum of rewards.
    pub episode_return: f32,
    /// Steps taken (equal to `num_actions`: every step is one action).
    pub episode_length: u32,
}

/// SPL = S · l / max(p, l): `shortest_m` the geodesic start–goal distance, `walked_m` the path walked.
pub fn spl(success: bool, shortest_m: f32, walked_m: f32) -> f32 {
    if !success {
        return 0.0;
    }
    let denominator = walked_m.max(shortest_m);
    if denominator <= 0.0 {
        1.0
    } else {
        shortest_m / denominator
    }
}

/// SNA = S · a* / max(a*, a): `oracle_actions` the oracle's count including turns and STOP,
/// `actions` those taken including collisions, turns and STOP.
pub fn sna(success: bool, oracle_actions: u32, actions: u32) -> f32 {
    if !success {
        return 0.0;
    }
    let denominator = oracle_actions.max(actions);
    if denominator == 0 {
        1.0
    } else {
        oracle_actions as f32 / denominator as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spl_and_sna_follow_their_formulas() {
        assert_eq!(spl(false, 5.0, 5.0), 0.0);
        assert_eq!(spl(true, 5.0, 5.0), 1.0);
        assert!((spl(true, 5.0, 10.0) - 0.5).abs() < 1e-6);
        assert_eq!(spl(true, 5.0, 4.0), 1.0, "walking less than the shortest path cannot beat 1");
        assert_eq!(sna(false, 10, 10), 0.0);
        assert!((sna(true, 10, 40) - 0.25).abs() < 1e-6);
        assert_eq!(sna(true, 10, 10), 1.0);
    }
}
