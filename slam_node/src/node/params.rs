//! The node's parameters: the filter's [`FilterConfig`] keys (as in a scenario's `filter:`
//! section, nested with dots: `motion_noise_std.v_mps`) next to the node's own
//! [`NodeParams`], plus `use_sim_time`. Resolution is pure (no DDS): built-in defaults <
//! the embedding program's values ([`super::SlamNodeOptions::params`]) < `--params-file`s
//! in order < `-p` overrides.

use serde::{Deserialize, Serialize};
use serde_yaml_ng::{Mapping, Value};

use ros_runtime::{ParamError, ParamOrigin, Params, RosArgs};

use super::input_queue::OdometrySource;
use crate::config::{FilterConfig, ObservationNoiseStd};

/// Reliability of the `odom` and `landmark_detections` subscriptions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputReliability {
    /// Matches best-effort publishers (`SensorDataQoS` drivers, their bags replayed) and
    /// reliable ones alike; what the network drops is lost.
    BestEffort,
    /// Matches reliable publishers only, and loses nothing they deliver: for deterministic
    /// replays and tests.
    Reliable,
}

impl InputReliability {
    /// Whether the subscriptions are reliable.
    pub fn is_reliable(self) -> bool {
        self == InputReliability::Reliable
    }
}

/// The node's own parameters (everything except the filter's keys and `use_sim_time`).
/// See the README's parameter table; each field's documentation is its entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeParams {
    /// Initial pose `[x_m, y_m, theta_rad]` in `map_frame`.
    pub initial_pose: [f64; 3],
    /// Frame of the estimate, the map and the published `map → odom` transform.
    pub map_frame: String,
    /// Frame of the odometry's pose (`header.frame_id` of `odom`).
    pub odom_frame: String,
    /// Robot frame: `child_frame_id` of `odom`, and the frame detections are used in.
    pub base_frame: String,
    /// Detections in another frame than `base_frame` are used when `/tf_static` or `/tf`
    /// has `base_frame → frame` (at the detection's stamp): that transform, composed with
    /// `sensor_pose_on_robot`, is the sensor's mount. Off: such messages are dropped.
    pub use_tf_for_detections: bool,
    /// Localization only: the map is held fixed (a map loaded with `~/load_map`, or the one
    /// built so far), the robot localizes against it and nothing is added or removed
    /// (the landmarks as consider states, [`crate::EkfSlam::set_map_fixed`]).
    pub localization_only: bool,
    /// `pose_delta` (relative motion of consecutive odometry poses), `twist`
    /// (`twist.linear.x`, `twist.angular.z` × dt) or `tf` (pose deltas of the
    /// `odom_frame → base_frame` transform on `/tf`).
    pub odometry_source: OdometrySource,
    /// When set (`{range_m, bearing_rad}`), used instead of the detections' own
    /// `sensor_std_range` / `sensor_std_yaw`.
    pub sensor_noise_override: Option<ObservationNoiseStd>,
    /// Publish `map → odom` on `/tf`.
    pub publish_tf: bool,
    /// `slam/landmarks` and `slam/state` at most this often (Hz, wall clock), the latest
    /// state always following within one period; 0 = after every applied detection.
    pub map_publish_rate_hz: f64,
    /// `slam/path` at most this often (Hz, wall clock); 0 = with every pose.
    pub path_publish_rate_hz: f64,
    /// Poses kept in `slam/path` (the oldest are dropped).
    pub path_max_length: usize,
    /// `slam/state` carries the full joint covariance up to this many landmarks, the block
    /// layout beyond.
    pub state_full_covariance_max_landmarks: usize,
    /// ID labels in `slam/landmarks` for at most this many landmarks.
    pub max_landmark_labels: usize,
    /// Segments per 95 % ellipse in `slam/landmarks` ...
    pub ellipse_segments: usize,
    /// ... reduced (to no fewer than 8) to keep all ellipses within this many points.
    pub ellipse_point_budget: usize,
    /// Detection messages with more detections than this are dropped whole.
    pub max_detections_per_message: usize,
    /// At most this many detection messages wait for odometry; beyond, the oldest is applied
    /// at the current estimate.
    pub max_pending_detections: usize,
    /// A detection waits at most this long (s, wall clock) for odometry covering its stamp,
    /// then is applied at the current estimate; 0 = wait for odometry indefinitely.
    pub max_detection_wait_s: f64,
    /// A detection arriving after odometry stamped later than it (detector latency) is
    /// applied with motion compensation if it is at most this far (s, in stamps) behind the
    /// last odometry, dropped otherwise.
    pub max_detection_latency_s: f64,
    /// At most this many detection messages wait while the filter is busy with an update
    /// (received, not yet applied); beyond, the oldest are dropped as
    /// `detection_overload`. Odometry never waits there: it is taken before each update.
    pub max_detection_backlog: usize,
    /// Two inputs in a row (odometry, detections) stamped more than this (s) before the
    /// newest stamp the node has taken mean time went backwards (the data source
    /// restarted, a bag replays from its start): the filter starts over, as after
    /// `~/reset`, with the first of them; one such input alone is dropped as out of order.
    /// Must exceed `max_detection_latency_s` (late detections are no jump); 0 = never.
    pub time_jump_reset_s: f64,
    /// `best_effort` (matches every publisher) or `reliable` (matches reliable publishers
    /// only) for the `odom` and `landmark_detections` subscriptions.
    pub input_reliability: InputReliability,
    /// History depth of the `odom` subscription (volatile).
    pub odom_qos_depth: usize,
    /// History depth of the `landmark_detections` subscription (volatile): it must hold
    /// what arrives while one update runs (the node takes everything out of the reader
    /// between updates; `max_detection_backlog` bounds the messages waiting).
    pub detections_qos_depth: usize,
    /// Period (s) of the `info` line with the input counters (only when they changed);
    /// 0 = never.
    pub diagnostics_period_s: f64,
    /// `/diagnostics` (inputs, drops, filter health) this often (Hz, wall clock); 0 = off.
    pub diagnostics_rate_hz: f64,
    /// Record every message the node receives and publishes into a rosbag2 bag at this
    /// directory (created; must not exist or be empty); "" = no recording.
    pub record_bag: String,
    /// Start as a managed (lifecycle) node: `unconfigured`, driven by `~/change_state`
    /// (REP-2002); inputs are dropped and nothing is published until it is active.
    pub managed: bool,
}

