//! Parsing the `--ros-args` that `ros2 run` and `ros2 launch` pass, and applying remaps.
//!
//! Supported inside a `--ros-args ... [--]` section (several sections are allowed, as in rcl):
//!
//! | argument | meaning |
//! |---|---|
//! | `-r FROM:=TO`, `--remap FROM:=TO` | remap a topic/service name; `node:FROM:=TO` only for that node; `rostopic://` / `rosservice://` prefixes restrict the rule to topics or services |
//! | `-r __ns:=/x`, `-r __node:=name` (`__name` too) | namespace / node-name remaps, optionally `node:`-prefixed |
//! | `-p NAME:=VALUE`, `--param NAME:=VALUE` | parameter override; `node:NAME:=VALUE` only for that node; the value is parsed as YAML (bool, int, float, string, list) |
//! | `--params-file FILE` | a ROS 2 parameters YAML file (see [`crate::runtime::params`]) |
//! | `--log-level LEVEL`, `--log-level LOGGER:=LEVEL` | `debug`/`info`/`warn`/`error`/`fatal` |
//! | `--enable-rosout-logs`, `--disable-rosout-logs`, `--{enable,disable}-stdout-logs`, `--{enable,disable}-external-lib-logs` | accepted and ignored |
//! | `--log-config-file F`, `--log-file-name N`, `-e`/`--enclave E` | accepted (with their value) and ignored |
//!
//! Anything else inside a section is an error naming the argument (rclcpp rejects unknown ROS
//! arguments too). Arguments outside the sections are kept in [`RosArgs::user_args`].
//!
//! Remapping follows the ROS 2 design article "Remapping Names" and `rcl_remap_topic_name`:
//! both sides of a rule are expanded to fully qualified names with the node's name and
//! namespace before matching, rules are tried in command-line order, and only the first
//! matching rule is applied (`foo:=bar bar:=baz` maps `foo` to `bar`). Node-specific topic
//! rules compare against the node's final name (after `__node`), node-specific `__node` /
//! `__ns` rules against the name the node was created with. Wildcards in rules (`*`, `**`)
//! are not supported, as in rcl.

use std::path::PathBuf;

use serde_yaml_ng::Value;

use super::names::{expand_topic_name, validate_namespace, validate_node_name, NodeIdentity};
use super::names::{to_ros2_name, NameError};

/// A `--ros-args` problem; the message names the offending argument.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RosArgsError {
    /// A flag that takes a value came last.
    #[error("ROS argument `{flag}` needs a value, e.g. `{flag} {example}`")]
    MissingValue {
        /// The flag, e.g. `-r`.
        flag: String,
        /// An example value.
        example: &'static str,
    },
    /// An argument inside a `--ros-args` section that we do not know.
    #[error(
        "unknown ROS argument `{arg}` (supported: -r/--remap, -p/--param, --params-file, \
         --log-level, --enable/--disable-rosout-logs, --enable/--disable-stdout-logs, \
         --enable/--disable-external-lib-logs, --log-config-file, --log-file-name, -e/--enclave; \
         end the section with `--` to pass your own arguments)"
    )]
    Unknown {
        /// The argument.
        arg: String,
    },
    /// A known flag with a value that does not parse.
    #[error("malformed {what} `{arg}`: {reason}")]
    Malformed {
        /// "remap rule", "parameter override", "log level".
        what: &'static str,
        /// The value as given.
        arg: String,
        /// Why it was rejected.
        reason: String,
    },
}

/// Which names a remap rule applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RemapKind {
    /// Topics and services (no URL prefix).
    Name,
    /// Topics only (`rostopic://`).
    Topic,
    /// Services only (`rosservice://`).
    Service,
    /// `__node` / `__name`.
    NodeName,
    /// `__ns`.
    Namespace,
}

/// One `-r` rule as written (not yet expanded: expansion needs the node's identity).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemapRule {
    /// `Some(node)` for node-specific rules (`node:from:=to`).
    pub node: Option<String>,
    /// Which names it applies to.
    pub kind: RemapKind,
    /// Match side (without prefixes).
    pub from: String,
    /// Replacement side.
    pub to: String,
}

