//! Data association: deciding which mapped landmark, if any, a detection comes from.
//!
//! * [`nearest_neighbour`] — greedy global nearest neighbour on `d²`;
//! * [`jcbb`] — Joint Compatibility Branch and Bound (Neira & Tardós 2001);
//! * [`gating`] — χ² gates (association, "create new", innovation, joint) and the
//!   per-landmark predicted measurement;
//! * [`spatial_index`] — a grid on the landmark means with a provably conservative query
//!   radius, so a detection is only tested against the landmarks that could pass its gate;
//! * [`workload`] — the synthetic map and scan the association benchmark times.
//!
//! The filter's scan update calls into this module (see [`AssociationStats`] for what it
//! counts): with known IDs every pairing passes the innovation gate or is rejected; with
//! unknown IDs the candidates come from the index, then nearest neighbour or JCBB picks
//! the pairings and the two gates decide what the rest become.

pub mod gating;
pub mod jcbb;
mod nearest_neighbour;
mod scan;
pub mod spatial_index;
#[cfg(test)]
mod tests;
pub mod workload;

pub use nearest_neighbour::{nearest_neighbour, Candidate, Decision};
pub(crate) use scan::UnknownDecision;
pub use scan::{AssociationDecision, AssociationStats, ScanAssociationState};

use crate::config::FilterConfig;

/// Default `jcbb_max_nodes`: at a few hundred nanoseconds per node this caps one scan's
/// search at a few milliseconds.
pub fn default_jcbb_max_nodes() -> u64 {
    10_000
}

/// Side of a spatial-index cell (m). Any value is correct (the query radius is
/// conservative); this one is of the order of a sensor's gate radius.
pub const SPATIAL_INDEX_CELL_M: f64 = 4.0;

/// Default `loop_closure_min_support`: 1, any single pairing may close a loop.
pub fn default_loop_closure_min_support() -> u32 {
    1
}

/// Default `loop_closure_innovation_ratio`: 4.
pub fn default_loop_closure_innovation_ratio() -> f64 {
    4.0
}

/// Validates the association and map-management keys, naming the offending one.
pub fn validate_config(c: &FilterConfig) -> Result<(), String> {
    if c.loop_closure_min_support == 0 {
        return Err(
            "filter.loop_closure_min_support must be ≥ 1 (1 = a single pairing may close a \
             loop), got 0"
                .into(),
        );
    }
    if !(c.loop_closure_innovation_ratio.is_finite() && c.loop_closure_innovation_ratio >= 1.0) {
        return Err(format!(
            "filter.loop_closure_innovation_ratio must be finite and ≥ 1 (√(det S / det R) \
             is never below 1), got {}",
            c.loop_closure_innovation_ratio
        ));
    }
    if c.loop_closure_min_support > 1 && c.association == crate::config::AssociationMode::Known {
        return Err(format!(
            "filter.loop_closure_min_support = {} needs unknown-ID association \
             (nearest_neighbour or jcbb); with known IDs it would be ignored",
            c.loop_closure_min_support
        ));
    }
    if let Some(p) = c.innovation_gate_probability {
        if !(p > 0.0 && p < 1.0) {
            return Err(format!(
                "filter.innovation_gate_probability must be a probability in (0, 1), got {p}"
            ));
        }
    }
    if let Some(g) = c.new_landmark_threshold {
        if !(g.is_finite() && g >= c.mahalanobis_threshold) {
            return Err(format!(
                "filter.new_landmark_threshold must be finite and ≥ mahalanobis_threshold = {} \
                 (the \"create new\" gate lies outside the association gate), got {g}",
                c.mahalanobis_threshold
            ));
        }
    }
    if c.jcbb_max_nodes == 0 {
        return Err("filter.jcbb_max_nodes must be ≥ 1, got 0".into());
    }
    if c.confirm_count == 0 {
        return Err(
            "filter.confirm_count must be ≥ 1 (1 = a landmark is confirmed at its first \
             sighting), got 0"
                .into(),
        );
    }
    if let Some(w) = c.confirm_window_scans {
        if w < c.confirm_count {
            return Err(format!(
                "filter.confirm_window_scans must be ≥ confirm_count = {} (a landmark cannot \
                 be seen more often than there are scans), got {w}",
                c.confirm_count
            ));
        }
    }
    Ok(())
}
