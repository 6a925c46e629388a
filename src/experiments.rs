//! The handout's Questions 1-3.

/// Default Monte Carlo runs per configuration.
pub const DEFAULT_RUNS: u64 = 30;