/// A node-specific parameter override `-p node:name:=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParam {
    /// The node part as written; matched like a params-file key (`/` prepended when relative,
    /// `*` and `**` wildcards allowed).
    pub node: String,
    /// Dotted parameter name.
    pub name: String,
    /// YAML value.
    pub value: Value,
}

/// ROS log severity, as accepted by `--log-level`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    /// `debug`
    Debug,
    /// `info`
    Info,
    /// `warn` (or `warning`)
    Warn,
    /// `error`
    Error,
    /// `fatal`
    Fatal,
}

impl LogLevel {
    /// Parses a level case-insensitively.
    pub fn parse(s: &str) -> Option<LogLevel> {
        match s.to_ascii_lowercase().as_str() {
            "debug" => Some(LogLevel::Debug),
            "info" => Some(LogLevel::Info),
            "warn" | "warning" => Some(LogLevel::Warn),
            "error" => Some(LogLevel::Error),
            "fatal" => Some(LogLevel::Fatal),
            _ => None,
        }
    }

    /// The `log` crate filter for this level (`fatal` maps to `error`).
    pub fn to_level_filter(self) -> log::LevelFilter {
        match self {
            LogLevel::Debug => log::LevelFilter::Debug,
            LogLevel::Info => log::LevelFilter::Info,
            LogLevel::Warn => log::LevelFilter::Warn,
            LogLevel::Error | LogLevel::Fatal => log::LevelFilter::Error,
        }
    }

    /// The rosout level.
    pub fn to_ros2(self) -> ros2_client::ros2::LogLevel {
        use ros2_client::ros2::LogLevel as L;
        match self {
            LogLevel::Debug => L::Debug,
            LogLevel::Info => L::Info,
            LogLevel::Warn => L::Warn,
            LogLevel::Error => L::Error,
            LogLevel::Fatal => L::Fatal,
        }
    }
}

/// The parsed command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// All `-r` rules in command-line order, including `__node` / `__ns` ones.
    pub remaps: Vec<RemapRule>,
    /// The first global `-r __ns:=...` (absolute).
    pub namespace: Option<String>,
    /// The first global `-r __node:=...`.
    pub node_name: Option<String>,
    /// Global `-p name:=value` overrides in command-line order.
    pub params: Vec<(String, Value)>,
    /// Node-specific `-p node:name:=value` overrides in command-line order.
    pub node_params: Vec<NodeParam>,
    /// `--params-file` paths in command-line order.
    pub params_files: Vec<PathBuf>,
    /// The global `--log-level` (the last one given wins).
    pub log_level: Option<LogLevel>,
    /// `--log-level logger:=level` entries.
    pub logger_levels: Vec<(String, LogLevel)>,
    /// Arguments outside `--ros-args` sections, for the program's own parser.
    pub user_args: Vec<String>,
    /// Recognised but ignored ROS arguments (e.g. `--enable-rosout-logs`), for logging.
    pub ignored: Vec<String>,
}

fn malformed(what: &'static str, arg: &str, reason: impl Into<String>) -> RosArgsError {
    RosArgsError::Malformed {
        what,
        arg: arg.to_owned(),
        reason: reason.into(),
    }
}

/// Splits `[node:]rest` where `node` is a valid node name; `rest` may itself contain `:`
/// only as part of a `rostopic://` / `rosservice://` prefix.
fn split_node_prefix(lhs: &str) -> (Option<&str>, &str) {
    let scheme_at = lhs.find("://");
    let colon = lhs.find(':');
    match (colon, scheme_at) {
        (Some(c), Some(s)) if c < s => {
            // Either `node:rostopic://x` or `rostopic://x` (colon is the scheme's own).
            let before = &lhs[..c];
            if before == "rostopic" || before == "rosservice" {
                (None, lhs)
            } else {
                (Some(before), &lhs[c + 1..])
            }
        }
        (Some(c), None) => (Some(&lhs[..c]), &lhs[c + 1..]),
        _ => (None, lhs),
    }
}

