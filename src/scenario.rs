//! Scenario files: one YAML document with `name`, `description`, `seed`, `simulation`
//! ([`sim_node::SimConfig`]) and `filter` ([`slam_node::FilterConfig`]).
//!
//! Every struct denies unknown keys. A parse error names the file, the full key path
//! inside the document (e.g. `simulation.sensor.noise_std.range_m`) and the reason;
//! after parsing, both sections are validated ([`SimConfig::validate`],
//! [`FilterConfig::validate`]) and checked against each other. The key-by-key reference
//! is `config/README.md`.
//!
//! ```
//! let s = ekf_slam::scenario::Scenario::from_yaml_str(
//!     "inline.yaml",
//!     r#"
//! name: tiny
//! description: one landmark
//! seed: 3
//! simulation:
//!   landmarks: [{ id: 0, x_m: 0.0, y_m: 5.0 }]
//!   initial_pose: { x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }
//!   dt_s: 0.1
//!   steps: 10
//!   controls: { constant: { v_mps: 1.0, omega_radps: 0.1 } }
//!   odometry_noise_std: { v_mps: 0.1, omega_radps: 0.02 }
//!   sensor: { period_s: 0.1, max_range_m: 10.0, noise_std: { range_m: 0.1, bearing_rad: 0.05 } }
//! filter:
//!   motion_model: velocity
//!   motion_noise_std: { v_mps: 0.1, omega_radps: 0.02 }
//!   observation_noise_std: { range_m: 0.1, bearing_rad: 0.05 }
//! "#,
//! )
//! .unwrap();
//! assert_eq!(s.seed, 3);
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sim_node::config::IdMode;
use sim_node::{SimConfig, SimError};
use slam_node::config::AssociationMode;
use slam_node::FilterConfig;

/// Directory of the shipped scenarios, relative to the repository root.
pub const SCENARIO_DIR: &str = "config/scenarios";

/// One scenario: the simulated world and the estimator's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name (the file name without `.yaml` for the shipped ones).
    pub name: String,
    /// What the scenario tests.
    pub description: String,
    /// Seed of the simulator's random streams (Monte Carlo run `i` uses `seed + i`).
    pub seed: u64,
    /// The simulated world, robot and sensor.
    pub simulation: SimConfig,
    /// The estimator's settings.
    pub filter: FilterConfig,
}

/// Why a scenario could not be loaded. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read scenario: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A bare name matched no file.
    #[error("scenario `{name}` not found (looked for {tried})")]
    NotFound {
        /// The name given.
        name: String,
        /// The paths tried, comma separated.
        tried: String,
    },
    /// The YAML does not match the scenario schema.
    #[error("{file}: key `{key}`: {reason}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// Full dotted key path in the document (`.` for the document itself).
        key: String,
        /// The parser's reason.
        reason: String,
    },
    /// A value is out of range or the sections disagree.
    #[error("{file}: key `{key}`: {reason}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Full dotted key path in the document.
        key: String,
        /// Why the value is unusable.
        reason: String,
    },
}

impl ScenarioError {
    /// The full key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Parse { key, .. } | ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

impl Scenario {
    /// Loads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_yaml_str(path, &text)
    }

    /// Loads a scenario given as a path or as a bare name (see [`resolve`]).
    pub fn load_arg(arg: &str) -> Result<Scenario, ScenarioError> {
        Self::load(&resolve(arg)?)
    }

