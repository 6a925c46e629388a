//! Range–bearing sensor: visibility gating, measurement noise and faults.
//!
//! Measurements are taken from the **true** pose:
//! ```text
//! r = √(Δx² + Δy²) + n_r + b_r,                       n_r ~ N(0, σ_r²)
//! β = wrap(atan2(Δy, Δx) − θ + n_β + b_β),            n_β ~ N(0, σ_β²)
//! ```
//! (sensor-frame bearing, wrapped to (−π, π]; `b_r`, `b_β` are the fault biases, 0 by
//! default), where `[x, y, θ]` is the sensor's pose: the robot's pose `⊕` the mount
//! (`SensorConfig::mount`), or the robot's pose itself for a sensor at the origin.
//! A landmark is visible when `min_range ≤ r_true ≤ max_range` and `|β_true| ≤ fov/2`.
//!
//! **Negative ranges.** A real sensor never reports a negative range, and clamping to 0
//! would pile probability mass on an impossible value. If `r_true + n_r + b_r < 0` the
//! range noise is *redrawn* (rejection sampling, i.e. the reported range follows the
//! Gaussian truncated at 0 — exactly the conditional distribution given a valid return);
//! after [`MAX_RANGE_REDRAWS`] failed draws (only possible with a large negative bias) the
//! detection is dropped. With the small range noise of all shipped scenarios and
//! landmarks never closer than several σ_r, this never triggers.
//!
//! **Faults** (all off by default), drawn from a separate RNG stream:
//! * missed detection: each visible landmark is reported with probability `p_d`;
//! * wrong ID: with probability `wrong_id_fraction` a supplied ID is replaced by the ID
//!   of another landmark chosen uniformly (the truth keeps the real landmark);
//! * clutter: `Poisson(clutter_mean_per_scan)` false detections per scan, uniform in range
//!   over `[min_range, max_range]` and in bearing over the FOV, without ID, truth `None`.
//!
//! The detections of a scan are finally shuffled (own RNG stream) so that nothing
//! downstream can depend on list order (e.g. "landmark i is detection i").

use crate::config::{FaultsConfig, IdMode, SensorConfig, SimError};
use crate::world::{range_bearing, TrueLandmark};
use rand::seq::SliceRandom;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Poisson, StandardNormal};
use serde::{Deserialize, Serialize};
use slam_math::{se2, wrap_angle};

/// Number of range-noise draws before a detection whose range stays negative is dropped.
pub const MAX_RANGE_REDRAWS: usize = 16;

/// One detection as the estimator sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Measured range, m (≥ 0).
    pub range_m: f64,
    /// Measured body-frame bearing, rad, in (−π, π].
    pub bearing_rad: f64,
    /// Reported landmark ID (`None` with `ids: withheld` and for clutter).
    pub id: Option<u32>,
}

/// One scan as the estimator sees it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// Time of the scan, s.
    pub time_s: f64,
    /// Detections in random order.
    pub detections: Vec<Detection>,
}

/// Evaluator-only truth of a scan.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScanTruth {
    /// For detection `i` of the scan, the true landmark ID, or `None` for clutter.
    pub landmark: Vec<Option<u32>>,
}

/// Visibility gate on the true range and bearing.
///
/// `min_range ≤ r ≤ max_range` and `|β| ≤ fov/2` (always true for a 360° sensor).
pub fn is_visible(cfg: &SensorConfig, true_range_m: f64, true_bearing_rad: f64) -> bool {
    true_range_m >= cfg.min_range_m
        && true_range_m <= cfg.max_range_m
        && true_bearing_rad.abs() <= 0.5 * cfg.fov_rad
}

/// The random sources one scan draws from (separate streams; see the module docs).
pub struct ScanRngs<'a, R: Rng + ?Sized> {
    /// Measurement noise.
    pub noise: &'a mut R,
    /// Missed detections, wrong IDs and clutter.
    pub faults: &'a mut R,
    /// Shuffling of the detection order.
    pub order: &'a mut R,
}

/// The simulated range–bearing sensor.
#[derive(Debug, Clone)]
pub struct Sensor {
    cfg: SensorConfig,
    faults: FaultsConfig,
    clutter: Option<Poisson<f64>>,
}

