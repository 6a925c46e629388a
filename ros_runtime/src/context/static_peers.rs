//! `ROS_STATIC_PEERS`: unicast discovery of other machines, through an SPDP relay.
//!
//! RustDDS 0.15.1 announces a participant (SPDP) by multicast and, for same-host discovery
//! without multicast, by unicast to `127.0.0.1` at the well-known SPDP unicast ports of
//! participant ids `0..12` (its "localhost peers"); it has no setting for other unicast
//! destinations. So every participant on this host already sends its announcements to
//! those twelve loopback ports. The relay binds one of them that RustDDS' own participants
//! leave free (RustDDS takes the lowest free participant id, the relay the highest of
//! [`RELAY_SLOTS`]), and forwards each datagram it receives, unchanged, to the well-known
//! SPDP unicast ports of participant ids `0..`[`PEER_PARTICIPANT_IDS`] on every static
//! peer. A peer that learns of a participant this way answers it directly, at the
//! non-loopback locators the announcement advertises, and from then on SEDP and user data
//! flow by unicast as with multicast discovery. The peer's own announcements reach our
//! participants' unicast ports directly: Fast DDS with `ROS_STATIC_PEERS` sends there, and
//! so does this relay on the other machine.
//!
//! Ports follow RTPS 2.x §9.6.1.1 (default port numbers): SPDP unicast port of participant
//! id `p` in domain `d` = `PB + DG·d + d1 + PG·p` = `7400 + 250·d + 10 + 2·p`.
//!
//! * One relay per process and domain, shared by every context of the process: it serves
//!   every participant of the host, so it stays until the process ends (a thread blocked in
//!   `recv_from`; it costs nothing while no one announces).
//! * Several processes on a host each take their own slot (the first from the top that is
//!   free), so every relay receives every announcement of the host and forwards it to its
//!   own peers: processes with different `ROS_STATIC_PEERS` each reach theirs. Sharing one
//!   port with `SO_REUSEPORT` would not do: the kernel hands each unicast datagram to only
//!   one socket of the group, and RustDDS binds its unicast ports without that option, so
//!   the two could not share a port anyway. A process that finds every slot taken retries
//!   every [`RETRY`] and takes over when another relay's process ends.
//! * The relay forwards only datagrams that start with the RTPS header; loopback peers are
//!   left out (same-host discovery needs no relay, and a relay forwarding to `127.0.0.1`
//!   would feed the relays, itself included).
//!
//! rcl's rules: static peers are ignored with the deprecated `ROS_LOCALHOST_ONLY=1` and
//! with `ROS_AUTOMATIC_DISCOVERY_RANGE=OFF` (with a warning); with `LOCALHOST` they are
//! used, as in ROS 2's discovery table ("localhost and the static peers"). A `LOCALHOST`
//! participant with static peers therefore also advertises, and multicasts on, the local
//! addresses its peers are reached from ([`advertised_networks`]): RustDDS' one network
//! filter covers both, so a multicast-capable neighbour on that link can find it too.

use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use super::DiscoveryRange;
use crate::RuntimeError;

/// Participant ids RustDDS 0.15.1 announces to on `127.0.0.1` (its
/// `SPDP_LOCALHOST_PEER_COUNT`, not exported).
pub const LOCALHOST_PARTICIPANT_IDS: u16 = 12;

/// Participant-id slots a relay may take, tried from the top: inside the range RustDDS
/// announces to, as far from the low ids its participants take as possible. Four relays
/// per host and domain leave eight ids for participants before one would have to skip a
/// relay's slot (it then takes the next free id, 12 or higher, and is still found: it
/// announces to the others, which answer).
pub const RELAY_SLOTS: std::ops::Range<u16> = 8..LOCALHOST_PARTICIPANT_IDS;

/// Participant ids of each static peer that get the forwarded announcements: the same
/// number of same-host participants RustDDS reaches on loopback (Fast DDS' own default
/// for its initial peers is four).
pub const PEER_PARTICIPANT_IDS: u16 = LOCALHOST_PARTICIPANT_IDS;