impl Default for NodeParams {
    fn default() -> Self {
        NodeParams {
            initial_pose: [0.0, 0.0, 0.0],
            map_frame: "map".into(),
            odom_frame: "odom".into(),
            base_frame: "base_link".into(),
            use_tf_for_detections: true,
            localization_only: false,
            odometry_source: OdometrySource::PoseDelta,
            sensor_noise_override: None,
            publish_tf: true,
            map_publish_rate_hz: 2.0,
            path_publish_rate_hz: 5.0,
            path_max_length: 2000,
            state_full_covariance_max_landmarks: 50,
            max_landmark_labels: 100,
            ellipse_segments: 24,
            ellipse_point_budget: 20_000,
            max_detections_per_message: 10_000,
            max_pending_detections: 100,
            max_detection_wait_s: 1.0,
            max_detection_latency_s: 1.0,
            max_detection_backlog: 100,
            time_jump_reset_s: 3.0,
            input_reliability: InputReliability::BestEffort,
            odom_qos_depth: 1000,
            detections_qos_depth: 1000,
            diagnostics_period_s: 10.0,
            diagnostics_rate_hz: 1.0,
            record_bag: String::new(),
            managed: false,
        }
    }
}

impl NodeParams {
    /// Checks every value, naming the offending parameter.
    pub fn validate(&self) -> Result<(), String> {
        if !self.initial_pose.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "initial_pose must be three finite numbers [x_m, y_m, theta_rad], got {:?}",
                self.initial_pose
            ));
        }
        for (key, frame) in [
            ("map_frame", &self.map_frame),
            ("odom_frame", &self.odom_frame),
            ("base_frame", &self.base_frame),
        ] {
            if frame.is_empty() || frame.chars().any(char::is_whitespace) {
                return Err(format!(
                    "{key} must be a non-empty frame name without spaces, got `{frame}`"
                ));
            }
        }
        if self.map_frame == self.odom_frame || self.odom_frame == self.base_frame {
            return Err(format!(
                "map_frame, odom_frame and base_frame must differ (got `{}`, `{}`, `{}`)",
                self.map_frame, self.odom_frame, self.base_frame
            ));
        }
        if let Some(n) = &self.sensor_noise_override {
            if !(n.range_m.is_finite()
                && n.range_m > 0.0
                && n.bearing_rad.is_finite()
                && n.bearing_rad > 0.0)
            {
                return Err(format!(
                    "sensor_noise_override.range_m and .bearing_rad must be finite and > 0, \
                     got {n:?}"
                ));
            }
        }
        for (key, v) in [
            ("map_publish_rate_hz", self.map_publish_rate_hz),
            ("path_publish_rate_hz", self.path_publish_rate_hz),
            ("max_detection_wait_s", self.max_detection_wait_s),
            ("max_detection_latency_s", self.max_detection_latency_s),
            ("time_jump_reset_s", self.time_jump_reset_s),
            ("diagnostics_period_s", self.diagnostics_period_s),
            ("diagnostics_rate_hz", self.diagnostics_rate_hz),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{key} must be finite and ≥ 0, got {v}"));
            }
        }
        if self.time_jump_reset_s > 0.0 && self.time_jump_reset_s <= self.max_detection_latency_s {
            return Err(format!(
                "time_jump_reset_s ({}) must exceed max_detection_latency_s ({}): a detection \
                 that late is applied, not a jump back in time (0 turns the reset off)",
                self.time_jump_reset_s, self.max_detection_latency_s
            ));
        }
        for (key, v, min) in [
            ("path_max_length", self.path_max_length, 1),
            ("ellipse_segments", self.ellipse_segments, 8),
            (
                "max_detections_per_message",
                self.max_detections_per_message,
                1,
            ),
            ("max_pending_detections", self.max_pending_detections, 1),
            ("max_detection_backlog", self.max_detection_backlog, 1),
            ("odom_qos_depth", self.odom_qos_depth, 1),
            ("detections_qos_depth", self.detections_qos_depth, 1),
        ] {
            if v < min {
                return Err(format!("{key} must be ≥ {min}, got {v}"));
            }
        }
        Ok(())
    }
}

