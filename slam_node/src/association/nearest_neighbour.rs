//! Global nearest neighbour on precomputed squared Mahalanobis distances
//! `d² = νᵀ S⁻¹ ν`: it knows nothing about the state layout.

/// A candidate pairing of detection `obs` with landmark `landmark` at distance `d2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Index of the detection in the scan.
    pub obs: usize,
    /// Index of the landmark in the map.
    pub landmark: usize,
    /// Squared Mahalanobis distance.
    pub d2: f64,
}

/// What association decided for one detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// Matched to this map landmark.
    Match(usize),
    /// No landmark within the gate: a new landmark.
    New,
    /// Inside the gate of a landmark already taken by a closer detection: fusing it would
    /// count a landmark twice and creating one would duplicate it, so it is dropped.
    Ambiguous,
}

/// Global nearest neighbour, greedy on `d²`: the closest pairs are taken first, each
/// landmark and each detection at most once, and only pairs with `d² < threshold`.
pub fn nearest_neighbour(candidates: &[Candidate], n_obs: usize, threshold: f64) -> Vec<Decision> {
    let mut gated: Vec<Candidate> = candidates
        .iter()
        .copied()
        .filter(|c| c.d2 < threshold)
        .collect();
    // Ties resolve by index so the result does not depend on candidate order.
    gated.sort_by(|a, b| {
        a.d2.total_cmp(&b.d2)
            .then(a.obs.cmp(&b.obs))
            .then(a.landmark.cmp(&b.landmark))
    });
    let mut decision = vec![Decision::New; n_obs];
    let mut obs_done = vec![false; n_obs];
    let mut taken = std::collections::HashSet::new();
    for c in &gated {
        if obs_done[c.obs] || taken.contains(&c.landmark) {
            continue;
        }
        decision[c.obs] = Decision::Match(c.landmark);
        obs_done[c.obs] = true;
        taken.insert(c.landmark);
    }
    for c in &gated {
        if !obs_done[c.obs] {
            decision[c.obs] = Decision::Ambiguous;
        }
    }
    decision
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(obs: usize, landmark: usize, d2: f64) -> Candidate {
        Candidate { obs, landmark, d2 }
    }

    #[test]
    fn closest_pairs_win_and_far_ones_are_new() {
        let d = nearest_neighbour(
            &[c(0, 0, 1.0), c(0, 1, 4.0), c(1, 1, 2.0), c(2, 0, 20.0)],
            3,
            9.0,
        );
        assert_eq!(
            d,
            vec![Decision::Match(0), Decision::Match(1), Decision::New]
        );
    }

    #[test]
    fn one_detection_per_landmark() {
        let d = nearest_neighbour(&[c(0, 0, 1.0), c(1, 0, 2.0)], 2, 9.0);
        assert_eq!(d, vec![Decision::Match(0), Decision::Ambiguous]);
    }

    #[test]
    fn order_of_candidates_does_not_matter() {
        let a = [c(0, 0, 3.0), c(1, 0, 3.0), c(1, 1, 5.0)];
        let mut b = a;
        b.reverse();
        assert_eq!(nearest_neighbour(&a, 2, 9.0), nearest_neighbour(&b, 2, 9.0));
    }
}