    /// Parses and validates scenario text; `file` is only used in error messages.
    pub fn from_yaml_str(file: impl AsRef<Path>, text: &str) -> Result<Scenario, ScenarioError> {
        let file = file.as_ref();
        let de = serde_yaml_ng::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let (key, reason) = describe_parse_error(&e);
            ScenarioError::Parse {
                file: file.to_path_buf(),
                key,
                reason,
            }
        })?;
        scenario
            .validate()
            .map_err(|(key, reason)| ScenarioError::Invalid {
                file: file.to_path_buf(),
                key,
                reason,
            })?;
        Ok(scenario)
    }

    /// Checks both sections and their agreement; returns `(key path, reason)`.
    fn validate(&self) -> Result<(), (String, String)> {
        self.simulation.validate().map_err(|e| match e {
            SimError::Invalid { key, reason } => (format!("simulation.{key}"), reason),
            SimError::Parse(reason) => ("simulation".into(), reason),
        })?;
        self.filter.validate().map_err(filter_key_reason)?;
        if self.filter.association == AssociationMode::Known
            && self.simulation.sensor.ids == IdMode::Withheld
        {
            return Err((
                "filter.association".into(),
                "`known` needs detections with IDs, but simulation.sensor.ids is `withheld` \
                 (use `nearest_neighbour`)"
                    .into(),
            ));
        }
        let (sim, filt) = (&self.simulation.sensor.mount, &self.filter.sensor_mount);
        if [sim.x_m, sim.y_m, sim.yaw_rad] != [filt.x_m, filt.y_m, filt.yaw_rad] {
            return Err((
                "filter.sensor_mount".into(),
                format!(
                    "must equal simulation.sensor.mount ({{ x_m: {}, y_m: {}, yaw_rad: {} }}): \
                     both describe the one sensor (slam_node reads the mount from the \
                     simulator's /tf_static, the offline runner from the filter section)",
                    sim.x_m, sim.y_m, sim.yaw_rad
                ),
            ));
        }
        Ok(())
    }
}

/// `FilterConfig::validate` reports `"filter.<key> <reason>"`; split off the key.
fn filter_key_reason(message: String) -> (String, String) {
    match message.split_once(' ') {
        Some((key, reason)) if key.starts_with("filter.") => (key.to_string(), reason.into()),
        _ => ("filter".into(), message),
    }
}

/// The full key path and a reason from a path-tracking parse error.
///
/// For a missing key the tracked path ends at the mapping that lacks it, so the missing
/// key's name (from the message) is appended: `simulation.sensor.max_range_m`, not
/// `simulation.sensor`. The parser's "at line L column C" stays in the reason.
fn describe_parse_error(e: &serde_path_to_error::Error<serde_yaml_ng::Error>) -> (String, String) {
    let mut key = e.path().to_string();
    // serde_yaml_ng prefixes its message with the path it knows; the key is shown apart.
    let inner = e.inner().to_string();
    let reason = match inner.split_once(": ") {
        Some((prefix, rest)) if !prefix.is_empty() && key.starts_with(prefix) => rest.to_string(),
        _ => inner.clone(),
    };
    if let Some(missing) = backticked_after(&reason, "missing field ") {
        key = if key == "." {
            missing.to_string()
        } else {
            format!("{key}.{missing}")
        };
    }
    (key, reason)
}

/// The text between backticks right after `prefix` in `s`, e.g. ``missing field `x` `` → `x`.
fn backticked_after<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let rest = &s[s.find(prefix)? + prefix.len()..];
    let rest = rest.strip_prefix('`')?;
    Some(&rest[..rest.find('`')?])
}

/// Resolves a scenario argument: an existing path, or a bare name looked up as
/// `config/scenarios/<name>.yaml` in the current directory and then in the repository
/// this binary was built from.
pub fn resolve(arg: &str) -> Result<PathBuf, ScenarioError> {
    let direct = PathBuf::from(arg);
    if direct.is_file() {
        return Ok(direct);
    }
    let is_bare = !arg.contains('/') && !arg.contains('\\') && !arg.ends_with(".yaml");
    if !is_bare {
        return Err(ScenarioError::Io {
            file: direct,
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let candidates = scenario_dirs()
        .into_iter()
        .map(|d| d.join(format!("{arg}.yaml")))
        .collect::<Vec<_>>();
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| ScenarioError::NotFound {
            name: arg.into(),
            tried: candidates
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Directories searched for bare scenario names, in order.
pub fn scenario_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![PathBuf::from(SCENARIO_DIR)];
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENARIO_DIR);
    if built != dirs[0] {
        dirs.push(built);
    }
    dirs
}

/// The first existing scenario directory (see [`scenario_dirs`]).
pub fn scenario_dir() -> Option<PathBuf> {
    scenario_dirs().into_iter().find(|d| d.is_dir())
}

#[cfg(test)]
mod tests;
