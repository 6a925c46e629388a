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

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, MapAccess, Visitor};
use serde::Serialize;
use serde_yaml_ng::{Mapping, Value};

use super::ros_args::{check_param_name, RosArgs};

/// Where a parameter value came from.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum ParamOrigin {
    /// The node's built-in defaults.
    Default,
    /// A `--params-file`.
    File(PathBuf),
    /// A `-p` override.
    CommandLine,
    /// Anything else, described by the caller.
    Other(String),
}

impl fmt::Display for ParamOrigin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamOrigin::Default => f.write_str("the node defaults"),
            ParamOrigin::File(p) => write!(f, "params file `{}`", p.display()),
            ParamOrigin::CommandLine => f.write_str("the command line (-p)"),
            ParamOrigin::Other(s) => f.write_str(s),
        }
    }
}

fn origins_text(origins: &[ParamOrigin]) -> String {
    match origins {
        [] => "no source".to_owned(),
        [one] => one.to_string(),
        many => many
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// A parameter problem; every variant says which key and which source.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// A params file could not be read.
    #[error("cannot read params file `{}`: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A params file is not valid YAML.
    #[error("{origin} is not valid YAML: {message}")]
    Yaml {
        /// Where the text came from.
        origin: ParamOrigin,
        /// serde_yaml_ng's message (with line and column).
        message: String,
    },
    /// A params file is YAML but not in the `node: ros__parameters: {...}` layout.
    #[error("{origin}: {reason}")]
    Layout {
        /// Where the text came from.
        origin: ParamOrigin,
        /// What is wrong, naming the key.
        reason: String,
    },
    /// A bad parameter name.
    #[error("invalid parameter name from {origin}: {reason}")]
    BadName {
        /// Where it came from.
        origin: ParamOrigin,
        /// What is wrong.
        reason: String,
    },
    /// One source makes `key` a value while another makes it a group of parameters.
    #[error(
        "parameter `{key}` from {origin} is a single value, but `{group_key}` from \
         {group_origin} makes `{key}` a group of parameters"
    )]
    Conflict {
        /// The key holding a value.
        key: String,
        /// Where that value came from.
        origin: ParamOrigin,
        /// A key under it.
        group_key: String,
        /// Where that one came from.
        group_origin: ParamOrigin,
    },
    /// The defaults could not be turned into parameters.
    #[error("cannot turn the node defaults into parameters: {0}")]
    Defaults(String),
    /// A parameter the config does not know (`deny_unknown_fields`).
    #[error(
        "unknown parameter `{key}` (set in {}): {message}",
        origins_text(origins)
    )]
    Unknown {
        /// Full dotted key.
        key: String,
        /// The sources that set it (or keys under it).
        origins: Vec<ParamOrigin>,
        /// serde's message, listing the expected names.
        message: String,
    },
    /// A parameter value (or group) that does not fit the config type.
    #[error("{}: {message}", invalid_subject(key, origins))]
    Invalid {
        /// Full dotted key; empty for the top level.
        key: String,
        /// The sources that set it (empty when nothing did, e.g. a missing field).
        origins: Vec<ParamOrigin>,
        /// serde's message.
        message: String,
    },
}

fn invalid_subject(key: &str, origins: &[ParamOrigin]) -> String {
    let what = if key.is_empty() {
        "parameters (top level)".to_owned()
    } else {
        format!("parameter `{key}`")
    };
    if origins.is_empty() {
        what
    } else {
        format!("{what} (set in {})", origins_text(origins))
    }
}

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