/// The filter settings the node starts with when nothing sets them: the lab yard's
/// (odometry model, σv = 0.1 m/s, σω = 3°/s, σr = 0.1 m, σb = 2°, known IDs).
pub fn default_filter_config() -> FilterConfig {
    // Through serde, so that every optional filter key keeps the filter crate's own default.
    let required = format!(
        "motion_model: odometry\n\
         motion_noise_std: {{ v_mps: 0.1, omega_radps: {} }}\n\
         observation_noise_std: {{ range_m: 0.1, bearing_rad: {} }}\n",
        3f64.to_radians(),
        2f64.to_radians()
    );
    serde_yaml_ng::from_str(&required).expect("the built-in filter defaults parse")
}

/// Everything the node needs, resolved and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct SlamNodeSettings {
    /// The filter.
    pub filter: FilterConfig,
    /// The node.
    pub node: NodeParams,
    /// Follow `/clock`.
    pub use_sim_time: bool,
}

/// A parameter problem, with a message meant for the user.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// Reading or merging parameter sources, or a typed value that does not fit.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A value that parses but is not allowed.
    #[error("invalid parameter: {0}")]
    Invalid(String),
}

fn mapping_of<T: Serialize>(value: &T) -> Mapping {
    match serde_yaml_ng::to_value(value) {
        Ok(Value::Mapping(m)) => m,
        _ => unreachable!("parameter structs serialize to mappings"),
    }
}

/// Names of the node's own top-level parameters.
fn node_keys() -> Vec<String> {
    mapping_of(&NodeParams::default())
        .keys()
        .filter_map(|k| k.as_str().map(str::to_owned))
        .collect()
}

/// All top-level parameter names (for error messages and `--help`).
pub fn parameter_names() -> Vec<String> {
    let mut names = node_keys();
    names.extend(
        mapping_of(&default_filter_config())
            .keys()
            .filter_map(|k| k.as_str().map(str::to_owned)),
    );
    names.push("use_sim_time".into());
    names.sort();
    names
}

