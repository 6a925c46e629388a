//! Data association: deciding which mapped landmark, if any, a detection comes from.
//!
//! One entry point, `Associator::associate` (called by the filter's update, and exposed
//! as [`crate::EkfSlam::associate_only`]): given the filter's state, read only, a scan and
//! the sensor, it returns one [`AssociationDecision`] per detection — fuse it into
//! landmark `id`, make it a new landmark, or reject it with a [`RejectReason`] — and
//! changes nothing but its own gates, index and counters. The filter applies the
//! decisions.
//!
//! * known IDs (`known.rs`): the ID names the landmark; a detection without one, or with an
//!   ID seen twice in the scan, is rejected; with an innovation gate configured, a pairing
//!   with `d² > χ²₂(p_g)` is rejected, never fused;
//! * unknown IDs (`unknown.rs`): candidates from the [`spatial_index`], `d²` against each,
//!   then [`nearest_neighbour()`] or [`jcbb`] picks the pairings, the loop-closure rule may
//!   drop some, and the [`gating`] gates decide what the rest become;
//! * [`gating`] — χ² gates (association, "create new", innovation, joint) and the
//!   per-landmark predicted measurement;
//! * [`spatial_index`] — a grid on the landmark means with a provably conservative query
//!   radius, so a detection is only tested against the landmarks that could pass its gate.
//!
//! [`AssociationStats`] says what was counted.

pub mod gating;
pub mod jcbb;
mod known;
mod nearest_neighbour;
pub mod spatial_index;
#[cfg(test)]
mod tests;
mod unknown;
mod view;

pub(crate) use known::{identify, DuplicateScope};
pub use nearest_neighbour::{nearest_neighbour, Candidate, Decision};
pub(crate) use view::MapView;

use serde::{Deserialize, Serialize};

use crate::config::{AssociationMode, FilterConfig};
use crate::measurement::{validate_observation, Observation, RejectReason, SensorSetup};
use gating::Gates;
use jcbb::JcbbOptions;
use spatial_index::SpatialIndex;

/// Side of a spatial-index cell (m). Any value is correct (the query radius is
/// conservative); this one is of the order of a sensor's gate radius.
pub const SPATIAL_INDEX_CELL_M: f64 = 4.0;

/// Cumulative association counters of a filter (see [`crate::EkfSlam::association_stats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AssociationStats {
    /// Scans associated.
    pub scans: u64,
    /// Landmark predictions (`h`, `H`, `S⁻¹`) computed.
    pub landmark_predictions: u64,
    /// Detection–landmark `d²` evaluated (the index's survivors).
    pub mahalanobis_tests: u64,
    /// Pairings rejected by the innovation gate (known IDs), or detections kept from
    /// pairing only by it (unknown IDs).
    pub innovation_gate_rejections: u64,
    /// Detections between the association and the new-landmark gate.
    pub between_gates_rejections: u64,
    /// Nearest neighbour: detections whose landmark went to a closer one.
    pub ambiguous_rejections: u64,
    /// JCBB: detections with compatible landmarks left out of the joint hypothesis.
    pub jcbb_unpaired_rejections: u64,
    /// Loop-closure pairings dropped for want of `loop_closure_min_support`.
    pub loop_closure_unsupported_rejections: u64,
    /// JCBB interpretation-tree nodes visited.
    pub jcbb_nodes: u64,
    /// JCBB joint compatibility tests.
    pub jcbb_joint_tests: u64,
    /// Scans where the JCBB node bound stopped the search (best found used).
    pub jcbb_truncated_scans: u64,
    /// Most JCBB nodes in one scan.
    pub jcbb_max_nodes_per_scan: u64,
}

/// What association decided for one detection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AssociationDecision {
    /// Fuse it into this landmark.
    Existing {
        /// Map ID.
        landmark_id: u32,
    },
    /// Make it a new landmark (known IDs: under its own ID; unknown IDs: the filter
    /// numbers it).
    New,
    /// Use it for nothing.
    Rejected {
        /// Why.
        reason: RejectReason,
    },
}

/// The data association of one filter: the resolved gates, the spatial index, the
/// counters, and the settings of the configured mode.
#[derive(Debug, Clone)]
pub struct Associator {
    mode: AssociationMode,
    index: SpatialIndex,
    gates: Gates,
    stats: AssociationStats,
    jcbb: JcbbOptions,
    /// Candidates from the spatial index (default) or from the whole map.
    use_index: bool,
    loop_closure_min_support: u32,
    loop_closure_innovation_ratio: f64,
    /// `k` of the range noise `σ_r² + (k·r)²` (see [`gating::RangeBearingNoise`]).
    range_noise_fraction: f64,
}

impl Associator {
    /// Association for a validated configuration.
    pub fn new(config: &FilterConfig) -> Self {
        Self {
            mode: config.association,
            index: SpatialIndex::new(SPATIAL_INDEX_CELL_M),
            gates: Gates::from_config(config),
            stats: AssociationStats::default(),
            jcbb: JcbbOptions {
                max_nodes: config.jcbb_max_nodes,
                prune: true,
            },
            use_index: true,
            loop_closure_min_support: config.loop_closure_min_support,
            loop_closure_innovation_ratio: config.loop_closure_innovation_ratio,
            range_noise_fraction: config.range_noise_fraction,
        }
    }

    /// Cumulative counters.
    pub fn stats(&self) -> &AssociationStats {
        &self.stats
    }

    /// Takes the gates of `config` (a run-time parameter change); the rest stays.
    pub fn retune(&mut self, config: &FilterConfig) {
        self.gates = Gates::from_config(config);
    }

    /// The gates in force.
    pub fn gates(&self) -> &Gates {
        &self.gates
    }

    /// The spatial index (synchronised at the start of each unknown-ID scan).
    pub fn spatial_index(&self) -> &SpatialIndex {
        &self.index
    }

    /// Candidates from the spatial index (`true`, the default) or from every landmark
    /// (`false`: the O(n)-per-detection reference). The decisions are the same either way
    /// (the index is conservative); only the cost differs.
    pub fn set_spatial_index(&mut self, enabled: bool) {
        self.use_index = enabled;
    }

    /// The map dropped landmark `id`.
    pub(crate) fn forget(&mut self, id: u32) {
        self.index.remove_id(id);
    }

    /// One scan: a decision per detection, in input order. A detection that fails
    /// [`validate_observation`] is rejected with its reason and takes no further part.
    pub(crate) fn associate(
        &mut self,
        map: &MapView<'_>,
        observations: &[Observation],
        sensor: &SensorSetup,
    ) -> Vec<AssociationDecision> {
        let invalid: Vec<Option<RejectReason>> =
            observations.iter().map(validate_observation).collect();
        match self.mode {
            AssociationMode::Known => self.associate_known(map, observations, &invalid, sensor),
            AssociationMode::NearestNeighbour | AssociationMode::Jcbb => {
                self.associate_unknown(map, observations, &invalid, sensor)
            }
        }
    }
}
