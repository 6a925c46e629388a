//! The `--json` object and the table of a dataset run. The keys of a simulated run's
//! report are kept; what needs the robot's groundtruth is `null` without it, and the
//! dataset's own scores are added (`nis_*`, `alignment`, per-landmark errors, rejections).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::metrics::{self, AlignmentReport, LandmarkError};
use super::{DatasetRun, DatasetTrack};
use crate::report::fmt_opt;
use crate::runner::Method;

/// The JSON object of `ekf-slam run DATASET_SCENARIO --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetReport {
    /// Scenario name.
    pub scenario: String,
    /// Always 1: a recorded run is one run.
    pub runs: usize,
    /// Robot number.
    pub robot: u32,
    /// `ekf_slam` then `odometry_only`.
    pub methods: Vec<DatasetMethodReport>,
}

/// One estimator's line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetMethodReport {
    /// `ekf_slam` or `odometry_only`.
    pub method: Method,
    /// Final position error against groundtruth after the map's alignment, m.
    pub position_error_m: Option<f64>,
    /// Final |heading error|, degrees, likewise.
    pub heading_error_deg: Option<f64>,
    /// Map RMS after the SE(2) alignment onto the survey, m.
    pub map_rms_m: Option<f64>,
    /// Largest landmark error after alignment, m.
    pub map_max_error_m: Option<f64>,
    /// Map landmarks at the end.
    pub map_size: f64,
    /// Surveyed landmarks N.
    pub landmarks_total: usize,
    /// Surveyed landmarks with no map landmark.
    pub landmarks_missed: f64,
    /// Map landmarks beyond one per surveyed landmark (duplicates).
    pub spurious_landmarks: f64,
    /// Mean pose NEES against groundtruth (3 dof).
    pub nees_mean: Option<f64>,
    /// Fraction of poses with NEES inside the 95 % band.
    pub nees_in_band_fraction: Option<f64>,
    /// Mean scan NIS per degree of freedom (1 when consistent).
    pub nis_mean: Option<f64>,
    /// Fraction of scans with NIS inside its 95 % band.
    pub nis_in_band_fraction: Option<f64>,
    /// `nis_mean` after the calibration window alone.
    pub nis_held_out_mean: Option<f64>,
    /// `nis_in_band_fraction` after the calibration window alone.
    pub nis_held_out_in_band_fraction: Option<f64>,
    /// Innovation log-likelihood over the whole run.
    pub innovation_log_likelihood: f64,
    /// Detections fused into a landmark another detection founded.
    pub wrong_associations: f64,
    /// Detections of a mapped landmark rejected or made into a new one.
    pub missed_associations: f64,
    /// Correct fusions / all fusions.
    pub association_precision: Option<f64>,
    /// Correct fusions / (correct + missed).
    pub association_recall: Option<f64>,
    /// The map → survey alignment.
    pub alignment: Option<AlignmentReport>,
    /// Similarity scale of the alignment (> 1: the map is too small).
    pub similarity_scale: Option<f64>,
    /// Per map landmark, after alignment.
    pub landmark_errors: Vec<LandmarkError>,
    /// Detections the filter was given.
    pub detections: u64,
    /// Detections dropped at the image edge before the filter.
    pub edge_dropped: u64,
    /// Rejected detections by reason.
    pub rejections: BTreeMap<String, u64>,
    /// Wall-clock time of the run, s.
    pub run_time_s: f64,
}

fn ratio(a: u64, b: u64) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