fn parse_remap(arg: &str) -> Result<RemapRule, RosArgsError> {
    const WHAT: &str = "remap rule";
    let Some((lhs, rhs)) = arg.split_once(":=") else {
        return Err(malformed(WHAT, arg, "expected `from:=to`"));
    };
    if rhs.is_empty() {
        return Err(malformed(WHAT, arg, "the replacement after `:=` is empty"));
    }
    let (node, rest) = split_node_prefix(lhs);
    if let Some(node) = node {
        validate_node_name(node)
            .map_err(|e| malformed(WHAT, arg, format!("bad node prefix: {}", e.reason)))?;
    }
    let (kind, from) = if let Some(m) = rest.strip_prefix("rostopic://") {
        (RemapKind::Topic, m)
    } else if let Some(m) = rest.strip_prefix("rosservice://") {
        (RemapKind::Service, m)
    } else if rest.contains("://") {
        return Err(malformed(
            WHAT,
            arg,
            "unknown URL prefix (only rostopic:// and rosservice:// exist)",
        ));
    } else if rest == "__node" || rest == "__name" {
        validate_node_name(rhs).map_err(|e| malformed(WHAT, arg, e.to_string()))?;
        (RemapKind::NodeName, rest)
    } else if rest == "__ns" {
        validate_namespace(rhs).map_err(|e| malformed(WHAT, arg, e.to_string()))?;
        (RemapKind::Namespace, rest)
    } else {
        (RemapKind::Name, rest)
    };
    if from.is_empty() {
        return Err(malformed(WHAT, arg, "the name before `:=` is empty"));
    }
    if matches!(
        kind,
        RemapKind::Name | RemapKind::Topic | RemapKind::Service
    ) {
        if from.starts_with("__") {
            return Err(malformed(
                WHAT,
                arg,
                format!("unknown special name `{from}` (only __node, __name and __ns exist)"),
            ));
        }
        if from.contains('*') || rhs.contains('*') {
            return Err(malformed(
                WHAT,
                arg,
                "wildcards in remap rules are not supported",
            ));
        }
        // Syntax check with a placeholder identity; the real expansion happens per node.
        for side in [from, rhs] {
            expand_topic_name(side, "node", "/")
                .map_err(|e| malformed(WHAT, arg, format!("`{side}`: {}", e.reason)))?;
        }
    }
    Ok(RemapRule {
        node: node.map(str::to_owned),
        kind,
        from: from.to_owned(),
        to: rhs.to_owned(),
    })
}

/// Checks a dotted parameter name: non-empty `.`-separated parts, no whitespace or `:`.
pub(crate) fn check_param_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("the parameter name is empty".into());
    }
    if name.split('.').any(str::is_empty) {
        return Err(format!(
            "parameter name `{name}` has an empty part (leading, trailing or repeated `.`)"
        ));
    }
    if let Some(bad) = name.chars().find(|c| c.is_whitespace() || *c == ':') {
        return Err(format!(
            "parameter name `{name}` contains `{bad}`, which is not allowed"
        ));
    }
    Ok(())
}

/// Parses a `-p` value the way rcl does: as a YAML scalar or a flow list.
pub fn parse_param_value(text: &str) -> Result<Value, String> {
    if text.trim().is_empty() {
        return Err("the value after `:=` is empty".into());
    }
    let value: Value = serde_yaml_ng::from_str(text).map_err(|e| format!("not valid YAML: {e}"))?;
    match &value {
        Value::Null => Err("`null` is not a ROS parameter value".into()),
        Value::Mapping(_) => {
            Err("parameter values must be a scalar or a list, not a mapping".into())
        }
        Value::Sequence(items) => {
            if items
                .iter()
                .any(|v| matches!(v, Value::Sequence(_) | Value::Mapping(_) | Value::Null))
            {
                Err("list parameter values must contain only scalars".into())
            } else {
                Ok(value)
            }
        }
        _ => Ok(value),
    }
}

