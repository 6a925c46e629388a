//! The `.msg` definitions of every type this project publishes or records, and the complete
//! `ros2msg` text a bag carries for each.
//!
//! A bag reader that does not know a type (the `mcap` Python reader, Foxglove, `rosbags`
//! without a typestore) decodes it from the definition stored in the bag, so each schema must
//! hold the type's own `.msg` followed by every type it uses, recursively. The texts are the
//! official interface files (`definitions/README.md` says where each comes from); this
//! project's own `ekf_slam_msgs` are read from `msgs/msg/`, their one home.
//!
//! [`full_text`] assembles the schema exactly as rosbag2's `LocalMessageDefinitionSource`
//! does: the root text, then for each dependency not yet written, in sorted order and
//! depth first, a newline, a line of 80 `=`, a line `MSG: <name as written in the field>`, and
//! that type's text.

use std::collections::BTreeSet;

use crate::BagError;

/// One interface file: `package/msg/name` with its `.msg` text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MsgDefinition {
    /// ROS package, e.g. `"nav_msgs"`.
    pub package: &'static str,
    /// Type name inside the package, e.g. `"Odometry"`.
    pub name: &'static str,
    /// The `.msg` file, verbatim.
    pub text: &'static str,
}

impl MsgDefinition {
    /// The ROS 2 type name, e.g. `"nav_msgs/msg/Odometry"`.
    pub fn type_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }
}

macro_rules! official {
    ($pkg:literal, $name:literal) => {
        MsgDefinition {
            package: $pkg,
            name: $name,
            text: include_str!(concat!("../definitions/", $pkg, "/", $name, ".msg")),
        }
    };
}

macro_rules! ours {
    ($name:literal) => {
        MsgDefinition {
            package: "ekf_slam_msgs",
            name: $name,
            text: include_str!(concat!("../../msgs/msg/", $name, ".msg")),
        }
    };
}

/// Every definition this crate can write a schema for.
pub const DEFINITIONS: &[MsgDefinition] = &[
    official!("builtin_interfaces", "Duration"),
    official!("builtin_interfaces", "Time"),
    official!("diagnostic_msgs", "DiagnosticArray"),
    official!("diagnostic_msgs", "DiagnosticStatus"),
    official!("diagnostic_msgs", "KeyValue"),
    official!("geometry_msgs", "Point"),
    official!("geometry_msgs", "Pose"),
    official!("geometry_msgs", "PoseStamped"),
    official!("geometry_msgs", "PoseWithCovariance"),
    official!("geometry_msgs", "PoseWithCovarianceStamped"),
    official!("geometry_msgs", "Quaternion"),
    official!("geometry_msgs", "Transform"),
    official!("geometry_msgs", "TransformStamped"),
    official!("geometry_msgs", "Twist"),
    official!("geometry_msgs", "TwistWithCovariance"),
    official!("geometry_msgs", "Vector3"),
    official!("mrpt_msgs", "ObservationRangeBearing"),
    official!("mrpt_msgs", "SingleRangeBearingObservation"),
    official!("nav_msgs", "Odometry"),
    official!("nav_msgs", "Path"),
    official!("rcl_interfaces", "Log"),
    official!("rosgraph_msgs", "Clock"),
    official!("sensor_msgs", "CompressedImage"),
    official!("std_msgs", "ColorRGBA"),
    official!("std_msgs", "Header"),
    official!("tf2_msgs", "TFMessage"),
    official!("visualization_msgs", "Marker"),
    official!("visualization_msgs", "MarkerArray"),
    official!("visualization_msgs", "MeshFile"),
    official!("visualization_msgs", "UVCoordinate"),
    ours!("Associations"),
    ours!("EvaluationState"),
    ours!("SlamState"),
    ours!("UpdateDetails"),
];

/// Splits `pkg/msg/Name` or `pkg/Name` into `(pkg, Name)`.
pub fn split_type_name(type_name: &str) -> Option<(&str, &str)> {
    let mut parts = type_name.split('/');
    let (pkg, mid, last) = (parts.next()?, parts.next()?, parts.next());
    if parts.next().is_some() {
        return None;
    }
    let name = match last {
        Some(name) if mid == "msg" => name,
        Some(_) => return None,
        None => mid,
    };
    let ident =
        |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
    (ident(pkg) && ident(name)).then_some((pkg, name))
}

/// The canonical ROS 2 spelling `pkg/msg/Name` of `pkg/Name` or `pkg/msg/Name`.
pub fn normalize_type_name(type_name: &str) -> Option<String> {
    split_type_name(type_name).map(|(pkg, name)| format!("{pkg}/msg/{name}"))
}

/// The definition of `type_name` (`pkg/msg/Name` or `pkg/Name`), if this crate carries it.
pub fn definition(type_name: &str) -> Option<&'static MsgDefinition> {
    let (pkg, name) = split_type_name(type_name)?;
    DEFINITIONS
        .iter()
        .find(|d| d.package == pkg && d.name == name)
}

