use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::time::Duration;

use super::*;

fn v4(s: &str) -> IpAddr {
    s.parse().unwrap()
}

#[test]
fn static_peers() {
    assert!(parse_static_peers(None).unwrap().is_empty());
    assert!(parse_static_peers(Some("")).unwrap().is_empty());
    assert!(parse_static_peers(Some(" ; ;")).unwrap().is_empty());
    assert_eq!(
        parse_static_peers(Some("10.77.0.2")).unwrap(),
        [v4("10.77.0.2")]
    );
    // rcl's separator; blanks around entries, empty entries and repeats do not count.
    assert_eq!(
        parse_static_peers(Some(" 192.168.0.1 ;;10.0.0.7;192.168.0.1; ")).unwrap(),
        [v4("192.168.0.1"), v4("10.0.0.7")]
    );
    // Host names are resolved (`localhost` comes from /etc/hosts, no DNS).
    assert!(parse_static_peers(Some("localhost"))
        .unwrap()
        .contains(&v4("127.0.0.1")));
    for (bad, why) in [
        ("10.0.0.1,10.0.0.2", "neither"),
        ("300.1.2.3;", "neither"),
        ("fe80::1", "IPv6"),
        ("-peer", "neither"),
        ("my host", "neither"),
    ] {
        let e = match parse_static_peers(Some(bad)) {
            Err(e) => e.to_string(),
            Ok(p) => panic!("`{bad}` accepted as {p:?}"),
        };
        assert!(e.contains("ROS_STATIC_PEERS"), "{e}");
        assert!(e.contains(why) || e.contains("resolve"), "`{bad}`: {e}");
    }
}

#[test]
fn host_names() {
    for good in ["localhost", "robot-1", "a.b.example", "x1"] {
        assert!(is_host_name(good), "{good}");
    }
    for bad in [
        "",
        "10.0.0.300",
        "a..b",
        "-a",
        "a-",
        "a b",
        "a,b",
        "a_b",
        &"x".repeat(64),
    ] {
        assert!(!is_host_name(bad), "{bad}");
    }
}

#[test]
fn rcl_rules() {
    let peers = || vec![v4("10.77.0.2"), v4("127.0.0.1"), v4("192.168.1.9")];
    let used = [Ipv4Addr::new(10, 77, 0, 2), Ipv4Addr::new(192, 168, 1, 9)];
    // Used with every range but OFF (ROS 2's discovery table: LOCALHOST plus static peers
    // reaches them), without the loopback entry.
    for range in [
        DiscoveryRange::Subnet,
        DiscoveryRange::SystemDefault,
        DiscoveryRange::Localhost,
    ] {
        assert_eq!(peers_in_use(peers(), range, false), used, "{range:?}");
    }
    assert!(peers_in_use(peers(), DiscoveryRange::Off, false).is_empty());
    // The deprecated ROS_LOCALHOST_ONLY=1 switches them off whatever the range says.
    assert!(peers_in_use(peers(), DiscoveryRange::Subnet, true).is_empty());
    assert!(peers_in_use(Vec::new(), DiscoveryRange::Subnet, false).is_empty());
}

#[test]
fn rtps_ports() {
    // RTPS 2.x default port numbers: 7400 + 250·domain + 10 + 2·participant id.
    assert_eq!(spdp_unicast_port(0, 0), 7410);
    assert_eq!(spdp_unicast_port(0, 1), 7412);
    assert_eq!(spdp_unicast_port(1, 0), 7660);
    // The largest domain ROS 2 allows still has room for the relay slots and peer ids.
    assert_eq!(spdp_unicast_port(232, PEER_PARTICIPANT_IDS - 1), 65_432);
    // Relay slots are inside the ids RustDDS announces to on loopback.
    assert!(RELAY_SLOTS.end == LOCALHOST_PARTICIPANT_IDS && !RELAY_SLOTS.is_empty());
    let d = destinations(7, &[Ipv4Addr::new(10, 0, 0, 1), Ipv4Addr::new(10, 0, 0, 2)]);
    assert_eq!(d.len(), 2 * usize::from(PEER_PARTICIPANT_IDS));
    assert_eq!(d[0], SocketAddr::from(([10, 0, 0, 1], 7400 + 1750 + 10)));
    assert_eq!(d[1], SocketAddr::from(([10, 0, 0, 1], 7400 + 1750 + 12)));
    assert_eq!(
        d[usize::from(PEER_PARTICIPANT_IDS)],
        SocketAddr::from(([10, 0, 0, 2], 7400 + 1750 + 10))
    );
}

#[test]
fn localhost_only_networks() {
    // Without peers a localhost participant stays on loopback.
    assert_eq!(advertised_networks(&[]), [IpAddr::V4(Ipv4Addr::LOCALHOST)]);
}

fn rtps_datagram(tag: u8) -> Vec<u8> {
    let mut d = b"RTPS\x02\x04\x01\x0f".to_vec();
    d.extend([tag; 24]);
    d
}

/// The forwarding loop on loopback sockets with ephemeral ports (no DDS, no well-known
/// port): RTPS datagrams reach every target unchanged, anything else is dropped.
#[test]
fn forwards_rtps_datagrams_unchanged() {
    let local = |_| UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
    let (relay, sender, peer_a, peer_b, announcer) =
        (local(0), local(1), local(2), local(3), local(4));
    relay
        .set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    for p in [&peer_a, &peer_b] {
        p.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    }
    let targets = vec![peer_a.local_addr().unwrap(), peer_b.local_addr().unwrap()];
    let to = relay.local_addr().unwrap();
    let sender_addr = sender.local_addr().unwrap();
    announcer
        .send_to(b"not rtps at all, long enough", to)
        .unwrap();
    announcer.send_to(&rtps_datagram(1), to).unwrap();
    announcer.send_to(&rtps_datagram(2), to).unwrap();
    // Returns when the relay socket's read times out (no more announcements).
    std::thread::spawn(move || forward(&relay, &sender, || targets.clone()))
        .join()
        .unwrap();
    let mut buf = [0u8; 256];
    for p in [&peer_a, &peer_b] {
        for tag in [1, 2] {
            let (n, from) = p.recv_from(&mut buf).unwrap();
            assert_eq!(&buf[..n], rtps_datagram(tag), "tag {tag}");
            assert_eq!(from, sender_addr);
        }
    }
    assert!(is_rtps(&rtps_datagram(0)));
    assert!(!is_rtps(b"RTPS\x01\x00"));
    assert!(!is_rtps(b"RTPX\x02\x04\x01\x0f0123456789abcdef"));
}
