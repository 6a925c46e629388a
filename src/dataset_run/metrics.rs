//! Scores of one estimator's track on a dataset: aligned map error, innovation
//! consistency, and — when the robot's groundtruth is there — pose NEES and final error.
//!
//! * Map: the SE(2) that best lays the map onto the survey (`sim_node::alignment`), over
//!   the map landmarks matched by the surveyed landmark their first detection named; RMS
//!   and largest error after it, `n/N` distinct surveyed landmarks mapped, and the
//!   similarity scale as a diagnostic (> 1: the map is too small).
//! * NIS: each scan update's joint NIS `νᵀS⁻¹ν` with `m` = 2 × fused detections degrees of
//!   freedom. Reported as the mean of `NIS/m` (1 for a consistent filter) and the
//!   fraction of scans inside the two-sided 95 % band `[χ²_m(0.025), χ²_m(0.975)]`, over
//!   the whole run and, with a calibration window `(0, T]`, over `(T, end]` alone.
//! * Log-likelihood of the innovations, `Σ −½ (NIS + ln det S + m ln 2π)` over a window:
//!   what noise calibration maximises.
//! * With groundtruth: the estimated pose mapped into the survey frame by the robot's true
//!   pose at the window's start, its error against Vicon (final position and heading),
//!   and the 3-dof NEES against `χ²_3` at 95 %. The map frame is the robot's start and
//!   the filter's covariance is relative to it; laying the pose onto the survey by the
//!   map's alignment instead would add the alignment's own error, which no covariance of
//!   the filter holds (early in a run, where the pose covariance is near zero, it made the
//!   NEES hundreds while the pose was centimetres off).

use serde::{Deserialize, Serialize};
use sim_node::alignment::{align_map, Se2};
use sim_node::dataset::source::groundtruth_at;
use sim_node::dataset::DatasetSource;
use sim_node::TrueLandmark;
use slam_math::angle::wrap_angle;
use slam_math::chi2::chi2_quantile;

use super::{DatasetInput, DatasetTrack, ScanInnovation};

/// The alignment found, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignmentReport {
    /// Translation x, m.
    pub x_m: f64,
    /// Translation y, m.
    pub y_m: f64,
    /// Rotation, rad.
    pub theta_rad: f64,
}

/// One landmark's error after alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LandmarkError {
    /// Surveyed subject.
    pub id: u32,
    /// Distance from the surveyed position after alignment, m.
    pub error_m: f64,
}

/// The map scores.
#[derive(Debug, Clone, PartialEq)]
pub struct MapScore {
    /// The fit.
    pub transform: Se2,
    /// RMS over matched map landmarks, m.
    pub rms_m: f64,
    /// Largest error, m.
    pub max_error_m: f64,
    /// Similarity scale of the fit.
    pub similarity_scale: f64,
    /// Per map landmark, ascending surveyed ID.
    pub errors: Vec<LandmarkError>,
    /// Distinct surveyed landmarks with a map landmark.
    pub mapped: usize,
}

/// Aligns the track's final map onto the survey; `None` with fewer than two landmarks.
pub fn map_score(track: &DatasetTrack, survey: &[TrueLandmark]) -> Option<MapScore> {
    let est: Vec<(u32, [f64; 2])> = track
        .final_map
        .iter()
        .map(|l| (l.truth_id, l.position))
        .collect();
    let fit = align_map(&est, survey).ok()?;
    let mut ids: Vec<u32> = fit.landmark_errors_m.iter().map(|e| e.0).collect();
    ids.dedup();
    Some(MapScore {
        transform: fit.alignment.transform,
        rms_m: fit.alignment.rms_m,
        max_error_m: fit.alignment.errors_m.iter().cloned().fold(0.0, f64::max),
        similarity_scale: fit.alignment.similarity_scale,
        errors: fit
            .landmark_errors_m
            .iter()
            .map(|&(id, error_m)| LandmarkError { id, error_m })
            .collect(),
        mapped: ids.len(),
    })
}