/// Does a params-file node key (`/**`, `slam_node`, `/r1/*`, `/**/slam_*`) select the node
/// with fully qualified name `fqn`? Relative keys get a leading `/`, as in rcl.
pub fn node_pattern_matches(pattern: &str, fqn: &str) -> bool {
    fn glob(p: &[u8], s: &[u8]) -> bool {
        match p.split_first() {
            None => s.is_empty(),
            Some((b'*', rest)) => (0..=s.len()).any(|i| glob(rest, &s[i..])),
            Some((c, rest)) => s.first() == Some(c) && glob(rest, &s[1..]),
        }
    }
    fn tokens(p: &[&str], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((&"**", rest)) => (0..=n.len()).any(|i| tokens(rest, &n[i..])),
            Some((t, rest)) => {
                !n.is_empty() && glob(t.as_bytes(), n[0].as_bytes()) && tokens(rest, &n[1..])
            }
        }
    }
    let p: Vec<&str> = pattern.split('/').filter(|t| !t.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|t| !t.is_empty()).collect();
    tokens(&p, &n)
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

    /// Applies the sections of a ROS 2 parameters YAML text that select `node_fqn`.
    /// Returns how many sections matched.
    pub fn merge_yaml_str(
        &mut self,
        text: &str,
        origin: ParamOrigin,
        node_fqn: &str,
    ) -> Result<usize, ParamError> {
        let doc: Value = serde_yaml_ng::from_str(text).map_err(|e| ParamError::Yaml {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        let map = match doc {
            Value::Null => return Ok(0),
            Value::Mapping(m) => m,
            other => {
                return Err(ParamError::Layout {
                    origin,
                    reason: format!(
                        "the top level must map node names to `ros__parameters`, found {}",
                        type_name(&other)
                    ),
                })
            }
        };
        let mut matched = 0;
        self.walk_sections(&map, &mut Vec::new(), &origin, node_fqn, &mut matched)?;
        Ok(matched)
    }

    fn walk_sections(
        &mut self,
        map: &Mapping,
        path: &mut Vec<String>,
        origin: &ParamOrigin,
        node_fqn: &str,
        matched: &mut usize,
    ) -> Result<(), ParamError> {
        for (k, v) in map {
            let here = format!("/{}", path.join("/"));
            let Some(k) = k.as_str() else {
                return Err(ParamError::Layout {
                    origin: origin.clone(),
                    reason: format!("a node key under `{here}` is not a string: {k:?}"),
                });
            };
            if k == "ros__parameters" {
                let pattern = here;
                match v {
                    Value::Null => {}
                    Value::Mapping(params) => {
                        if node_pattern_matches(&pattern, node_fqn) {
                            *matched += 1;
                            self.set("", Value::Mapping(params.clone()), origin.clone())?;
                        }
                    }
                    other => {
                        return Err(ParamError::Layout {
                            origin: origin.clone(),
                            reason: format!(
                                "`ros__parameters` of `{pattern}` must be a mapping, found {}",
                                type_name(other)
                            ),
                        })
                    }
                }
                continue;
            }
            let Value::Mapping(inner) = v else {
                return Err(ParamError::Layout {
                    origin: origin.clone(),
                    reason: format!(
                        "expected `ros__parameters:` (or a nested node/namespace mapping) under \
                         `{}`, found {} — parameters must be inside `<node>: ros__parameters:`",
                        node_path(path, k),
                        type_name(v)
                    ),
                });
            };
            let pushed: Vec<String> = k
                .split('/')
                .filter(|t| !t.is_empty())
                .map(str::to_owned)
                .collect();
            let n = pushed.len();
            path.extend(pushed);
            self.walk_sections(inner, path, origin, node_fqn, matched)?;
            path.truncate(path.len() - n);
        }
        Ok(())
    }

    /// Reads `path` and applies it like [`Params::merge_yaml_str`].
    pub fn merge_yaml_file(&mut self, path: &Path, node_fqn: &str) -> Result<usize, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
            path: path.to_owned(),
            source,
        })?;
        self.merge_yaml_str(&text, ParamOrigin::File(path.to_owned()), node_fqn)
    }

    /// Applies `--params-file`s (in order), then the `-p` overrides that apply to `node_fqn`
    /// (global and node-specific, in command-line order).
    pub fn merge_ros_args(&mut self, args: &RosArgs, node_fqn: &str) -> Result<(), ParamError> {
        for file in &args.params_files {
            self.merge_yaml_file(file, node_fqn)?;
        }
        // The parsed form keeps global and node-specific overrides apart, so globals go
        // first and node-specific ones after them (rclcpp likewise applies the `/**` entry
        // before the node's own); within each list, command-line order.
        for (name, value) in &args.params {
            self.set(name, value.clone(), ParamOrigin::CommandLine)?;
        }
        for p in &args.node_params {
            if node_pattern_matches(&p.node, node_fqn) {
                self.set(&p.name, p.value.clone(), ParamOrigin::CommandLine)?;
            }
        }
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

    /// The nested YAML value (`{a: {b: {c: v}}}`).
    pub fn to_nested_value(&self) -> Value {
        rebuild(&self.tree())
    }

    fn tree(&self) -> Tree<'_> {
        let mut root = Tree::Group(BTreeMap::new());
        for (key, entry) in &self.entries {
            let mut node = &mut root;
            let mut parts = key.split('.').peekable();
            while let Some(part) = parts.next() {
                let Tree::Group(children) = node else {
                    unreachable!("insert_leaf keeps values and groups apart")
                };
                if parts.peek().is_none() {
                    children.insert(part, Tree::Leaf(entry));
                    break;
                }
                node = children
                    .entry(part)
                    .or_insert_with(|| Tree::Group(BTreeMap::new()));
            }
        }
        root
    }

    fn origins_under(&self, key: &str) -> Vec<ParamOrigin> {
        let prefix = format!("{key}.");
        let mut out: Vec<ParamOrigin> = self
            .entries
            .iter()
            .filter(|(k, _)| key.is_empty() || *k == key || k.starts_with(&prefix))
            .map(|(_, e)| e.origin.clone())
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// Deserializes the merged parameters into the node's config type.
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ParamError> {
        let tree = self.tree();
        T::deserialize(TreeDe {
            tree: &tree,
            path: String::new(),
        })
        .map_err(|e| {
            let key = e.path.unwrap_or_default();
            let origins = self.origins_under(&key);
            if e.unknown {
                ParamError::Unknown {
                    key,
                    origins,
                    message: e.msg,
                }
            } else {
                ParamError::Invalid {
                    key,
                    origins: if e.missing { Vec::new() } else { origins },
                    message: e.msg,
                }
            }
        })
    }

    /// Declares every parameter on a ros2-client `NodeOptions` so `ros2 param list/get` show
    /// them. It is a read-only mirror: a set action rejects later changes (e.g. from
    /// `ros2 param set`) with a message saying to restart with `-p` instead. Values ROS 2
    /// cannot represent (mixed lists, null) are skipped, and `use_sim_time` only when it is
    /// a boolean (ros2-client handles it itself, without the set action).
    ///
    /// Call it before [`Params::take`]-ing `use_sim_time` so that it is declared too.
    pub fn declare_on(&self, mut options: ros2_client::NodeOptions) -> ros2_client::NodeOptions {
        for (key, entry) in &self.entries {
            if let Some(v) = to_parameter_value(&entry.value) {
                if key == "use_sim_time" && !matches!(v, ros2_client::ParameterValue::Boolean(_)) {
                    continue;
                }
                options = options.declare_parameter(key, v);
            }
        }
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

fn node_path(path: &[String], k: &str) -> String {
    let mut all: Vec<&str> = path.iter().map(String::as_str).collect();
    all.push(k);
    all.join("/")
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

// ---------------------------------------------------------------------------------------
// A serde Deserializer over the rebuilt tree that remembers the key of every value.

enum Tree<'a> {
    Leaf(&'a Entry),
    Group(BTreeMap<&'a str, Tree<'a>>),
}

#[derive(Debug)]
struct DeErr {
    msg: String,
    path: Option<String>,
    unknown: bool,
    missing: bool,
}

impl DeErr {
    fn at(mut self, path: &str) -> Self {
        if self.path.is_none() {
            self.path = Some(path.to_owned());
        }
        self
    }
}

impl fmt::Display for DeErr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.msg)
    }
}

