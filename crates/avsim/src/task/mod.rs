//! The AudioGoal task: episodes, splits, the environment, metrics.
