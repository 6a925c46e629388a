//! The saved map: a versioned YAML file with the landmark IDs, their means and their full
//! joint covariance block (documented in `docs/map_format.md`). Plain Rust: the node's
//! `~/save_map` / `~/load_map` services and offline tools read and write it the same way.
//!
//! Floats are written with the shortest decimal that reads back to the same `f64`, so a
//! save followed by a load gives the same numbers bit for bit.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// `format:` of every map file.
pub const FORMAT: &str = "ekf_slam_map";
/// The version this code writes and reads.
pub const VERSION: u32 = 1;

/// One saved map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`] when written by this code.
    pub version: u32,
    /// The frame of the landmark positions (the node's `map_frame`).
    pub frame: String,
    /// The robot's pose `[x_m, y_m, theta_rad]` when the map was saved; for information
    /// only (a load keeps the robot where the filter has it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_pose: Option<[f64; 3]>,
    /// Landmark map IDs, `n` of them, in the order of the arrays below.
    pub landmark_ids: Vec<u32>,
    /// `2n` numbers: `x_m, y_m` of each landmark.
    pub landmark_mean: Vec<f64>,
    /// `(2n)²` numbers, row-major: the joint covariance of `landmark_mean`.
    pub landmark_covariance: Vec<f64>,
}

impl MapFile {
    /// A map of the current version.
    pub fn new(
        frame: &str,
        robot_pose: Option<[f64; 3]>,
        landmark_ids: Vec<u32>,
        landmark_mean: Vec<f64>,
        landmark_covariance: Vec<f64>,
    ) -> MapFile {
        MapFile {
            format: FORMAT.into(),
            version: VERSION,
            frame: frame.into(),
            robot_pose,
            landmark_ids,
            landmark_mean,
            landmark_covariance,
        }
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.landmark_ids.len()
    }

    /// Whether the map has no landmarks.
    pub fn is_empty(&self) -> bool {
        self.landmark_ids.is_empty()
    }

    /// Covariance entry `(i, j)` of the `2n × 2n` block.
    pub fn covariance(&self, i: usize, j: usize) -> f64 {
        self.landmark_covariance[i * 2 * self.len() + j]
    }

    /// Checks what a reader relies on: format, version, sizes, unique IDs, finite numbers,
    /// a symmetric covariance with a positive diagonal.
    pub fn validate(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!(
                "not a map file: format is `{}`, expected `{FORMAT}`",
                self.format
            ));
        }
        if self.version != VERSION {
            return Err(format!(
                "map file version {} is not supported (this build reads version {VERSION})",
                self.version
            ));
        }
        let n = self.len();
        if self.landmark_mean.len() != 2 * n {
            return Err(format!(
                "landmark_mean has {} numbers, expected 2 × {n} landmarks",
                self.landmark_mean.len()
            ));
        }
        if self.landmark_covariance.len() != 4 * n * n {
            return Err(format!(
                "landmark_covariance has {} numbers, expected (2 × {n})²",
                self.landmark_covariance.len()
            ));
        }
        let mut ids = self.landmark_ids.clone();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("landmark ID {} appears twice", w[0]));
        }
        let numbers = self
            .landmark_mean
            .iter()
            .chain(&self.landmark_covariance)
            .chain(self.robot_pose.iter().flatten());
        if numbers.clone().any(|v| !v.is_finite()) {
            return Err("the map holds a number that is not finite".into());
        }
        for i in 0..2 * n {
            if self.covariance(i, i) <= 0.0 {
                return Err(format!("covariance diagonal {i} is not positive"));
            }
            for j in 0..i {
                if self.covariance(i, j) != self.covariance(j, i) {
                    return Err(format!("covariance is not symmetric at ({i}, {j})"));
                }
            }
        }
        Ok(())
    }

    /// The YAML text.
    pub fn to_yaml(&self) -> String {
        let body = serde_yaml_ng::to_string(self).expect("a map always serializes");
        format!("# EKF-SLAM map (docs/map_format.md)\n{body}")
    }

    /// Reads and checks YAML text.
    pub fn from_yaml(text: &str) -> Result<MapFile, String> {
        let map: MapFile =
            serde_yaml_ng::from_str(text).map_err(|e| format!("not a valid map file: {e}"))?;
        map.validate()?;
        Ok(map)
    }

    /// Writes the file (through a temporary file renamed into place, so a reader never
    /// sees half a map).
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let tmp = path.with_extension("tmp~");
        std::fs::write(&tmp, self.to_yaml())
            .and_then(|()| std::fs::rename(&tmp, path))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// Reads and checks the file.
    pub fn read(path: &Path) -> Result<MapFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        MapFile::from_yaml(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

#[cfg(test)]
mod tests;