/// The built-in defaults of every parameter, as one parameter set.
pub fn default_params() -> Result<Params, ParamError> {
    let mut all = mapping_of(&NodeParams::default());
    all.extend(mapping_of(&default_filter_config()));
    all.insert("use_sim_time".into(), Value::Bool(false));
    Params::from_defaults(&Value::Mapping(all))
}

/// Merges the sources in order — built-in defaults, `embedded` (the embedding program's
/// values), `args`' params files, `args`' `-p` — for the node `node_fqn`, and splits the
/// result into the filter's and the node's settings. Unknown names are errors.
pub fn resolve_settings(
    args: &RosArgs,
    node_fqn: &str,
    embedded: &[(String, Value)],
) -> Result<(SlamNodeSettings, Params), SettingsError> {
    let mut params = default_params()?;
    for (name, value) in embedded {
        params.set(
            name,
            value.clone(),
            ParamOrigin::Other("the embedding program".into()),
        )?;
    }
    params.merge_ros_args(args, node_fqn)?;
    settings_from_params(params)
}

/// The settings a complete parameter set describes, checked; and the set, with the
/// defaults the filter resolved filled in. (The one check of every value: start-up and
/// run-time changes both go through it.)
pub fn settings_from_params(
    mut params: Params,
) -> Result<(SlamNodeSettings, Params), SettingsError> {
    let all = params.clone();
    let use_sim_time = params.take_as::<bool>("use_sim_time")?.unwrap_or(false);

    let node_keys = node_keys();
    let mut node_part = Params::new();
    let mut filter_part = Params::new();
    for (key, value, origin) in params.iter() {
        let top = key.split('.').next().unwrap_or(key);
        let part = if node_keys.iter().any(|k| k == top) {
            &mut node_part
        } else {
            // A top-level filter key nobody set is left out, so that it takes the default
            // of the preset and association mode in force, as in a scenario file.
            if *origin == ParamOrigin::Default && !key.contains('.') && key != "motion_model" {
                continue;
            }
            &mut filter_part
        };
        part.set(key, value.clone(), origin.clone())?;
    }
    let node: NodeParams = node_part.deserialize()?;
    let filter: FilterConfig = filter_part.deserialize().map_err(|e| match e {
        ParamError::Unknown {
            key,
            origins,
            message,
        } if !key.contains('.') => ParamError::Unknown {
            key,
            origins,
            message: format!(
                "slam_node has no such parameter (filter: {message}; node: {}, use_sim_time)",
                node_keys.join(", ")
            ),
        },
        other => other,
    })?;
    node.validate().map_err(SettingsError::Invalid)?;
    filter.validate().map_err(SettingsError::Invalid)?;
    // The parameter set reports the defaults that were resolved, not the known-ID ones.
    let mut all = all;
    for (key, value) in filter_config_params(&filter) {
        let unset = matches!(all.origin(&key), None | Some(ParamOrigin::Default));
        if unset && all.get(&key) != Some(&value) {
            all.set(&key, value, ParamOrigin::Default)?;
        }
    }
    Ok((
        SlamNodeSettings {
            filter,
            node,
            use_sim_time,
        },
        all,
    ))
}

/// `(name, value)` pairs setting every key of `filter` (for
/// [`super::SlamNodeOptions::params`]).
pub fn filter_config_params(filter: &FilterConfig) -> Vec<(String, Value)> {
    mapping_of(filter)
        .into_iter()
        .filter_map(|(k, v)| Some((k.as_str()?.to_owned(), v)))
        .collect()
}

/// Warnings about settings that are legal but probably not what the user meant.
pub fn settings_warnings(s: &SlamNodeSettings) -> Vec<String> {
    let mut out = Vec::new();
    let m = &s.filter.sensor_mount;
    if m.x_m != 0.0 || m.y_m != 0.0 || m.yaw_rad != 0.0 {
        out.push(
            "sensor_mount.* is ignored by slam_node: every detection message carries its own \
             sensor_pose_on_robot"
                .to_owned(),
        );
    }
    out
}

pub mod runtime;

#[cfg(test)]
mod tests;
