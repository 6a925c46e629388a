//! ROS 2 parameters: defaults < `--params-file`s (in order) < `-p` overrides, flattened to
//! `"a.b.c" -> serde_yaml_ng::Value`, and deserialized into the node's typed config.
//!
//! Values are [`serde_yaml_ng::Value`]s: parameter files are YAML and rcl parses `-p` values
//! as YAML too, so nothing is lost converting between formats.
//!
//! # Parameter files
//!
//! The ROS 2 layout is understood:
//!
//! ```yaml
//! /**:                      # every node
//!   ros__parameters:
//!     use_sim_time: true
//! slam_node:                # the node /slam_node only (a relative key gets a leading `/`)
//!   ros__parameters:
//!     filter: {gate: 9.21}  # nested mappings flatten to `filter.gate`
//!     filter.chi2: 5.99     # dotted keys are the same thing
//! /robot1/slam_node:        # fully qualified
//!   ros__parameters: {}
//! robot2:                   # namespaces may also be nested mappings
//!   slam_node:
//!     ros__parameters: {}
//! ```
//!
//! Node keys may use the rcl wildcards `*` (exactly one name token, or part of one) and `**`
//! (any number of tokens). Matching sections are applied in file order, so a later section
//! overrides an earlier one. Lists are values, not groups.
//!
//! # Typed access
//!
//! [`Params::deserialize`] rebuilds the nested structure and runs `serde::Deserialize` on it,
//! tracking the key of every value: errors name the parameter (`filter.gate`), where its value
//! came from (defaults, which params file, or the command line) and, for config structs with
//! `#[serde(deny_unknown_fields)]`, which names were unknown.
//!
//! # Modules
//!
//! | module | job |
//! |---|---|
//! | this module | the merged, flat [`Params`] of one node and [`load_params`] |
//! | `error` | [`ParamOrigin`] (defaults, which file, `-p`) and [`ParamError`] |
//! | `files` | the sources: parameter files (node sections, wildcards) and `-p` overrides |
//! | `typed` | [`Params::deserialize`] into the node's config type, errors naming key and source |
//! | `declare` | the read-only `ros2 param` mirror on a ros2-client node ([`Params::declare_on`]) |

mod declare;
mod error;
mod files;
pub mod services;
mod typed;

use std::collections::BTreeMap;

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_yaml_ng::Value;

use crate::ros_args::{check_param_name, RosArgs};

pub use declare::to_parameter_value;
pub use error::{ParamError, ParamOrigin};
pub use files::node_pattern_matches;

#[derive(Debug, Clone, PartialEq)]
struct Entry {
    value: Value,
    origin: ParamOrigin,
}

/// Null and `{}` are placeholders: a later group of parameters may replace them (e.g. an
/// `Option<Struct>` default of `None`).
fn is_placeholder(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::Mapping(m) => m.is_empty(),
        _ => false,
    }
}