fn parse_param(arg: &str) -> Result<(Option<String>, String, Value), RosArgsError> {
    const WHAT: &str = "parameter override";
    let Some((lhs, rhs)) = arg.split_once(":=") else {
        return Err(malformed(WHAT, arg, "expected `name:=value`"));
    };
    let (node, name) = match lhs.split_once(':') {
        Some((node, name)) => {
            if node.is_empty() {
                return Err(malformed(WHAT, arg, "the node part before `:` is empty"));
            }
            (Some(node.to_owned()), name)
        }
        None => (None, lhs),
    };
    check_param_name(name).map_err(|r| malformed(WHAT, arg, r))?;
    let value = parse_param_value(rhs).map_err(|r| malformed(WHAT, arg, r))?;
    Ok((node, name.to_owned(), value))
}

fn parse_log_level(arg: &str) -> Result<(Option<String>, LogLevel), RosArgsError> {
    const WHAT: &str = "log level";
    let (logger, level) = match arg.split_once(":=") {
        Some((logger, level)) => {
            if logger.is_empty() {
                return Err(malformed(WHAT, arg, "the logger name before `:=` is empty"));
            }
            (Some(logger.to_owned()), level)
        }
        None => (None, arg),
    };
    let level = LogLevel::parse(level).ok_or_else(|| {
        malformed(
            WHAT,
            arg,
            format!("`{level}` is not one of debug, info, warn, error, fatal"),
        )
    })?;
    Ok((logger, level))
}

