//! The parameters at run time: their descriptors (`ros2 param describe`) and which of them
//! may change while the node runs (`ros2 param set`).
//!
//! A change is checked by [`settings_from_params`], the same check as a params file's, on
//! the whole parameter set with the change in it; only the parameters of [`RUNTIME`] may
//! change, the others are refused with the reason. `input_reliability` is not among them:
//! the subscriptions' QoS is fixed when they are created, and the event loop reads them for
//! the node's whole life.

use msgs::rcl_interfaces as rcl;
use ros2_client::ParameterValue;
use serde_yaml_ng::Value;

use ros_runtime::params::services::ParamHandler;
use ros_runtime::{ParamOrigin, Params};

use super::{settings_from_params, SlamNodeSettings};

/// An inclusive numeric range of a descriptor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A floating-point range.
    Float(f64, f64),
    /// An integer range.
    Int(i64, i64),
}

/// The parameters that may change at run time, each with what it does and its range
/// (the bounds the validation of [`settings_from_params`] enforces; its tests check that
/// they agree).
pub const RUNTIME: &[(&str, &str, Range)] = &[
    (
        "mahalanobis_threshold",
        "squared Mahalanobis distance gate of nearest-neighbour association (> 0)",
        Range::Float(f64::MIN_POSITIVE, f64::MAX),
    ),
    (
        "motion_noise_std.v_mps",
        "filter motion noise σ of the forward speed (m/s)",
        Range::Float(0.0, f64::MAX),
    ),
    (
        "motion_noise_std.omega_radps",
        "filter motion noise σ of the turn rate (rad/s)",
        Range::Float(0.0, f64::MAX),
    ),
    (
        "observation_noise_std.range_m",
        "range σ used when a detections message carries no usable sensor_std_range (m, > 0)",
        Range::Float(f64::MIN_POSITIVE, f64::MAX),
    ),
    (
        "observation_noise_std.bearing_rad",
        "bearing σ used when a detections message carries no usable sensor_std_yaw (rad, > 0)",
        Range::Float(f64::MIN_POSITIVE, f64::MAX),
    ),
    (
        "map_publish_rate_hz",
        "slam/landmarks and slam/state at most this often (Hz, wall clock); 0 = after every \
         applied detection",
        Range::Float(0.0, f64::MAX),
    ),
    (
        "path_publish_rate_hz",
        "slam/path at most this often (Hz, wall clock); 0 = with every pose",
        Range::Float(0.0, f64::MAX),
    ),
];

/// Ranges of parameters fixed at start (the same agreement with the validation holds).
const FIXED_RANGES: &[(&str, Range)] = &[
    ("path_max_length", Range::Int(1, i64::MAX)),
    ("ellipse_segments", Range::Int(8, i64::MAX)),
    ("max_detections_per_message", Range::Int(1, i64::MAX)),
    ("max_pending_detections", Range::Int(1, i64::MAX)),
    ("max_detection_backlog", Range::Int(1, i64::MAX)),
    ("odom_qos_depth", Range::Int(1, i64::MAX)),
    ("detections_qos_depth", Range::Int(1, i64::MAX)),
    ("max_detection_wait_s", Range::Float(0.0, f64::MAX)),
    ("max_detection_latency_s", Range::Float(0.0, f64::MAX)),
    ("time_jump_reset_s", Range::Float(0.0, f64::MAX)),
    ("diagnostics_period_s", Range::Float(0.0, f64::MAX)),
    ("diagnostics_rate_hz", Range::Float(0.0, f64::MAX)),
];

/// Whether `name` may change at run time.
pub fn is_runtime(name: &str) -> bool {
    RUNTIME.iter().any(|(n, _, _)| *n == name)
}

/// The range of `name`, if it has one.
pub fn range_of(name: &str) -> Option<Range> {
    RUNTIME
        .iter()
        .map(|&(n, _, r)| (n, r))
        .chain(FIXED_RANGES.iter().copied())
        .find(|(n, _)| *n == name)
        .map(|(_, r)| r)
}

