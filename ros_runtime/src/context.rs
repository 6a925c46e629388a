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
//!   other machines to discover by unicast. RustDDS 0.15.1 announces a participant only
//!   by multicast and to same-host unicast ports, with no setting for other unicast
//!   destinations, so the value is checked and the peers are named in a warning, not used:
//!   across machines, discovery needs multicast (`SUBNET`, the default).
//!
//! A localhost-only participant is restricted with RustDDS'
//! `DomainParticipantBuilder::with_only_networks([127.0.0.1])`: only loopback is used for
//! multicast and advertised in discovery, and same-host peers are found through RustDDS'
//! unicast "localhost peers" SPDP announcements (Linux `lo` has no multicast). RustDDS
//! documents that this is not a hard ACL — its unicast sockets still bind to `0.0.0.0` — so
//! tests that must not touch real interfaces still need a private network namespace.

use std::net::{IpAddr, Ipv4Addr, ToSocketAddrs};

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::{Context, Node, NodeOptions};

use crate::names::NodeIdentity;
use crate::RuntimeError;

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

/// Parses a `ROS_STATIC_PEERS` value (`None` = unset): `;`-separated entries, each an IPv4
/// address or a host name (resolved here, to its IPv4 addresses); blank entries are
/// skipped, as rcl does. A bad entry is an error rather than rcl's warning, so that typos
/// are noticed. IPv6 peers are refused: RustDDS' discovery sockets are IPv4 only.
pub fn parse_static_peers(value: Option<&str>) -> Result<Vec<IpAddr>, RuntimeError> {
    let mut peers: Vec<IpAddr> = Vec::new();
    for entry in value.unwrap_or_default().split(';').map(str::trim) {
        if entry.is_empty() {
            continue;
        }
        let bad = |reason: &str| RuntimeError::InvalidStaticPeer {
            entry: entry.to_owned(),
            reason: reason.to_owned(),
        };
        let found: Vec<IpAddr> = match entry.parse::<IpAddr>() {
            Ok(IpAddr::V4(a)) => vec![IpAddr::V4(a)],
            Ok(IpAddr::V6(_)) => return Err(bad("IPv6 peers are not supported (RustDDS)")),
            Err(_) if is_host_name(entry) => (entry, 0)
                .to_socket_addrs()
                .map_err(|e| bad(&format!("cannot resolve the host name: {e}")))?
                .map(|a| a.ip())
                .filter(IpAddr::is_ipv4)
                .collect(),
            Err(_) => return Err(bad("neither an IPv4 address nor a host name")),
        };
        if found.is_empty() {
            return Err(bad("the host name has no IPv4 address"));
        }
        for ip in found {
            if !peers.contains(&ip) {
                peers.push(ip);
            }
        }
    }
    Ok(peers)
}

/// RFC 1123 host name syntax: dot-separated labels of letters, digits and inner hyphens,
/// not all digits (a malformed dotted address such as `300.1.2.3` is no name to look up).
fn is_host_name(s: &str) -> bool {
    s.len() <= 253
        && !s.bytes().all(|b| b.is_ascii_digit() || b == b'.')
        && s.split('.').all(|label| {
            !label.is_empty()
                && label.len() <= 63
                && label
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'-')
                && !label.starts_with('-')
                && !label.ends_with('-')
        })
}

/// Checks `ROS_STATIC_PEERS` and warns that the peers cannot be used (see the module
/// documentation); rcl ignores them with `ROS_LOCALHOST_ONLY=1` or
/// `ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`, and so do we, silently.
fn warn_static_peers(range: DiscoveryRange) -> Result<(), RuntimeError> {
    let peers = parse_static_peers(env_var("ROS_STATIC_PEERS").as_deref())?;
    let localhost_only = env_var("ROS_LOCALHOST_ONLY");
    if peers.is_empty()
        || localhost_only.as_deref().map(str::trim) == Some("1")
        || range == DiscoveryRange::Off
    {
        return Ok(());
    }
    log::warn!(
        "ROS_STATIC_PEERS {peers:?} not used: RustDDS cannot announce this participant to \
         unicast peers; other machines are found by multicast (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET)"
    );
    Ok(())
}

/// What [`make_context`] needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ContextSettings {
    /// DDS domain (`ROS_DOMAIN_ID`).
    pub domain_id: u16,
    /// Restrict the participant to the loopback interface.
    pub localhost_only: bool,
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
        warn_static_peers(range)?;
        Ok(ContextSettings {
            domain_id,
            localhost_only: range.is_localhost_only(),
        })
    }

    /// Loopback-only settings for `domain_id` (tests, single-machine demos).
    pub fn localhost(domain_id: u16) -> ContextSettings {
        ContextSettings {
            domain_id,
            localhost_only: true,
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
        builder = builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    let participant = builder.build().map_err(|e| RuntimeError::Participant {
        domain_id: opts.domain_id,
        source: e.into(),
    })?;
    Context::from_domain_participant(participant).map_err(|source| RuntimeError::Participant {
        domain_id: opts.domain_id,
        source,
    })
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