/// How often a process without a relay slot tries again.
pub const RETRY: Duration = Duration::from_secs(1);

/// The well-known SPDP unicast port of participant id `participant_id` in `domain_id`
/// (for ROS 2's largest domain, 232, ids up to 62 fit below 65536).
pub const fn spdp_unicast_port(domain_id: u16, participant_id: u16) -> u16 {
    7400 + 250 * domain_id + 10 + 2 * participant_id
}

fn env_var(name: &str) -> Option<String> {
    std::env::var_os(name).map(|v| v.to_string_lossy().into_owned())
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
pub(super) fn is_host_name(s: &str) -> bool {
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

/// rcl's rule: the peers to announce to, given the parsed `ROS_STATIC_PEERS`, the
/// discovery range and whether the deprecated `ROS_LOCALHOST_ONLY=1` is set. Loopback
/// peers are dropped: this host is covered by same-host discovery already.
pub fn peers_in_use(
    peers: Vec<IpAddr>,
    range: DiscoveryRange,
    localhost_only_env: bool,
) -> Vec<Ipv4Addr> {
    if peers.is_empty() {
        return Vec::new();
    }
    if localhost_only_env {
        log::warn!("ROS_LOCALHOST_ONLY=1: ROS_STATIC_PEERS {peers:?} ignored");
        return Vec::new();
    }
    if range == DiscoveryRange::Off {
        log::warn!("ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: ROS_STATIC_PEERS {peers:?} ignored");
        return Vec::new();
    }
    peers
        .into_iter()
        .filter_map(|p| match p {
            IpAddr::V4(a) if !a.is_loopback() => Some(a),
            _ => None,
        })
        .collect()
}

/// Reads `ROS_STATIC_PEERS` and applies [`peers_in_use`].
pub fn from_env(range: DiscoveryRange) -> Result<Vec<Ipv4Addr>, RuntimeError> {
    let peers = parse_static_peers(env_var("ROS_STATIC_PEERS").as_deref())?;
    let localhost_only = env_var("ROS_LOCALHOST_ONLY").as_deref().map(str::trim) == Some("1");
    Ok(peers_in_use(peers, range, localhost_only))
}

/// The networks a localhost-only participant with static `peers` is restricted to:
/// loopback, and the local address each peer is reached from (the routing table's choice,
/// found by connecting a UDP socket, which sends nothing). A peer without a route is
/// left out, with a warning.
pub fn advertised_networks(peers: &[Ipv4Addr]) -> Vec<IpAddr> {
    let mut nets = vec![IpAddr::V4(Ipv4Addr::LOCALHOST)];
    for &peer in peers {
        let local = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, 0))
            .and_then(|s| {
                s.connect((peer, spdp_unicast_port(0, 0)))?;
                s.local_addr()
            })
            .map(|a| a.ip());
        match local {
            Ok(ip) if !nets.contains(&ip) => nets.push(ip),
            Ok(_) => {}
            Err(e) => log::warn!("static peer {peer}: no route ({e}); it will not find us"),
        }
    }
    nets
}

/// Where the relay sends each announcement: every peer's SPDP unicast ports.
pub fn destinations(domain_id: u16, peers: &[Ipv4Addr]) -> Vec<SocketAddr> {
    peers
        .iter()
        .flat_map(|&peer| {
            (0..PEER_PARTICIPANT_IDS)
                .map(move |pid| SocketAddr::from((peer, spdp_unicast_port(domain_id, pid))))
        })
        .collect()
}

/// An RTPS message starts with `RTPS` and the protocol version 2.x (RTPS 2.x §8.3.3.1).
pub fn is_rtps(datagram: &[u8]) -> bool {
    datagram.len() >= 20 && datagram.starts_with(b"RTPS") && datagram[4] == 2
}

/// The static peers of one domain's relay (every context of the process adds its own).
type Peers = Arc<Mutex<Vec<Ipv4Addr>>>;