impl std::error::Error for DeErr {}

impl de::Error for DeErr {
    fn custom<M: fmt::Display>(msg: M) -> Self {
        DeErr {
            msg: msg.to_string(),
            path: None,
            unknown: false,
            missing: false,
        }
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        let msg = if expected.is_empty() {
            format!("unknown field `{field}`, there are no fields")
        } else {
            format!(
                "unknown field `{field}`, expected one of {}",
                expected
                    .iter()
                    .map(|f| format!("`{f}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        DeErr {
            unknown: true,
            ..<DeErr as de::Error>::custom(msg)
        }
    }

    fn missing_field(field: &'static str) -> Self {
        DeErr {
            missing: true,
            ..<DeErr as de::Error>::custom(format!("missing parameter `{field}`"))
        }
    }
}

struct TreeDe<'t, 'a> {
    tree: &'t Tree<'a>,
    path: String,
}

impl<'t, 'a> TreeDe<'t, 'a> {
    fn leaf_err(&self, e: serde_yaml_ng::Error) -> DeErr {
        <DeErr as de::Error>::custom(e).at(&self.path)
    }

    fn group<'de, V: Visitor<'de>>(
        self,
        children: &'t BTreeMap<&'a str, Tree<'a>>,
        visitor: V,
    ) -> Result<V::Value, DeErr> {
        let path = self.path.clone();
        visitor
            .visit_map(GroupAccess {
                iter: children.iter(),
                pending: None,
                path: &self.path,
            })
            .map_err(|e| {
                if e.missing && e.path.is_none() {
                    let mut e = e.at(&path);
                    // Name the full key of the missing field.
                    if let Some(field) = e
                        .msg
                        .strip_prefix("missing parameter `")
                        .and_then(|s| s.strip_suffix('`'))
                    {
                        e.msg = format!("missing parameter `{}`", join(&path, field));
                    }
                    e
                } else {
                    e.at(&path)
                }
            })
    }
}

macro_rules! forward_to_leaf_or_group {
    ($($method:ident($($arg:ident: $ty:ty),*);)*) => {
        $(
            fn $method<V: Visitor<'de>>(self, $($arg: $ty,)* visitor: V) -> Result<V::Value, DeErr> {
                match self.tree {
                    Tree::Leaf(entry) => entry
                        .value
                        .clone()
                        .$method($($arg,)* visitor)
                        .map_err(|e| self.leaf_err(e)),
                    Tree::Group(children) => self.group(children, visitor),
                }
            }
        )*
    };
}

impl<'de, 't, 'a> de::Deserializer<'de> for TreeDe<'t, 'a> {
    type Error = DeErr;

    forward_to_leaf_or_group! {
        deserialize_any();
        deserialize_bool();
        deserialize_i8();
        deserialize_i16();
        deserialize_i32();
        deserialize_i64();
        deserialize_i128();
        deserialize_u8();
        deserialize_u16();
        deserialize_u32();
        deserialize_u64();
        deserialize_u128();
        deserialize_f32();
        deserialize_f64();
        deserialize_char();
        deserialize_str();
        deserialize_string();
        deserialize_bytes();
        deserialize_byte_buf();
        deserialize_unit();
        deserialize_unit_struct(name: &'static str);
        deserialize_seq();
        deserialize_tuple(len: usize);
        deserialize_tuple_struct(name: &'static str, len: usize);
        deserialize_map();
        deserialize_struct(name: &'static str, fields: &'static [&'static str]);
        deserialize_identifier();
        deserialize_ignored_any();
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeErr> {
        match self.tree {
            Tree::Leaf(entry) => entry
                .value
                .clone()
                .deserialize_option(visitor)
                .map_err(|e| self.leaf_err(e)),
            Tree::Group(_) => visitor.visit_some(self),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeErr> {
        match self.tree {
            Tree::Leaf(entry) => entry
                .value
                .clone()
                .deserialize_newtype_struct(name, visitor)
                .map_err(|e| self.leaf_err(e)),
            Tree::Group(_) => visitor.visit_newtype_struct(self),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeErr> {
        let value = match self.tree {
            Tree::Leaf(entry) => entry.value.clone(),
            // `{variant: {...}}` written as a group: hand the subtree to serde_yaml_ng.
            Tree::Group(_) => rebuild(self.tree),
        };
        value
            .deserialize_enum(name, variants, visitor)
            .map_err(|e| self.leaf_err(e))
    }
}

fn rebuild(tree: &Tree<'_>) -> Value {
    match tree {
        Tree::Leaf(e) => e.value.clone(),
        Tree::Group(children) => Value::Mapping(
            children
                .iter()
                .map(|(k, t)| (Value::String((*k).to_owned()), rebuild(t)))
                .collect(),
        ),
    }
}

struct GroupAccess<'t, 'a, 'p> {
    iter: std::collections::btree_map::Iter<'t, &'a str, Tree<'a>>,
    pending: Option<(&'a str, &'t Tree<'a>)>,
    path: &'p str,
}

impl<'de, 't, 'a, 'p> MapAccess<'de> for GroupAccess<'t, 'a, 'p> {
    type Error = DeErr;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeErr> {
        let Some((key, tree)) = self.iter.next() else {
            return Ok(None);
        };
        self.pending = Some((key, tree));
        let key_de: de::value::StrDeserializer<'_, DeErr> = (*key).into_deserializer();
        seed.deserialize(key_de)
            .map(Some)
            .map_err(|e| e.at(&join(self.path, key)))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeErr> {
        let (key, tree) = self
            .pending
            .take()
            .ok_or_else(|| <DeErr as de::Error>::custom("value requested before key"))?;
        let path = join(self.path, key);
        seed.deserialize(TreeDe {
            tree,
            path: path.clone(),
        })
        .map_err(|e| e.at(&path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Noise {
        range_m: f64,
        bearing_rad: f64,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Model {
        Velocity,
        Odometry,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Config {
        rate_hz: f64,
        model: Model,
        noise: Noise,
        frames: Vec<String>,
        seed: Option<u64>,
        extra: Option<Noise>,
    }

    fn defaults() -> Config {
        Config {
            rate_hz: 10.0,
            model: Model::Velocity,
            noise: Noise {
                range_m: 0.1,
                bearing_rad: 0.01,
            },
            frames: vec!["map".into(), "odom".into()],
            seed: None,
            extra: None,
        }
    }

    fn file(name: &str) -> ParamOrigin {
        ParamOrigin::File(PathBuf::from(name))
    }

    #[test]
    fn defaults_round_trip() {
        let p = Params::from_defaults(&defaults()).unwrap();
        assert_eq!(p.get("noise.range_m").and_then(Value::as_f64), Some(0.1));
        assert_eq!(p.origin("rate_hz"), Some(&ParamOrigin::Default));
        let c: Config = p.deserialize().unwrap();
        assert_eq!(c, defaults());
    }

    #[test]
    fn merge_order_defaults_files_overrides() {
        let mut p = Params::from_defaults(&defaults()).unwrap();
        let a = "/**:\n  ros__parameters:\n    rate_hz: 20.0\n    noise: {range_m: 0.2}\n";
        let b = "slam_node:\n  ros__parameters:\n    rate_hz: 30\n    model: odometry\n";
        assert_eq!(
            p.merge_yaml_str(a, file("a.yaml"), "/slam_node").unwrap(),
            1
        );
        assert_eq!(
            p.merge_yaml_str(b, file("b.yaml"), "/slam_node").unwrap(),
            1
        );
        let args = RosArgs::parse([
            "--ros-args",
            "-p",
            "noise.bearing_rad:=0.5",
            "-p",
            "slam_node:seed:=7",
            "-p",
            "other:rate_hz:=99.0",
        ])
        .unwrap();
        p.merge_ros_args(&args, "/slam_node").unwrap();
        assert_eq!(p.origin("rate_hz"), Some(&file("b.yaml")));
        assert_eq!(p.origin("noise.range_m"), Some(&file("a.yaml")));
        assert_eq!(
            p.origin("noise.bearing_rad"),
            Some(&ParamOrigin::CommandLine)
        );
        let c: Config = p.deserialize().unwrap();
        assert_eq!(c.rate_hz, 30.0, "integer in YAML is fine for an f64");
        assert_eq!(c.model, Model::Odometry);
        assert_eq!(
            c.noise,
            Noise {
                range_m: 0.2,
                bearing_rad: 0.5
            }
        );
        assert_eq!(c.seed, Some(7));
        assert_eq!(c.frames, vec!["map", "odom"]);
    }

    #[test]
    fn section_selection_and_wildcards() {
        let text = r#"
/**:
  ros__parameters: {a: 1}
slam_node:
  ros__parameters: {b: 1}
/robot1/slam_node:
  ros__parameters: {c: 1}
robot1:
  slam_node:
    ros__parameters: {d: 1}
/robot1/*:
  ros__parameters: {e: 1}
/**/slam_*:
  ros__parameters: {f: 1}
/robot2/slam_node:
  ros__parameters: {g: 1}
"#;
        let mut p = Params::new();
        assert_eq!(
            p.merge_yaml_str(text, file("x"), "/robot1/slam_node")
                .unwrap(),
            5
        );
        let keys: Vec<&str> = p.iter().map(|(k, _, _)| k).collect();
        assert_eq!(keys, vec!["a", "c", "d", "e", "f"]);
        let mut root = Params::new();
        root.merge_yaml_str(text, file("x"), "/slam_node").unwrap();
        let keys: Vec<&str> = root.iter().map(|(k, _, _)| k).collect();
        assert_eq!(keys, vec!["a", "b", "f"]);
        assert!(node_pattern_matches("/**", "/"));
        assert!(!node_pattern_matches("/*", "/a/b"));
    }

    #[test]
    fn later_sections_override_earlier_ones_in_a_file() {
        let text = "slam_node:\n  ros__parameters: {x: 1}\n/**:\n  ros__parameters: {x: 2}\n";
        let mut p = Params::new();
        p.merge_yaml_str(text, file("x"), "/slam_node").unwrap();
        assert_eq!(p.get("x").and_then(Value::as_i64), Some(2));
    }

    #[test]
    fn dotted_keys_equal_nested() {
        let mut p = Params::new();
        p.merge_yaml_str(
            "/**:\n  ros__parameters:\n    noise.range_m: 1.0\n    noise:\n      bearing_rad: 2.0\n",
            file("x"),
            "/n",
        )
        .unwrap();
        assert_eq!(p.get("noise.range_m").and_then(Value::as_f64), Some(1.0));
        assert_eq!(
            p.get("noise.bearing_rad").and_then(Value::as_f64),
            Some(2.0)
        );
        assert_eq!(
            serde_yaml_ng::to_string(&p.to_nested_value()).unwrap(),
            "noise:\n  bearing_rad: 2.0\n  range_m: 1.0\n"
        );
    }

    #[test]
    fn unknown_parameter_names_key_and_file() {
        let mut p = Params::from_defaults(&defaults()).unwrap();
        p.merge_yaml_str(
            "/**:\n  ros__parameters:\n    noise: {rnage_m: 0.3}\n",
            file("cfg/slam.yaml"),
            "/slam_node",
        )
        .unwrap();
        let e = p.deserialize::<Config>().unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, ParamError::Unknown { ref key, .. } if key == "noise.rnage_m"),
            "{msg}"
        );
        assert!(msg.contains("unknown parameter `noise.rnage_m`"), "{msg}");
        assert!(msg.contains("cfg/slam.yaml"), "{msg}");
        assert!(msg.contains("`range_m`, `bearing_rad`"), "{msg}");

        let mut p = Params::from_defaults(&defaults()).unwrap();
        p.set("typo_group.x", Value::Bool(true), ParamOrigin::CommandLine)
            .unwrap();
        let msg = p.deserialize::<Config>().unwrap_err().to_string();
        assert!(msg.contains("unknown parameter `typo_group`"), "{msg}");
        assert!(msg.contains("command line"), "{msg}");
    }

    #[test]
    fn type_errors_name_key_and_file() {
        let mut p = Params::from_defaults(&defaults()).unwrap();
        p.merge_yaml_str(
            "/**:\n  ros__parameters:\n    noise: {bearing_rad: fast}\n",
            file("b.yaml"),
            "/n",
        )
        .unwrap();
        let e = p.deserialize::<Config>().unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("parameter `noise.bearing_rad` (set in params file `b.yaml`)"),
            "{msg}"
        );
        assert!(msg.contains("invalid type"), "{msg}");

        let mut p = Params::from_defaults(&defaults()).unwrap();
        p.set("model", Value::String("warp".into()), file("c.yaml"))
            .unwrap();
        let msg = p.deserialize::<Config>().unwrap_err().to_string();
        assert!(
            msg.contains("parameter `model` (set in params file `c.yaml`)"),
            "{msg}"
        );
        assert!(msg.contains("warp"), "{msg}");
    }

    #[test]
    fn missing_parameters_are_named() {
        let mut p = Params::new();
        p.set("rate_hz", 5.0.into(), ParamOrigin::CommandLine)
            .unwrap();
        p.set("model", "velocity".into(), ParamOrigin::CommandLine)
            .unwrap();
        p.set("noise.range_m", 1.0.into(), ParamOrigin::CommandLine)
            .unwrap();
        let msg = p.deserialize::<Config>().unwrap_err().to_string();
        assert!(
            msg.contains("missing parameter `noise.bearing_rad`"),
            "{msg}"
        );
    }

    #[test]
    fn option_struct_group_replaces_null_default() {
        let mut p = Params::from_defaults(&defaults()).unwrap();
        assert_eq!(p.get("extra"), Some(&Value::Null));
        p.set("extra.range_m", 1.0.into(), ParamOrigin::CommandLine)
            .unwrap();
        p.set("extra.bearing_rad", 2.0.into(), ParamOrigin::CommandLine)
            .unwrap();
        let c: Config = p.deserialize().unwrap();
        assert_eq!(
            c.extra,
            Some(Noise {
                range_m: 1.0,
                bearing_rad: 2.0
            })
        );
    }

    #[test]
    fn conflicts_are_reported() {
        let mut p = Params::from_defaults(&defaults()).unwrap();
        let e = p.set("rate_hz.sub", 1.into(), file("f.yaml")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("`rate_hz` from the node defaults is a single value"),
            "{msg}"
        );
        assert!(
            msg.contains("`rate_hz.sub` from params file `f.yaml`"),
            "{msg}"
        );
        let e = p
            .set("noise", 1.into(), ParamOrigin::CommandLine)
            .unwrap_err();
        assert!(matches!(e, ParamError::Conflict { ref key, .. } if key == "noise"));
    }

    #[test]
    fn layout_and_yaml_errors_name_the_file() {
        let mut p = Params::new();
        let e = p
            .merge_yaml_str("rate_hz: 3\n", file("flat.yaml"), "/n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("flat.yaml") && e.contains("ros__parameters"),
            "{e}"
        );
        let e = p
            .merge_yaml_str("n:\n  ros__parameters: [1]\n", file("l.yaml"), "/n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`ros__parameters` of `/n` must be a mapping"),
            "{e}"
        );
        let e = p
            .merge_yaml_str("a: [1\n", file("bad.yaml"), "/n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.yaml") && e.contains("line"), "{e}");
        let e = p
            .merge_yaml_file(Path::new("/nonexistent/params.yaml"), "/n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/params.yaml"), "{e}");
        assert_eq!(p.merge_yaml_str("", file("empty"), "/n").unwrap(), 0);
    }

    #[test]
    fn load_params_from_files_and_args() {
        let dir = std::env::temp_dir().join(format!("ekf_params_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f1 = dir.join("one.yaml");
        let f2 = dir.join("two.yaml");
        std::fs::write(
            &f1,
            "/**:\n  ros__parameters:\n    rate_hz: 1.0\n    use_sim_time: true\n",
        )
        .unwrap();
        std::fs::write(&f2, "/r/slam:\n  ros__parameters:\n    rate_hz: 2.0\n").unwrap();
        let args = RosArgs::parse([
            "--ros-args".to_owned(),
            "--params-file".to_owned(),
            f1.display().to_string(),
            "--params-file".to_owned(),
            f2.display().to_string(),
            "-p".to_owned(),
            "frames:=[a]".to_owned(),
        ])
        .unwrap();
        let mut p = load_params(&defaults(), &args, "/r/slam").unwrap();
        assert_eq!(p.take_as::<bool>("use_sim_time").unwrap(), Some(true));
        assert_eq!(p.take_as::<bool>("use_sim_time").unwrap(), None);
        let c: Config = p.deserialize().unwrap();
        assert_eq!(c.rate_hz, 2.0);
        assert_eq!(c.frames, vec!["a"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn ros_parameter_values() {
        use ros2_client::ParameterValue as P;
        assert_eq!(
            to_parameter_value(&Value::Bool(true)),
            Some(P::Boolean(true))
        );
        assert_eq!(to_parameter_value(&3.into()), Some(P::Integer(3)));
        assert_eq!(to_parameter_value(&2.5.into()), Some(P::Double(2.5)));
        let list: Value = serde_yaml_ng::from_str("[1.0, 2.0]").unwrap();
        assert_eq!(
            to_parameter_value(&list),
            Some(P::DoubleArray(vec![1.0, 2.0]))
        );
        let mixed: Value = serde_yaml_ng::from_str("[1, a]").unwrap();
        assert_eq!(to_parameter_value(&mixed), None);
        assert_eq!(to_parameter_value(&Value::Null), None);
    }
}