/// The YAML value of a ROS parameter value (how a params file would write it).
pub fn yaml_of(v: &ParameterValue) -> Value {
    use ParameterValue as P;
    let seq = |items: Vec<Value>| Value::Sequence(items);
    match v {
        P::NotSet => Value::Null,
        P::Boolean(b) => Value::Bool(*b),
        P::Integer(i) => Value::from(*i),
        P::Double(d) => Value::from(*d),
        P::String(s) => Value::String(s.clone()),
        P::ByteArray(a) => seq(a.iter().map(|&b| Value::from(b)).collect()),
        P::BooleanArray(a) => seq(a.iter().map(|&b| Value::Bool(b)).collect()),
        P::IntegerArray(a) => seq(a.iter().map(|&i| Value::from(i)).collect()),
        P::DoubleArray(a) => seq(a.iter().map(|&d| Value::from(d)).collect()),
        P::StringArray(a) => seq(a.iter().map(|s| Value::String(s.clone())).collect()),
    }
}

/// `params` with every parameter that has a floating-point range holding a float: a
/// whole number given at start (`-p map_publish_rate_hz:=2`) would otherwise be declared an
/// integer, and a later `ros2 param set` to 2.5 refused for its type.
pub fn floats_as_floats(mut params: Params) -> Params {
    let ints: Vec<(String, f64)> = params
        .iter()
        .filter(|(k, _, _)| matches!(range_of(k), Some(Range::Float(..))))
        .filter_map(|(k, v, _)| Some((k.to_owned(), v.as_i64()? as f64)))
        .collect();
    for (key, value) in ints {
        let origin = params.origin(&key).cloned().unwrap_or(ParamOrigin::Default);
        // The key exists and a float is a valid value of it.
        let _ = params.set(&key, Value::from(value), origin);
    }
    params
}

/// The parameter set in force and the settings it gives.
pub struct RuntimeParams {
    params: Params,
    settings: SlamNodeSettings,
    /// Settings accepted since the node last took them.
    changed: Option<SlamNodeSettings>,
}

impl RuntimeParams {
    /// The set the node started with (from [`super::resolve_settings`]).
    pub fn new(params: Params, settings: SlamNodeSettings) -> RuntimeParams {
        RuntimeParams {
            params,
            settings,
            changed: None,
        }
    }

    /// The settings in force.
    pub fn settings(&self) -> &SlamNodeSettings {
        &self.settings
    }

    /// The settings accepted since the last call, if any.
    pub fn take_changed(&mut self) -> Option<SlamNodeSettings> {
        self.changed.take()
    }
}

impl ParamHandler for RuntimeParams {
    fn describe(&self, name: &str, value: &ParameterValue) -> Option<rcl::ParameterDescriptor> {
        self.params.get(name)?;
        let runtime = RUNTIME.iter().find(|(n, _, _)| *n == name);
        let description = match runtime {
            Some((_, what, _)) => format!("{what}; can change at run time"),
            None => format!(
                "slam_node parameter `{name}` (see the README's parameter table); set at \
                 start only (params file or -p)"
            ),
        };
        let (mut floating_point_range, mut integer_range) = (Vec::new(), Vec::new());
        match range_of(name) {
            Some(Range::Float(from_value, to_value)) => {
                floating_point_range.push(rcl::FloatingPointRange {
                    from_value,
                    to_value,
                    step: 0.0,
                })
            }
            Some(Range::Int(from_value, to_value)) => integer_range.push(rcl::IntegerRange {
                from_value,
                to_value,
                step: 0,
            }),
            None => {}
        }
        Some(rcl::ParameterDescriptor {
            name: name.to_owned(),
            r#type: rcl::ParameterValue::from(value.clone()).r#type,
            description,
            additional_constraints: String::new(),
            read_only: runtime.is_none(),
            dynamic_typing: false,
            floating_point_range,
            integer_range,
        })
    }

    fn set(&mut self, changes: &[(String, ParameterValue)]) -> Result<(), String> {
        let mut candidate = self.params.clone();
        for (name, value) in changes {
            if self.params.get(name).is_none() {
                return Err(format!("slam_node has no parameter `{name}`"));
            }
            if !is_runtime(name) {
                let safe: Vec<&str> = RUNTIME.iter().map(|(n, _, _)| *n).collect();
                return Err(format!(
                    "`{name}` is read-only at run time (those that can change: {}); \
                     restart the node with `--ros-args -p {name}:=VALUE` to change it",
                    safe.join(", ")
                ));
            }
            candidate
                .set(
                    name,
                    yaml_of(value),
                    ParamOrigin::Other("set at run time".into()),
                )
                .map_err(|e| e.to_string())?;
        }
        let (settings, params) = settings_from_params(candidate).map_err(|e| e.to_string())?;
        self.params = params;
        self.settings = settings.clone();
        self.changed = Some(settings);
        Ok(())
    }
}

#[cfg(test)]
mod tests;
