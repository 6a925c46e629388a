//! A detection as the filter and data association receive it, the sensor that produced
//! it, and why a detection may go unused. The filter re-exports these types
//! ([`crate::filter`]); association and map management are written against them, so none
//! of them depends on the filter.

use crate::config::ObservationNoiseStd;
use crate::observation_model::SensorMount;

/// One range/bearing detection in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Measured range (m), ≥ 0.
    pub range_m: f64,
    /// Measured bearing in the sensor frame (rad), in [−π, π].
    pub bearing_rad: f64,
    /// Landmark ID when the sensor supplies one.
    pub id: Option<u32>,
}

/// How the sensor that produced a scan is mounted and how noisy it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSetup {
    /// Sensor pose on the robot.
    pub mount: SensorMount,
    /// σ of range and bearing.
    pub noise: ObservationNoiseStd,
}

/// Why an observation was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RejectReason {
    /// NaN or ∞ in range or bearing, or in the landmark a first sighting would place (a
    /// finite but enormous range or mount offset).
    NonFinite,
    /// Range below zero.
    NegativeRange,
    /// Bearing outside [−π, π].
    BearingOutOfRange,
    /// Known-ID association and the detection has no ID.
    MissingId,
    /// The same ID twice in one scan: neither can be trusted over the other.
    DuplicateId,
    /// Within the gate of a landmark another detection already claimed.
    Ambiguous,
    /// The predicted landmark sits on the sensor; the observation is undefined.
    DegenerateGeometry,
    /// Neither row of the pairing passes the linearity test (`linearity_threshold`): the
    /// landmark is so close to the sensor, relative to the uncertainty of their relative
    /// position, that the first-order observation model does not hold.
    NonlinearGeometry,
    /// The pairing failed the innovation gate `d² ≤ χ²₂(innovation_gate_probability)`.
    InnovationGate,
    /// No landmark within the association gate, but one within the new-landmark gate:
    /// too ambiguous to create a landmark (Bailey's GATE_REJECT < d² < GATE_AUGMENT).
    BetweenGates,
    /// JCBB: individually compatible with some landmark, but not part of the largest
    /// jointly compatible hypothesis.
    NotJointlyCompatible,
    /// A loop-closure pairing (large innovation covariance) with fewer than
    /// `loop_closure_min_support` such pairings in its scan.
    UnsupportedLoopClosure,
    /// The map is held fixed (localization only) and the detection matched none of its
    /// landmarks: it would have created one.
    NotInFixedMap,
}

impl RejectReason {
    /// Short snake_case name, for counters and log lines.
    pub fn as_str(&self) -> &'static str {
        match self {
            RejectReason::NonFinite => "non_finite",
            RejectReason::NegativeRange => "negative_range",
            RejectReason::BearingOutOfRange => "bearing_out_of_range",
            RejectReason::MissingId => "missing_id",
            RejectReason::DuplicateId => "duplicate_id",
            RejectReason::Ambiguous => "ambiguous",
            RejectReason::DegenerateGeometry => "degenerate_geometry",
            RejectReason::NonlinearGeometry => "nonlinear_geometry",
            RejectReason::InnovationGate => "innovation_gate",
            RejectReason::BetweenGates => "between_gates",
            RejectReason::NotJointlyCompatible => "not_jointly_compatible",
            RejectReason::UnsupportedLoopClosure => "unsupported_loop_closure",
            RejectReason::NotInFixedMap => "not_in_fixed_map",
        }
    }
}

/// Checks one range/bearing detection: finite values, a range ≥ 0, a bearing in [−π, π].
pub(crate) fn validate_observation(o: &Observation) -> Option<RejectReason> {
    if !(o.range_m.is_finite() && o.bearing_rad.is_finite()) {
        return Some(RejectReason::NonFinite);
    }
    if o.range_m < 0.0 {
        return Some(RejectReason::NegativeRange);
    }
    if o.bearing_rad.abs() > std::f64::consts::PI {
        return Some(RejectReason::BearingOutOfRange);
    }
    None
}
