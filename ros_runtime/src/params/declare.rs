//! The parameters as ROS 2 parameters of a ros2-client node, so that `ros2 param list/get`
//! show them.

use serde_yaml_ng::Value;

use super::Params;

impl Params {
    /// Declares every parameter on a ros2-client `NodeOptions` so `ros2 param list/get` show
    /// them. It is a read-only mirror: a set action rejects later changes (e.g. from
    /// `ros2 param set`) with a message saying to restart with `-p` instead. Values ROS 2
    /// cannot represent (mixed lists, null) are skipped, and `use_sim_time` only when it is
    /// a boolean (ros2-client handles it itself, without the set action).
    ///
    /// Call it before [`Params::take`]-ing `use_sim_time` so that it is declared too.
    pub fn declare_on(&self, options: ros2_client::NodeOptions) -> ros2_client::NodeOptions {
        let options = self.declare_values(options);
        let seen = std::sync::Mutex::new(std::collections::HashSet::<String>::new());
        options.parameter_set_action(Box::new(move |name, _value| {
            let mut seen = seen.lock().unwrap_or_else(|p| p.into_inner());
            if seen.insert(name.to_owned()) {
                Ok(()) // the initial value, applied when the node is created
            } else {
                Err(format!(
                    "parameter `{name}` is read-only at run time; restart the node with \
                     `--ros-args -p {name}:=VALUE` to change it"
                ))
            }
        }))
    }
}

impl Params {
    /// Declares the values that ROS 2 can represent (see [`Params::declare_on`]).
    pub(super) fn declare_values(
        &self,
        mut options: ros2_client::NodeOptions,
    ) -> ros2_client::NodeOptions {
        for (key, entry) in &self.entries {
            if let Some(v) = to_parameter_value(&entry.value) {
                if key == "use_sim_time" && !matches!(v, ros2_client::ParameterValue::Boolean(_)) {
                    continue;
                }
                options = options.declare_parameter(key, v);
            }
        }
        options
    }
}

/// Converts a YAML value to the ROS 2 parameter value it would be, if any.
pub fn to_parameter_value(v: &Value) -> Option<ros2_client::ParameterValue> {
    use ros2_client::ParameterValue as P;
    Some(match v {
        Value::Bool(b) => P::Boolean(*b),
        Value::Number(n) if n.is_i64() || n.is_u64() => P::Integer(n.as_i64()?),
        Value::Number(n) => P::Double(n.as_f64()?),
        Value::String(s) => P::String(s.clone()),
        Value::Sequence(items) if items.is_empty() => P::StringArray(Vec::new()),
        Value::Sequence(items) => match &items[0] {
            Value::Bool(_) => {
                P::BooleanArray(items.iter().map(Value::as_bool).collect::<Option<_>>()?)
            }
            Value::Number(n) if n.is_i64() || n.is_u64() => {
                P::IntegerArray(items.iter().map(Value::as_i64).collect::<Option<_>>()?)
            }
            Value::Number(_) => {
                P::DoubleArray(items.iter().map(Value::as_f64).collect::<Option<_>>()?)
            }
            Value::String(_) => P::StringArray(
                items
                    .iter()
                    .map(|i| i.as_str().map(str::to_owned))
                    .collect::<Option<_>>()?,
            ),
            _ => return None,
        },
        _ => return None,
    })
}