impl RosArgs {
    /// Parses the program arguments *without* `argv[0]`.
    pub fn parse<I, S>(args: I) -> Result<RosArgs, RosArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut out = RosArgs::default();
        let mut in_section = false;
        let mut iter = args.into_iter().map(Into::into);
        while let Some(arg) = iter.next() {
            if arg == "--ros-args" {
                in_section = true;
                continue;
            }
            if !in_section {
                out.user_args.push(arg);
                continue;
            }
            let mut value_of = |flag: &str, example: &'static str| {
                iter.next().ok_or_else(|| RosArgsError::MissingValue {
                    flag: flag.to_owned(),
                    example,
                })
            };
            match arg.as_str() {
                "--" => in_section = false,
                "-r" | "--remap" => {
                    let rule = parse_remap(&value_of(&arg, "odom:=/robot/odom")?)?;
                    if rule.node.is_none() {
                        match rule.kind {
                            RemapKind::Namespace if out.namespace.is_none() => {
                                out.namespace = Some(rule.to.clone());
                            }
                            RemapKind::NodeName if out.node_name.is_none() => {
                                out.node_name = Some(rule.to.clone());
                            }
                            _ => {}
                        }
                    }
                    out.remaps.push(rule);
                }
                "-p" | "--param" => {
                    let (node, name, value) = parse_param(&value_of(&arg, "name:=value")?)?;
                    match node {
                        None => out.params.push((name, value)),
                        Some(node) => out.node_params.push(NodeParam { node, name, value }),
                    }
                }
                "--params-file" => {
                    let path = value_of(&arg, "params.yaml")?;
                    if path.is_empty() {
                        return Err(malformed("params file", &path, "empty path"));
                    }
                    out.params_files.push(PathBuf::from(path));
                }
                "--log-level" => {
                    let (logger, level) = parse_log_level(&value_of(&arg, "info")?)?;
                    match logger {
                        None => out.log_level = Some(level),
                        Some(logger) => out.logger_levels.push((logger, level)),
                    }
                }
                "--enable-rosout-logs"
                | "--disable-rosout-logs"
                | "--enable-stdout-logs"
                | "--disable-stdout-logs"
                | "--enable-external-lib-logs"
                | "--disable-external-lib-logs" => out.ignored.push(arg),
                "--log-config-file" | "--log-file-name" | "-e" | "--enclave" => {
                    let value = value_of(&arg, "VALUE")?;
                    out.ignored.push(format!("{arg} {value}"));
                }
                _ => return Err(RosArgsError::Unknown { arg }),
            }
        }
        Ok(out)
    }

    /// Parses the process arguments (skipping the program name; non-UTF-8 bytes are replaced).
    pub fn from_env() -> Result<RosArgs, RosArgsError> {
        RosArgs::parse(
            std::env::args_os()
                .skip(1)
                .map(|a| a.to_string_lossy().into_owned()),
        )
    }

    /// The node's identity after `__node` / `__ns` remapping, starting from the name and
    /// namespace the program would use by default. First matching rule wins (rcl).
    pub fn node_identity(
        &self,
        default_name: &str,
        default_namespace: &str,
    ) -> Result<NodeIdentity, NameError> {
        let applies = |r: &&RemapRule| r.node.as_deref().is_none_or(|n| n == default_name);
        let name = self
            .remaps
            .iter()
            .filter(applies)
            .find(|r| r.kind == RemapKind::NodeName)
            .map_or(default_name, |r| r.to.as_str());
        let namespace = self
            .remaps
            .iter()
            .filter(applies)
            .find(|r| r.kind == RemapKind::Namespace)
            .map_or(default_namespace, |r| r.to.as_str());
        NodeIdentity::new(name, namespace)
    }

    fn resolve(
        &self,
        node: &NodeIdentity,
        name: &str,
        kinds: [RemapKind; 2],
    ) -> Result<String, NameError> {
        let expanded = node.expand(name)?;
        for rule in &self.remaps {
            if !kinds.contains(&rule.kind) {
                continue;
            }
            if rule.node.as_deref().is_some_and(|n| n != node.name) {
                continue;
            }
            if node.expand(&rule.from)? == expanded {
                return node.expand(&rule.to);
            }
        }
        Ok(expanded)
    }

    /// Expands a topic name for `node` and applies the first matching remap rule.
    ///
    /// ```
    /// use msgs::runtime::ros_args::RosArgs;
    /// let args = RosArgs::parse(["--ros-args", "-r", "__ns:=/r1", "-r", "odom:=wheel_odom"]).unwrap();
    /// let node = args.node_identity("slam", "/").unwrap();
    /// assert_eq!(args.resolve_topic(&node, "odom").unwrap(), "/r1/wheel_odom");
    /// assert_eq!(args.resolve_topic(&node, "/tf").unwrap(), "/tf");
    /// ```
    pub fn resolve_topic(&self, node: &NodeIdentity, name: &str) -> Result<String, NameError> {
        self.resolve(node, name, [RemapKind::Name, RemapKind::Topic])
    }

    /// Like [`RosArgs::resolve_topic`] for service names.
    pub fn resolve_service(&self, node: &NodeIdentity, name: &str) -> Result<String, NameError> {
        self.resolve(node, name, [RemapKind::Name, RemapKind::Service])
    }

    /// [`RosArgs::resolve_topic`], converted to the ros2-client `Name` for `create_topic`.
    pub fn topic_name(
        &self,
        node: &NodeIdentity,
        name: &str,
    ) -> Result<ros2_client::Name, NameError> {
        to_ros2_name(&self.resolve_topic(node, name)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<RosArgs, RosArgsError> {
        RosArgs::parse(args.iter().copied())
    }

    #[test]
    fn launch_style_command_line() {
        let a = parse(&[
            "--my-flag",
            "--ros-args",
            "-r",
            "__node:=slam",
            "-r",
            "__ns:=/robot1",
            "--params-file",
            "/tmp/launch_params_x",
            "-p",
            "use_sim_time:=true",
            "--param",
            "filter.gate:=9.21",
            "-p",
            "names:=[a, b]",
            "-p",
            "count:=3",
            "-p",
            "label:=hello",
            "-r",
            "odom:=/wheel/odom",
            "--log-level",
            "debug",
            "--log-level",
            "rcl:=warn",
            "--enable-rosout-logs",
            "--",
            "extra",
        ])
        .unwrap();
        assert_eq!(a.user_args, vec!["--my-flag", "extra"]);
        assert_eq!(a.node_name.as_deref(), Some("slam"));
        assert_eq!(a.namespace.as_deref(), Some("/robot1"));
        assert_eq!(a.params_files, vec![PathBuf::from("/tmp/launch_params_x")]);
        assert_eq!(a.log_level, Some(LogLevel::Debug));
        assert_eq!(a.logger_levels, vec![("rcl".to_owned(), LogLevel::Warn)]);
        assert_eq!(a.ignored, vec!["--enable-rosout-logs"]);
        let p: Vec<_> = a
            .params
            .iter()
            .map(|(k, v)| (k.as_str(), v.clone()))
            .collect();
        assert_eq!(p[0], ("use_sim_time", Value::Bool(true)));
        assert_eq!(p[1].0, "filter.gate");
        assert_eq!(p[1].1.as_f64(), Some(9.21));
        assert_eq!(
            p[2].1,
            Value::Sequence(vec![Value::String("a".into()), Value::String("b".into())])
        );
        assert_eq!(p[3].1.as_i64(), Some(3));
        assert_eq!(p[4].1, Value::String("hello".into()));
        assert_eq!(a.remaps.len(), 3);
        assert_eq!(a.remaps[2].kind, RemapKind::Name);
    }

    #[test]
    fn yaml_scalars_like_rcl() {
        assert_eq!(parse_param_value("True").unwrap(), Value::Bool(true));
        assert_eq!(parse_param_value("false").unwrap(), Value::Bool(false));
        // YAML 1.2 core schema: `yes`/`on` are strings (rcl would make them booleans).
        assert_eq!(
            parse_param_value("yes").unwrap(),
            Value::String("yes".into())
        );
        assert_eq!(
            parse_param_value("'true'").unwrap(),
            Value::String("true".into())
        );
        assert_eq!(parse_param_value("-4").unwrap().as_i64(), Some(-4));
        assert_eq!(parse_param_value("1.5e3").unwrap().as_f64(), Some(1500.0));
        assert_eq!(
            parse_param_value("[1.0, 2.5]")
                .unwrap()
                .as_sequence()
                .unwrap()
                .len(),
            2
        );
        assert!(parse_param_value("{a: 1}").is_err());
        assert!(parse_param_value("[[1]]").is_err());
        assert!(parse_param_value("").is_err());
        assert!(parse_param_value("null").is_err());
    }

    #[test]
    fn multiple_sections_and_no_section() {
        let a = parse(&[
            "a",
            "--ros-args",
            "-p",
            "x:=1",
            "--",
            "b",
            "--ros-args",
            "-p",
            "y:=2",
        ])
        .unwrap();
        assert_eq!(a.user_args, vec!["a", "b"]);
        assert_eq!(a.params.len(), 2);
        let none = parse(&["-r", "--params-file"]).unwrap();
        assert_eq!(
            none.user_args.len(),
            2,
            "outside a section nothing is parsed"
        );
        assert!(parse(&[]).unwrap() == RosArgs::default());
    }

    #[test]
    fn errors_name_the_argument() {
        let e = parse(&["--ros-args", "--bogus"]).unwrap_err();
        assert!(e.to_string().contains("`--bogus`"), "{e}");
        let e = parse(&["--ros-args", "-r"]).unwrap_err();
        assert_eq!(
            e,
            RosArgsError::MissingValue {
                flag: "-r".into(),
                example: "odom:=/robot/odom"
            }
        );
        for (args, needle) in [
            (&["--ros-args", "-r", "odom"][..], "`odom`"),
            (&["--ros-args", "-r", "odom:="][..], "replacement"),
            (
                &["--ros-args", "-r", "__ns:=relative"][..],
                "__ns:=relative",
            ),
            (&["--ros-args", "-r", "__node:=a/b"][..], "__node:=a/b"),
            (&["--ros-args", "-r", "__foo:=x"][..], "__foo"),
            (&["--ros-args", "-r", "a*:=b"][..], "wildcards"),
            (&["--ros-args", "-r", "1a:=b"][..], "1a:=b"),
            (&["--ros-args", "-r", "ros://a:=b"][..], "URL prefix"),
            (&["--ros-args", "-p", "x"][..], "`x`"),
            (&["--ros-args", "-p", "x:={a: 1}"][..], "mapping"),
            (&["--ros-args", "-p", "a..b:=1"][..], "empty part"),
            (&["--ros-args", "--log-level", "loud"][..], "`loud`"),
            (&["--ros-args", "--params-file"][..], "--params-file"),
        ] {
            let e = parse(args).unwrap_err().to_string();
            assert!(
                e.contains(needle),
                "{args:?}: `{e}` should mention {needle}"
            );
        }
    }

    #[test]
    fn node_specific_rules() {
        let a = parse(&[
            "--ros-args",
            "-r",
            "other:__node:=renamed_other",
            "-r",
            "slam:__ns:=/only_slam",
            "-r",
            "slam:odom:=slam_odom",
            "-r",
            "other:odom:=other_odom",
            "-p",
            "slam:gate:=3.0",
        ])
        .unwrap();
        assert_eq!(a.node_name, None, "node-specific rules are not global");
        assert_eq!(a.namespace, None);
        let slam = a.node_identity("slam", "/").unwrap();
        assert_eq!(slam.fully_qualified_name(), "/only_slam/slam");
        assert_eq!(
            a.resolve_topic(&slam, "odom").unwrap(),
            "/only_slam/slam_odom"
        );
        let other = a.node_identity("other", "/").unwrap();
        assert_eq!(other.fully_qualified_name(), "/renamed_other");
        // Topic rules compare against the final node name, which is now `renamed_other`.
        assert_eq!(a.resolve_topic(&other, "odom").unwrap(), "/odom");
        assert_eq!(a.node_params.len(), 1);
        assert_eq!(a.node_params[0].node, "slam");
        assert_eq!(a.node_params[0].name, "gate");
    }

    #[test]
    fn remap_resolution_rules() {
        let a = parse(&[
            "--ros-args",
            "-r",
            "__ns:=/x",
            "-r",
            "foo:=bar",
            "-r",
            "bar:=baz",
            "-r",
            "/abs_in:=~/private_out",
            "-r",
            "rosservice://odom:=srv_only",
            "-r",
            "rostopic://scan:=/front/scan",
            "-r",
            "{node}/status:=status",
        ])
        .unwrap();
        let n = a.node_identity("slam", "/").unwrap();
        assert_eq!(n.fully_qualified_name(), "/x/slam");
        // first match only: foo -> bar, not baz
        assert_eq!(a.resolve_topic(&n, "foo").unwrap(), "/x/bar");
        assert_eq!(a.resolve_topic(&n, "bar").unwrap(), "/x/baz");
        // match is on fully qualified names: `/x/foo` is `foo` here
        assert_eq!(a.resolve_topic(&n, "/x/foo").unwrap(), "/x/bar");
        assert_eq!(a.resolve_topic(&n, "/foo").unwrap(), "/foo");
        // replacement expanded with the node's identity
        assert_eq!(
            a.resolve_topic(&n, "/abs_in").unwrap(),
            "/x/slam/private_out"
        );
        // scheme-restricted rules
        assert_eq!(a.resolve_topic(&n, "odom").unwrap(), "/x/odom");
        assert_eq!(a.resolve_service(&n, "odom").unwrap(), "/x/srv_only");
        assert_eq!(a.resolve_topic(&n, "scan").unwrap(), "/front/scan");
        assert_eq!(a.resolve_service(&n, "scan").unwrap(), "/x/scan");
        // substitutions in rules
        assert_eq!(a.resolve_topic(&n, "~/status").unwrap(), "/x/status");
        // ros2-client name is absolute
        assert!(a.topic_name(&n, "foo").unwrap().is_absolute());
        assert_eq!(a.topic_name(&n, "foo").unwrap().to_string(), "/x/bar");
    }

    #[test]
    fn first_node_rule_wins_and_defaults() {
        let a = parse(&[
            "--ros-args",
            "-r",
            "__node:=a",
            "-r",
            "__node:=b",
            "-r",
            "__name:=c",
        ])
        .unwrap();
        assert_eq!(a.node_name.as_deref(), Some("a"));
        assert_eq!(
            a.node_identity("orig", "/ns")
                .unwrap()
                .fully_qualified_name(),
            "/ns/a"
        );
        let none = RosArgs::default();
        assert_eq!(
            none.node_identity("orig", "/")
                .unwrap()
                .fully_qualified_name(),
            "/orig"
        );
        assert!(none.node_identity("bad-name", "/").is_err());
    }

    #[test]
    fn log_level_mapping() {
        assert_eq!(LogLevel::parse("WARNING"), Some(LogLevel::Warn));
        assert_eq!(LogLevel::Fatal.to_level_filter(), log::LevelFilter::Error);
        assert_eq!(LogLevel::Debug.to_ros2() as u8, 10);
    }
}
