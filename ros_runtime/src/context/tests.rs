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
        ..ContextSettings::default()
    }) else {
        panic!("domain 500 accepted")
    };
    assert!(matches!(e, RuntimeError::InvalidDomainId { .. }), "{e}");
}