fn key_text(key: &Value) -> Option<String> {
    match key {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The merged, flat parameter set of one node.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params {
    entries: BTreeMap<String, Entry>,
}

impl Params {
    /// No parameters.
    pub fn new() -> Params {
        Params::default()
    }

    /// Flattens the serialized `defaults` (usually the node's `Config::default()`).
    pub fn from_defaults<T: Serialize>(defaults: &T) -> Result<Params, ParamError> {
        let value =
            serde_yaml_ng::to_value(defaults).map_err(|e| ParamError::Defaults(e.to_string()))?;
        let mut params = Params::new();
        match value {
            Value::Mapping(_) | Value::Null => params.set("", value, ParamOrigin::Default)?,
            other => {
                return Err(ParamError::Defaults(format!(
                    "expected a struct or map, got {}",
                    type_name(&other)
                )))
            }
        }
        Ok(params)
    }

    /// Sets `name` (dotted) to `value`. A non-empty mapping is flattened under `name`
    /// (`name` may be empty then). Later calls override earlier ones.
    pub fn set(&mut self, name: &str, value: Value, origin: ParamOrigin) -> Result<(), ParamError> {
        match value {
            Value::Mapping(map) if !map.is_empty() => {
                for (k, v) in map {
                    let Some(k) = key_text(&k) else {
                        return Err(ParamError::BadName {
                            origin,
                            reason: format!(
                                "a key under `{}` is not a string: {k:?}",
                                if name.is_empty() { "(top level)" } else { name }
                            ),
                        });
                    };
                    self.set(&join(name, &k), v, origin.clone())?;
                }
                Ok(())
            }
            Value::Mapping(_) | Value::Null if name.is_empty() => Ok(()),
            value => self.insert_leaf(name, value, origin),
        }
    }

    fn insert_leaf(
        &mut self,
        key: &str,
        value: Value,
        origin: ParamOrigin,
    ) -> Result<(), ParamError> {
        check_param_name(key).map_err(|reason| ParamError::BadName {
            origin: origin.clone(),
            reason,
        })?;
        // A value already stored at a parent key: replace placeholders, reject the rest.
        let mut parent = key;
        while let Some((p, _)) = parent.rsplit_once('.') {
            parent = p;
            if let Some(existing) = self.entries.get(parent) {
                if is_placeholder(&existing.value) {
                    self.entries.remove(parent);
                } else {
                    return Err(ParamError::Conflict {
                        key: parent.to_owned(),
                        origin: existing.origin.clone(),
                        group_key: key.to_owned(),
                        group_origin: origin,
                    });
                }
                break;
            }
        }
        // Keys already stored below this one.
        let prefix = format!("{key}.");
        if let Some((child, entry)) = self
            .entries
            .range(prefix.clone()..)
            .next()
            .filter(|(k, _)| k.starts_with(&prefix))
        {
            if is_placeholder(&value) {
                return Ok(()); // `{}`/null over an existing group changes nothing
            }
            return Err(ParamError::Conflict {
                key: key.to_owned(),
                origin,
                group_key: child.clone(),
                group_origin: entry.origin.clone(),
            });
        }
        self.entries.insert(key.to_owned(), Entry { value, origin });
        Ok(())
    }

    /// The value of a dotted key.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.entries.get(name).map(|e| &e.value)
    }

    /// Where a dotted key's value came from.
    pub fn origin(&self, name: &str) -> Option<&ParamOrigin> {
        self.entries.get(name).map(|e| &e.origin)
    }

    /// Removes a key (e.g. `use_sim_time`, which is not part of the node's own config).
    pub fn take(&mut self, name: &str) -> Option<(Value, ParamOrigin)> {
        self.entries.remove(name).map(|e| (e.value, e.origin))
    }

    /// Removes a key and deserializes it; `Ok(None)` when it is not set.
    pub fn take_as<T: DeserializeOwned>(&mut self, name: &str) -> Result<Option<T>, ParamError> {
        let Some((value, origin)) = self.take(name) else {
            return Ok(None);
        };
        serde_yaml_ng::from_value(value)
            .map(Some)
            .map_err(|e| ParamError::Invalid {
                key: name.to_owned(),
                origins: vec![origin],
                message: e.to_string(),
            })
    }

    /// Iterates `(key, value, origin)` in key order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Value, &ParamOrigin)> {
        self.entries
            .iter()
            .map(|(k, e)| (k.as_str(), &e.value, &e.origin))
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// No parameters at all?
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The flat map `"a.b.c" -> value`.
    pub fn to_flat_map(&self) -> BTreeMap<String, Value> {
        self.entries
            .iter()
            .map(|(k, e)| (k.clone(), e.value.clone()))
            .collect()
    }
}

/// Loads the parameters of node `node_fqn`: `defaults`, then the `--params-file`s, then the
/// `-p` overrides from `args`.
pub fn load_params<T: Serialize>(
    defaults: &T,
    args: &RosArgs,
    node_fqn: &str,
) -> Result<Params, ParamError> {
    let mut params = Params::from_defaults(defaults)?;
    params.merge_ros_args(args, node_fqn)?;
    Ok(params)
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Sequence(_) => "a list",
        Value::Mapping(_) => "a mapping",
        Value::Tagged(_) => "a tagged value",
    }
}

#[cfg(test)]
mod tests;