/// The complete `ros2msg` schema text of `type_name`, as rosbag2 writes it (see the module
/// documentation). Fails if the type or one of its dependencies is not carried.
pub fn full_text(type_name: &str) -> Result<String, BagError> {
    let root = definition(type_name).ok_or_else(|| BagError::UnknownType(type_name.into()))?;
    let mut seen = BTreeSet::new();
    let mut out = String::new();
    append_recursive(root, &mut seen, &mut out, MAX_DEPTH)?;
    Ok(out)
}

/// Nesting limit, as a guard against a cycle in hand-written definitions.
const MAX_DEPTH: usize = 50;

fn append_recursive(
    def: &MsgDefinition,
    seen: &mut BTreeSet<String>,
    out: &mut String,
    depth: usize,
) -> Result<(), BagError> {
    if depth == 0 {
        return Err(BagError::Definition(format!(
            "{}: nesting deeper than {MAX_DEPTH}",
            def.type_name()
        )));
    }
    out.push_str(def.text);
    for dep in dependencies(def.text, def.package) {
        if !seen.insert(dep.clone()) {
            continue;
        }
        let dep_def = definition(&dep).ok_or_else(|| {
            BagError::Definition(format!(
                "{} uses {dep}, which is not carried",
                def.type_name()
            ))
        })?;
        out.push('\n');
        out.push_str(DELIMITER);
        out.push_str("MSG: ");
        out.push_str(&dep);
        out.push('\n');
        append_recursive(dep_def, seen, out, depth - 1)?;
    }
    Ok(())
}

/// The line of 80 `=` that separates the definitions of one schema.
pub const DELIMITER: &str =
    "================================================================================\n";

/// Primitive `.msg` types (no definition of their own): rosbag2's list, plus `wstring`,
/// which that list lacks (no carried type uses it).
const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// Whether `base` (a field type without array or string bound) is a primitive.
pub(crate) fn is_primitive(base: &str) -> bool {
    PRIMITIVES.contains(&base)
}

/// The non-primitive types a `.msg` text refers to, as written (`std_msgs/Header`), with
/// types of the same package qualified by `package` (`UVCoordinate` in visualization_msgs
/// becomes `visualization_msgs/UVCoordinate`); sorted and without repeats.
pub fn dependencies(text: &str, package: &str) -> BTreeSet<String> {
    parse_lines(text)
        .filter(|line| !is_primitive(line.base))
        .map(|line| {
            if line.base.contains('/') {
                line.base.to_string()
            } else {
                format!("{package}/{}", line.base)
            }
        })
        .collect()
}

/// How a field repeats its element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Repeat {
    /// A single value.
    Single,
    /// `T[N]`.
    Fixed(u64),
    /// `T[<=N]`.
    Bounded(u64),
    /// `T[]`.
    Unbounded,
}

/// One field or constant line of a `.msg` text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Line<'a> {
    /// Element type without array suffix or string bound: `float64`, `std_msgs/Header`.
    pub base: &'a str,
    /// `N` of `string<=N` (bounded strings), else `None`.
    pub string_bound: Option<u64>,
    pub repeat: Repeat,
    pub name: &'a str,
    /// `TYPE NAME=VALUE` lines define constants, which are no part of the wire layout.
    pub constant: bool,
}

/// The field and constant lines of a `.msg` text, in order; comments and blank lines are
/// skipped. Lines that do not parse are skipped too: the texts are official files, and a
/// wrong layout would show in the type-hash and interop tests.
pub(crate) fn parse_lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.lines().filter_map(parse_line)
}

fn parse_line(line: &str) -> Option<Line<'_>> {
    let line = line.trim_start();
    if line.is_empty() || line.starts_with('#') {
        return None;
    }
    let (type_token, rest) = line.split_once(char::is_whitespace)?;
    let rest = rest.trim_start();
    let name_end = rest
        .find(|c: char| c.is_whitespace() || c == '=' || c == '#')
        .unwrap_or(rest.len());
    let name = &rest[..name_end];
    if name.is_empty() {
        return None;
    }
    let constant = rest[name_end..].trim_start().starts_with('=');
    let (elem, repeat) = match type_token.split_once('[') {
        None => (type_token, Repeat::Single),
        Some((elem, bracket)) => {
            let inner = bracket.strip_suffix(']')?;
            let repeat = if inner.is_empty() {
                Repeat::Unbounded
            } else if let Some(n) = inner.strip_prefix("<=") {
                Repeat::Bounded(n.parse().ok()?)
            } else {
                Repeat::Fixed(inner.parse().ok()?)
            };
            (elem, repeat)
        }
    };
    let (base, string_bound) = match elem.split_once("<=") {
        None => (elem, None),
        Some((base, n)) => (base, Some(n.parse().ok()?)),
    };
    let word = |s: &str, extra: u8| {
        !s.is_empty()
            && s.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == extra)
    };
    if !word(base, b'/') || !word(name, b'_') {
        return None;
    }
    Some(Line {
        base,
        string_bound,
        repeat,
        name,
        constant,
    })
}

#[cfg(test)]
mod tests;