fn relays() -> &'static Mutex<BTreeMap<u16, Peers>> {
    static RELAYS: OnceLock<Mutex<BTreeMap<u16, Peers>>> = OnceLock::new();
    RELAYS.get_or_init(Default::default)
}

/// Makes sure this process relays the host's SPDP announcements in `domain_id` to
/// `peers` (see the module documentation); a no-op without peers. Starts the relay
/// thread on first use for the domain; later calls add their peers to it.
pub fn start_relay(domain_id: u16, peers: &[Ipv4Addr]) -> Result<(), RuntimeError> {
    if peers.is_empty() {
        return Ok(());
    }
    let mut relays = relays().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(existing) = relays.get(&domain_id) {
        let mut list = existing.lock().unwrap_or_else(|e| e.into_inner());
        for p in peers {
            if !list.contains(p) {
                list.push(*p);
            }
        }
        return Ok(());
    }
    let shared: Peers = Arc::new(Mutex::new(peers.to_vec()));
    let relay_err = |e: std::io::Error| RuntimeError::StaticPeers {
        reason: format!("cannot open the relay's sending socket: {e}"),
    };
    let sender = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, 0)).map_err(relay_err)?;
    let thread_peers = Arc::clone(&shared);
    std::thread::Builder::new()
        .name(format!("spdp-relay-{domain_id}"))
        .spawn(move || relay_loop(domain_id, &thread_peers, &sender))
        .map_err(relay_err)?;
    relays.insert(domain_id, shared);
    Ok(())
}

/// Binds the first free relay slot of `domain_id` on loopback, from the top.
fn bind_slot(domain_id: u16) -> Option<(u16, UdpSocket)> {
    RELAY_SLOTS.rev().find_map(|pid| {
        UdpSocket::bind((Ipv4Addr::LOCALHOST, spdp_unicast_port(domain_id, pid)))
            .ok()
            .map(|s| (pid, s))
    })
}

fn relay_loop(domain_id: u16, peers: &Mutex<Vec<Ipv4Addr>>, sender: &UdpSocket) {
    let mut waited = false;
    let (pid, socket) = loop {
        if let Some(found) = bind_slot(domain_id) {
            break found;
        }
        if !waited {
            log::warn!(
                "ROS_STATIC_PEERS: the relay slots (participant ids {RELAY_SLOTS:?}) of domain \
                 {domain_id} are all taken; retrying every {RETRY:?}"
            );
            waited = true;
        }
        std::thread::sleep(RETRY);
    };
    log::info!(
        "ROS_STATIC_PEERS: relaying this host's SPDP announcements of domain {domain_id} \
         (127.0.0.1:{}, participant id {pid}) to {:?}",
        spdp_unicast_port(domain_id, pid),
        peers.lock().unwrap_or_else(|e| e.into_inner())
    );
    forward(&socket, sender, || {
        destinations(domain_id, &peers.lock().unwrap_or_else(|e| e.into_inner()))
    });
}

/// Forwards every RTPS datagram `socket` receives, unchanged, from `sender` to the
/// addresses `targets` gives at that moment; returns when `socket` fails.
pub(super) fn forward(
    socket: &UdpSocket,
    sender: &UdpSocket,
    targets: impl Fn() -> Vec<SocketAddr>,
) {
    // SPDP messages are small, but one may carry many locators and properties.
    let mut buf = vec![0u8; 65_536];
    let mut reported = false;
    loop {
        let n = match socket.recv_from(&mut buf) {
            Ok((n, _)) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => {
                log::error!("ROS_STATIC_PEERS relay stopped: {e}");
                return;
            }
        };
        if !is_rtps(&buf[..n]) {
            continue;
        }
        for to in targets() {
            // A peer that is down or unreachable answers with ICMP errors, which later
            // sends report; that is no reason to stop relaying to the others.
            if let Err(e) = sender.send_to(&buf[..n], to) {
                if !reported {
                    log::debug!("ROS_STATIC_PEERS relay: sending to {to} failed: {e}");
                    reported = true;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