impl DatasetMethodReport {
    /// Scores one track.
    pub fn new(run: &DatasetRun, track: &DatasetTrack, run_time_s: f64) -> Self {
        let survey = run.input.log.true_landmarks();
        let map = metrics::map_score(track, &survey);
        let pose =
            metrics::start_frame(&run.input).and_then(|start| metrics::pose_score(track, &start));
        let (nis_mean, nis_band) = metrics::nis_consistency(&track.innovations, |_| true);
        let (held_mean, held_band) = match run.input.calibration_end_s {
            Some(t) => metrics::nis_consistency(&track.innovations, |s| s.time_s > t),
            None => (None, None),
        };
        let mapped = map.as_ref().map_or(0, |m| m.mapped);
        DatasetMethodReport {
            method: track.method,
            position_error_m: pose.map(|p| p.position_error_m),
            heading_error_deg: pose.map(|p| p.heading_error_deg),
            map_rms_m: map.as_ref().map(|m| m.rms_m),
            map_max_error_m: map.as_ref().map(|m| m.max_error_m),
            map_size: track.final_map.len() as f64,
            landmarks_total: survey.len(),
            landmarks_missed: (survey.len() - mapped.min(survey.len())) as f64,
            spurious_landmarks: (track.final_map.len() - mapped.min(track.final_map.len())) as f64,
            nees_mean: pose.map(|p| p.nees_mean),
            nees_in_band_fraction: pose.map(|p| p.nees_in_band_fraction),
            nis_mean,
            nis_in_band_fraction: nis_band,
            nis_held_out_mean: held_mean,
            nis_held_out_in_band_fraction: held_band,
            innovation_log_likelihood: metrics::log_likelihood(&track.innovations, None),
            wrong_associations: track.wrong_fusions as f64,
            missed_associations: track.missed_fusions as f64,
            association_precision: ratio(
                track.correct_fusions,
                track.correct_fusions + track.wrong_fusions,
            ),
            association_recall: ratio(
                track.correct_fusions,
                track.correct_fusions + track.missed_fusions,
            ),
            alignment: map.as_ref().map(|m| AlignmentReport {
                x_m: m.transform.x_m,
                y_m: m.transform.y_m,
                theta_rad: m.transform.theta_rad,
            }),
            similarity_scale: map.as_ref().map(|m| m.similarity_scale),
            landmark_errors: map.map(|m| m.errors).unwrap_or_default(),
            detections: track.detections,
            edge_dropped: track.edge_dropped,
            rejections: track.rejections.clone(),
            run_time_s,
        }
    }
}

impl DatasetReport {
    /// The report of a run.
    pub fn new(run: &DatasetRun) -> DatasetReport {
        DatasetReport {
            scenario: run.scenario.clone(),
            runs: 1,
            robot: run.input.log.robot,
            methods: run
                .tracks
                .iter()
                .map(|(t, s)| DatasetMethodReport::new(run, t, *s))
                .collect(),
        }
    }

    /// Compact JSON (one line).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a report always serializes")
    }

    /// The text table: one line per method, then the per-landmark errors.
    pub fn text_table(&self) -> String {
        let mut out = format!(
            "{} (robot {}):\n{:<14} {:>9} {:>9} {:>7} {:>9} {:>8} {:>9} {:>7} {:>7} {:>8}\n",
            self.scenario,
            self.robot,
            "method",
            "map RMS",
            "max err",
            "n/N",
            "NIS/dof",
            "in band",
            "rejected",
            "wrong",
            "scale",
            "time s"
        );
        for m in &self.methods {
            let rejected: u64 = m.rejections.values().sum();
            out += &format!(
                "{:<14} {:>9} {:>9} {:>7} {:>9} {:>8} {:>9} {:>7} {:>7} {:>8.2}\n",
                m.method.label(),
                fmt_opt(m.map_rms_m, 3),
                fmt_opt(m.map_max_error_m, 3),
                format!(
                    "{}/{}",
                    m.landmarks_total as f64 - m.landmarks_missed,
                    m.landmarks_total
                ),
                fmt_opt(m.nis_mean, 2),
                fmt_opt(m.nis_in_band_fraction.map(|f| 100.0 * f), 1),
                rejected,
                m.wrong_associations,
                fmt_opt(m.similarity_scale, 4),
                m.run_time_s,
            );
        }
        for m in &self.methods {
            out += &format!("{} landmark errors (m):", m.method.label());
            for e in &m.landmark_errors {
                out += &format!(" {}:{:.3}", e.id, e.error_m);
            }
            out += "\n";
        }
        out
    }
}