/// Mean of `NIS/m` and the fraction inside the 95 % band, over the scans `keep` selects.
pub fn nis_consistency(
    innovations: &[ScanInnovation],
    keep: impl Fn(&ScanInnovation) -> bool,
) -> (Option<f64>, Option<f64>) {
    let chosen: Vec<&ScanInnovation> = innovations.iter().filter(|s| keep(s)).collect();
    if chosen.is_empty() {
        return (None, None);
    }
    let n = chosen.len() as f64;
    let mean = chosen.iter().map(|s| s.nis / s.dof as f64).sum::<f64>() / n;
    let inside = chosen
        .iter()
        .filter(|s| {
            let (lo, hi) = (chi2_quantile(s.dof, 0.025), chi2_quantile(s.dof, 0.975));
            s.nis >= lo && s.nis <= hi
        })
        .count() as f64;
    (Some(mean), Some(inside / n))
}

/// `Σ −½ (NIS + ln det S + m ln 2π)` over the scans up to `end_s` (all with `None`).
pub fn log_likelihood(innovations: &[ScanInnovation], end_s: Option<f64>) -> f64 {
    let ln_2pi = (2.0 * std::f64::consts::PI).ln();
    innovations
        .iter()
        .filter(|s| end_s.is_none_or(|t| s.time_s <= t))
        .map(|s| -0.5 * (s.nis + s.log_det + s.dof as f64 * ln_2pi))
        .sum()
}

/// Pose scores against groundtruth, in the survey frame of `transform`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseScore {
    /// Final position error, m.
    pub position_error_m: f64,
    /// Final |heading error|, degrees.
    pub heading_error_deg: f64,
    /// Mean 3-dof NEES over the poses with truth.
    pub nees_mean: f64,
    /// Fraction of them inside `[χ²_3(0.025), χ²_3(0.975)]`.
    pub nees_in_band_fraction: f64,
}

/// The map frame in the survey frame: the robot's groundtruth pose at the start of
/// `input`'s window (`None` without groundtruth covering that instant).
pub fn start_frame(input: &DatasetInput) -> Option<Se2> {
    let records = input.log.groundtruth.as_deref()?;
    let start_ns = DatasetSource::new(&input.log, input.window)
        .ok()?
        .start_ns();
    let [x_m, y_m, theta_rad] = groundtruth_at(records, start_ns)?;
    Some(Se2 {
        x_m,
        y_m,
        theta_rad,
    })
}

/// `None` without groundtruth.
pub fn pose_score(track: &DatasetTrack, transform: &Se2) -> Option<PoseScore> {
    let (lo, hi) = (chi2_quantile(3, 0.025), chi2_quantile(3, 0.975));
    let (c, s) = (transform.theta_rad.cos(), transform.theta_rad.sin());
    let rot = nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    let errors: Vec<(nalgebra::Vector3<f64>, f64)> = track
        .with_truth
        .iter()
        .map(|p| {
            let q = transform.apply([p.pose[0], p.pose[1]]);
            let e = nalgebra::Vector3::new(
                q[0] - p.truth[0],
                q[1] - p.truth[1],
                wrap_angle(p.pose[2] + transform.theta_rad - p.truth[2]),
            );
            let cov = rot * nalgebra::Matrix3::from_fn(|i, j| p.covariance[i][j]) * rot.transpose();
            let nees = cov
                .try_inverse()
                .map_or(f64::INFINITY, |inv| (e.transpose() * inv * e)[(0, 0)]);
            (e, nees)
        })
        .collect();
    let (last, _) = errors.last()?;
    let n = errors.len() as f64;
    Some(PoseScore {
        position_error_m: last[0].hypot(last[1]),
        heading_error_deg: last[2].abs().to_degrees(),
        nees_mean: errors.iter().map(|e| e.1).sum::<f64>() / n,
        nees_in_band_fraction: errors.iter().filter(|e| e.1 >= lo && e.1 <= hi).count() as f64 / n,
    })
}
