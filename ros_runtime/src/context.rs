//! The DDS participant / ros2-client [`Context`] built from the ROS 2 environment.
//!
//! `ros2_client::Context::new()` always joins domain 0 and every network interface, so we
//! build the RustDDS participant ourselves:
//!
//! * `ROS_DOMAIN_ID` selects the domain (unset or empty = 0; otherwise an integer 0–232,
//!   the largest domain whose RTPS ports still fit below 65535 on Linux — see the ROS 2
//!   "The ROS_DOMAIN_ID" concept page).
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE` (ROS 2 Iron and later) limits discovery: `SUBNET`
//!   (default when unset or empty), `LOCALHOST`, `OFF`, `SYSTEM_DEFAULT`. The deprecated
//!   `ROS_LOCALHOST_ONLY=1` still means `LOCALHOST`, as rcl does in Jazzy.
//! * `ROS_STATIC_PEERS` (Iron and later): `;`-separated IPv4 addresses or host names of
//!   other machines to discover by unicast, for networks without multicast. RustDDS 0.15.1
//!   has no setting for unicast discovery destinations, so [`static_peers`] relays the
//!   announcements it already sends to same-host ports on to the peers (used with every
//!   range but `OFF`, and not with `ROS_LOCALHOST_ONLY=1`, as in rcl).
//!
//! A localhost-only participant is restricted with RustDDS'
//! `DomainParticipantBuilder::with_only_networks([127.0.0.1])` (with static peers, plus
//! the local addresses they are reached from): only those are used for multicast and
//! advertised in discovery, and same-host peers are found through RustDDS'
//! unicast "localhost peers" SPDP announcements (Linux `lo` has no multicast). RustDDS
//! documents that this is not a hard ACL — its unicast sockets still bind to `0.0.0.0` — so
//! tests that must not touch real interfaces still need a private network namespace.

use std::net::Ipv4Addr;

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::{Context, Node, NodeOptions};

use crate::names::NodeIdentity;
use crate::RuntimeError;

pub mod static_peers;
pub use static_peers::parse_static_peers;

/// The largest `ROS_DOMAIN_ID` ROS 2 allows on Linux.
pub const MAX_DOMAIN_ID: u16 = 232;

/// How far automatic discovery may reach (`ROS_AUTOMATIC_DISCOVERY_RANGE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// Do not discover anything. RustDDS has no such switch; we use localhost-only.
    Off,
    /// Only this machine.
    Localhost,
    /// Everything reachable by multicast (the ROS 2 Jazzy default).
    Subnet,
    /// Leave the middleware's own settings alone (for RustDDS: same as `Subnet`).
    SystemDefault,
}

impl DiscoveryRange {
    /// Does this range keep us on the loopback interface?
    pub fn is_localhost_only(self) -> bool {
        matches!(self, DiscoveryRange::Off | DiscoveryRange::Localhost)
    }
}

fn env_var(name: &str) -> Option<String> {
    std::env::var_os(name).map(|v| v.to_string_lossy().into_owned())
}

/// Parses a `ROS_DOMAIN_ID` value (`None` = unset). Unset or empty gives 0.
pub fn parse_domain_id(value: Option<&str>) -> Result<u16, RuntimeError> {
    let Some(raw) = value else { return Ok(0) };
    let trimmed = raw.trim();
    if trimmed.is_empty() {
        return Ok(0);
    }
    let bad = |reason: String| RuntimeError::InvalidDomainId {
        value: raw.to_owned(),
        reason,
    };
    if !trimmed.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad(format!(
            "must be a whole number between 0 and {MAX_DOMAIN_ID}"
        )));
    }
    match trimmed.parse::<u64>() {
        Ok(id) if id <= u64::from(MAX_DOMAIN_ID) => Ok(id as u16),
        _ => Err(bad(format!(
            "out of range: ROS 2 domain ids are 0..={MAX_DOMAIN_ID} (0..=101 is the safe range)"
        ))),
    }
}

/// Reads `ROS_DOMAIN_ID`.
pub fn domain_id_from_env() -> Result<u16, RuntimeError> {
    parse_domain_id(env_var("ROS_DOMAIN_ID").as_deref())
}

