use super::*;

#[test]
fn domain_ids() {
    assert_eq!(parse_domain_id(None).unwrap(), 0);
    assert_eq!(parse_domain_id(Some("")).unwrap(), 0);
    assert_eq!(parse_domain_id(Some("42")).unwrap(), 42);
    assert_eq!(parse_domain_id(Some(" 7 ")).unwrap(), 7);
    assert_eq!(parse_domain_id(Some("232")).unwrap(), 232);
    for bad in ["233", "-1", "abc", "4.0", "99999999999999999999999"] {
        let e = parse_domain_id(Some(bad)).unwrap_err().to_string();
        assert!(e.contains(&format!("`{bad}`")), "{e}");
        assert!(e.contains("ROS_DOMAIN_ID"), "{e}");
    }
}

#[test]
fn discovery_ranges() {
    assert_eq!(parse_discovery_range(None).unwrap(), DiscoveryRange::Subnet);
    assert_eq!(
        parse_discovery_range(Some("")).unwrap(),
        DiscoveryRange::Subnet
    );
    assert_eq!(
        parse_discovery_range(Some("LOCALHOST")).unwrap(),
        DiscoveryRange::Localhost
    );
    assert_eq!(
        parse_discovery_range(Some("OFF")).unwrap(),
        DiscoveryRange::Off
    );
    assert_eq!(
        parse_discovery_range(Some("SYSTEM_DEFAULT")).unwrap(),
        DiscoveryRange::SystemDefault
    );
    let e = parse_discovery_range(Some("localhost"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`localhost`") && e.contains("LOCALHOST"), "{e}");
    assert!(DiscoveryRange::Off.is_localhost_only());
    assert!(!DiscoveryRange::SystemDefault.is_localhost_only());
    assert_eq!(
        resolve_discovery_range(Some("SUBNET"), Some("1")).unwrap(),
        DiscoveryRange::Localhost
    );
    assert_eq!(
        resolve_discovery_range(Some("SUBNET"), Some("0")).unwrap(),
        DiscoveryRange::Subnet
    );
}

#[test]
fn out_of_range_settings_are_rejected_before_any_socket() {
    let Err(e) = make_context(&ContextSettings {
        domain_id: 500,
        localhost_only: true,
    }) else {
        panic!("domain 500 accepted")
    };
    assert!(matches!(e, RuntimeError::InvalidDomainId { .. }), "{e}");
}

#[test]
fn static_peers() {
    let v4 = |s: &str| s.parse::<IpAddr>().unwrap();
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
