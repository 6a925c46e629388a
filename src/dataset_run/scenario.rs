//! A dataset scenario file: which recorded run and robot, the time window, how to read
//! the survey, and the filter section (the same `filter:` as a simulated scenario).
//!
//! ```yaml
//! name: mrclam1_robot1
//! description: ...
//! dataset:
//!   format: mrclam
//!   dir: data/mrclam1          # relative to the current directory
//!   robot: 1
//!   end_s: null                # window (start_s, end_s], s after the first odometry line
//!   swap_landmarks: [[11, 17]] # survey labels to exchange before scoring
//!   max_abs_bearing_rad: 0.45  # optional: drop detections at the image edge
//!   calibration_end_s: 600     # calibration window (0, T]; NIS is also given after T
//! filter: { ... }
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use slam_node::FilterConfig;

use crate::scenario::ScenarioError;

/// Directory of the shipped dataset scenarios, relative to the repository root.
pub const DATASET_SCENARIO_DIR: &str = "config/datasets";

/// Recorded-data formats the runner reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DatasetFormat {
    /// UTIAS MR.CLAM (`sim_node::dataset`).
    Mrclam,
}

/// The `dataset:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetSection {
    /// File format.
    pub format: DatasetFormat,
    /// Run directory.
    pub dir: PathBuf,
    /// Robot number.
    pub robot: u32,
    /// Window start, s after the log's first odometry stamp.
    #[serde(default)]
    pub start_s: f64,
    /// Window end, s; `None` = the whole log.
    #[serde(default)]
    pub end_s: Option<f64>,
    /// Pairs of surveyed landmarks whose labels are exchanged before scoring.
    #[serde(default)]
    pub swap_landmarks: Vec<[u32; 2]>,
    /// Detections with `|bearing|` above this are dropped before the filter sees them.
    #[serde(default)]
    pub max_abs_bearing_rad: Option<f64>,
    /// End of the calibration window, s after the window's start: `ekf-slam calibrate`
    /// fits the noise on `(0, T]`, and the run reports NIS on `(T, end]` apart.
    #[serde(default)]
    pub calibration_end_s: Option<f64>,
    /// Every measured landmark range is multiplied by this before the filter sees it
    /// (> 0): a range calibration correction of the camera, like `swap_landmarks` a
    /// correction of the data, not of the filter.
    #[serde(default = "unit_scale", skip_serializing_if = "is_unit_scale")]
    pub range_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

fn is_unit_scale(s: &f64) -> bool {
    *s == 1.0
}

/// One dataset scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetScenario {
    /// Name (the file name without `.yaml` for the shipped ones).
    pub name: String,
    /// What it runs.
    pub description: String,
    /// The recorded run.
    pub dataset: DatasetSection,
    /// The estimator's settings.
    pub filter: FilterConfig,
}

impl DatasetScenario {
    /// Loads and validates a dataset scenario file.
    pub fn load(path: &Path) -> Result<DatasetScenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_yaml_str(path, &text)
    }

    /// Parses and validates; `file` only names the file in errors.
    pub fn from_yaml_str(file: &Path, text: &str) -> Result<DatasetScenario, ScenarioError> {
        let de = serde_yaml_ng::Deserializer::from_str(text);
        let s: DatasetScenario =
            serde_path_to_error::deserialize(de).map_err(|e| ScenarioError::Parse {
                file: file.to_path_buf(),
                key: e.path().to_string(),
                reason: e.inner().to_string(),
            })?;
        let invalid = |key: &str, reason: String| ScenarioError::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            reason,
        };
        s.filter
            .validate()
            .map_err(|m| invalid("filter", m.trim_start_matches("filter.").to_string()))?;
        let d = &s.dataset;
        if !(d.start_s.is_finite() && d.start_s >= 0.0) {
            return Err(invalid("dataset.start_s", "must be finite and ≥ 0".into()));
        }
        if let Some(e) = d.end_s {
            if !(e.is_finite() && e > d.start_s) {
                return Err(invalid(
                    "dataset.end_s",
                    "must be finite and > start_s".into(),
                ));
            }
        }
        if let Some(b) = d.max_abs_bearing_rad {
            if !(b.is_finite() && b > 0.0) {
                return Err(invalid("dataset.max_abs_bearing_rad", "must be > 0".into()));
            }
        }
        if let Some(t) = d.calibration_end_s {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid("dataset.calibration_end_s", "must be > 0".into()));
            }
        }
        Ok(s)
    }
}

/// Whether a YAML text is a dataset scenario: a mapping with a top-level `dataset` key.
pub fn is_dataset_scenario(text: &str) -> bool {
    serde_yaml_ng::from_str::<serde_yaml_ng::Value>(text)
        .ok()
        .and_then(|v| v.as_mapping().map(|m| m.contains_key("dataset")))
        .unwrap_or(false)
}

/// A dataset scenario argument: an existing file, or a bare name looked up in
/// [`DATASET_SCENARIO_DIR`] (current directory, then the source tree).
pub fn resolve(arg: &str) -> Option<PathBuf> {
    let direct = PathBuf::from(arg);
    if direct.is_file() {
        return Some(direct);
    }
    if arg.contains('/') || arg.ends_with(".yaml") {
        return None;
    }
    [
        PathBuf::from(DATASET_SCENARIO_DIR),
        Path::new(env!("CARGO_MANIFEST_DIR")).join(DATASET_SCENARIO_DIR),
    ]
    .into_iter()
    .map(|d| d.join(format!("{arg}.yaml")))
    .find(|p| p.is_file())
}