/// Parses a `ROS_AUTOMATIC_DISCOVERY_RANGE` value (`None` = unset). Unset or empty gives
/// `Subnet` (rcl's default in Jazzy). Unlike rcl, which warns and falls back to
/// `LOCALHOST` on a bad value, this is an error so that typos are noticed.
pub fn parse_discovery_range(value: Option<&str>) -> Result<DiscoveryRange, RuntimeError> {
    match value.map(str::trim) {
        None | Some("") => Ok(DiscoveryRange::Subnet),
        Some("SUBNET") => Ok(DiscoveryRange::Subnet),
        Some("LOCALHOST") => Ok(DiscoveryRange::Localhost),
        Some("OFF") => Ok(DiscoveryRange::Off),
        Some("SYSTEM_DEFAULT") => Ok(DiscoveryRange::SystemDefault),
        Some(_) => Err(RuntimeError::InvalidDiscoveryRange {
            value: value.unwrap_or_default().to_owned(),
        }),
    }
}

/// Reads `ROS_AUTOMATIC_DISCOVERY_RANGE`, with the deprecated `ROS_LOCALHOST_ONLY=1`
/// overriding it to `Localhost` (rcl: "'localhost_only' is enabled,
/// 'automatic_discovery_range' and 'static_peers' will be ignored").
pub fn discovery_range_from_env() -> Result<DiscoveryRange, RuntimeError> {
    resolve_discovery_range(
        env_var("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
        env_var("ROS_LOCALHOST_ONLY").as_deref(),
    )
}

fn resolve_discovery_range(
    range: Option<&str>,
    localhost_only: Option<&str>,
) -> Result<DiscoveryRange, RuntimeError> {
    if localhost_only.map(str::trim) == Some("1") {
        log::warn!(
            "ROS_LOCALHOST_ONLY is deprecated but still honored; use \
             ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST instead"
        );
        return Ok(DiscoveryRange::Localhost);
    }
    parse_discovery_range(range)
}

/// What [`make_context`] needs.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ContextSettings {
    /// DDS domain (`ROS_DOMAIN_ID`).
    pub domain_id: u16,
    /// Restrict the participant to the loopback interface (and, with static peers, the
    /// addresses they are reached from).
    pub localhost_only: bool,
    /// Other machines to announce the participant to by unicast (`ROS_STATIC_PEERS`, after
    /// rcl's rules: see [`static_peers`]).
    pub static_peers: Vec<Ipv4Addr>,
}

impl ContextSettings {
    /// Settings from `ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE`, `ROS_STATIC_PEERS`
    /// and `ROS_LOCALHOST_ONLY`. Callers with their own "localhost only" option can `|=` it into
    /// [`ContextSettings::localhost_only`].
    pub fn from_env() -> Result<ContextSettings, RuntimeError> {
        let domain_id = domain_id_from_env()?;
        let range = discovery_range_from_env()?;
        if range == DiscoveryRange::Off {
            log::warn!(
                "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: RustDDS cannot switch discovery off; \
                 restricting it to localhost instead"
            );
        }
        Ok(ContextSettings {
            domain_id,
            localhost_only: range.is_localhost_only(),
            static_peers: static_peers::from_env(range)?,
        })
    }

    /// Loopback-only settings for `domain_id` (tests, single-machine demos).
    pub fn localhost(domain_id: u16) -> ContextSettings {
        ContextSettings {
            domain_id,
            localhost_only: true,
            static_peers: Vec::new(),
        }
    }
}

/// Creates the DDS participant and wraps it in a ros2-client [`Context`].
///
/// Drop the context (and every node, publisher and subscription made from it) to leave the
/// domain; RustDDS then tells peers that the participant is gone.
pub fn make_context(opts: &ContextSettings) -> Result<Context, RuntimeError> {
    if opts.domain_id > MAX_DOMAIN_ID {
        return Err(RuntimeError::InvalidDomainId {
            value: opts.domain_id.to_string(),
            reason: format!("out of range: ROS 2 domain ids are 0..={MAX_DOMAIN_ID}"),
        });
    }
    let mut builder = DomainParticipantBuilder::new(opts.domain_id);
    if opts.localhost_only {
        builder = builder.with_only_networks(static_peers::advertised_networks(&opts.static_peers));
    }
    let participant = builder.build().map_err(|e| RuntimeError::Participant {
        domain_id: opts.domain_id,
        source: e.into(),
    })?;
    let context = Context::from_domain_participant(participant).map_err(|source| {
        RuntimeError::Participant {
            domain_id: opts.domain_id,
            source,
        }
    })?;
    static_peers::start_relay(opts.domain_id, &opts.static_peers)?;
    Ok(context)
}

/// Creates the node `identity` on `context` (the error names the node).
pub fn create_node(
    context: &Context,
    identity: &NodeIdentity,
    options: NodeOptions,
) -> Result<Node, RuntimeError> {
    context
        .new_node(identity.to_node_name()?, options)
        .map_err(|e| RuntimeError::Node {
            node: identity.fully_qualified_name(),
            reason: e.to_string(),
        })
}

#[cfg(test)]
mod tests;