impl Sensor {
    /// Builds the sensor from validated configuration sections.
    pub fn new(cfg: &SensorConfig, faults: &FaultsConfig) -> Result<Self, SimError> {
        let clutter = if faults.clutter_mean_per_scan > 0.0 {
            Some(
                Poisson::new(faults.clutter_mean_per_scan).map_err(|e| SimError::Invalid {
                    key: "faults.clutter_mean_per_scan".into(),
                    reason: e.to_string(),
                })?,
            )
        } else {
            None
        };
        Ok(Self {
            cfg: cfg.clone(),
            faults: *faults,
            clutter,
        })
    }

    /// The sensor configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// Takes one scan at `time_s` from the true `pose`.
    ///
    /// Draw order (fixed, for reproducibility): landmarks in configuration order; for each
    /// visible landmark the noise stream gives the range noise (plus redraws) then the
    /// bearing noise — drawn whether or not the detection is later missed, so switching
    /// faults on does not change the noise of the other detections — and the fault stream
    /// gives the missed-detection and wrong-ID draws; then the clutter count and the
    /// clutter points; finally the order stream shuffles.
    pub fn scan<R: Rng + ?Sized>(
        &self,
        time_s: f64,
        pose: [f64; 3],
        landmarks: &[TrueLandmark],
        rngs: ScanRngs<'_, R>,
    ) -> (Scan, ScanTruth) {
        let ScanRngs {
            noise,
            faults,
            order,
        } = rngs;
        let f = &self.faults;
        let supplied = self.cfg.ids == IdMode::Supplied;
        // The identity mount is skipped rather than composed, so that a sensor at the
        // origin measures bit for bit as before (`compose` rewraps the heading).
        let pose = if self.cfg.mount.is_identity() {
            pose
        } else {
            se2::compose(pose, self.cfg.mount.pose())
        };
        let mut out: Vec<(Detection, Option<u32>)> = Vec::new();

        for (i, lm) in landmarks.iter().enumerate() {
            let (r_true, b_true) = range_bearing(pose, lm.x_m, lm.y_m);
            if !is_visible(&self.cfg, r_true, b_true) {
                continue;
            }
            // r = r_true + n_r + b_r, redrawn while negative (truncated Gaussian).
            let mut range = None;
            for _ in 0..MAX_RANGE_REDRAWS {
                let n_r: f64 = noise.sample(StandardNormal);
                let r = r_true + self.cfg.noise_std.range_m * n_r + f.range_bias_m;
                if r >= 0.0 {
                    range = Some(r);
                    break;
                }
            }
            // β = wrap(β_true + n_β + b_β)
            let n_b: f64 = noise.sample(StandardNormal);
            let bearing =
                wrap_angle(b_true + self.cfg.noise_std.bearing_rad * n_b + f.bearing_bias_rad);

            // Missed detection with probability 1 − p_d.
            if f.detection_probability < 1.0 && !faults.random_bool(f.detection_probability) {
                continue;
            }
            let mut id = if supplied { Some(lm.id) } else { None };
            // Wrong ID: replace by another landmark's ID, chosen uniformly among the others.
            if supplied && f.wrong_id_fraction > 0.0 && faults.random_bool(f.wrong_id_fraction) {
                let j = faults.random_range(0..landmarks.len() - 1);
                let j = if j >= i { j + 1 } else { j };
                id = Some(landmarks[j].id);
            }
            if let Some(range_m) = range {
                out.push((
                    Detection {
                        range_m,
                        bearing_rad: bearing,
                        id,
                    },
                    Some(lm.id),
                ));
            }
        }

        if let Some(poisson) = &self.clutter {
            let n = poisson.sample(faults) as usize;
            let half_fov = 0.5 * self.cfg.fov_rad;
            for _ in 0..n {
                let u: f64 = faults.random();
                let w: f64 = faults.random();
                // r ~ U[min, max], β ~ U[−fov/2, fov/2] (wrapped; 360° gives U(−π, π])
                let range_m =
                    self.cfg.min_range_m + (self.cfg.max_range_m - self.cfg.min_range_m) * u;
                let bearing_rad = wrap_angle(-half_fov + self.cfg.fov_rad * w);
                out.push((
                    Detection {
                        range_m,
                        bearing_rad,
                        id: None,
                    },
                    None,
                ));
            }
        }

        out.shuffle(order);
        let (detections, landmark): (Vec<_>, Vec<_>) = out.into_iter().unzip();
        (Scan { time_s, detections }, ScanTruth { landmark })
    }
}

#[cfg(test)]
mod tests;
