use super::*;
use crate::qos::{clock, keep_last, latched, sensor_reliable};

const RELIABLE_VOLATILE: Offer = Offer {
    reliable: true,
    transient_local: false,
};
const BEST_EFFORT_VOLATILE: Offer = Offer {
    reliable: false,
    transient_local: false,
};

fn guid(n: u8) -> GUID {
    GUID::from_bytes([n; 16])
}

fn remote(topic: &str, n: u8, offer: Offer) -> Remote {
    Remote {
        dds_name: dds_topic_name(topic),
        guid: guid(n),
        offer,
    }
}

#[test]
fn the_rxo_rules_for_reliability_and_durability() {
    let tl = |reliable| Offer {
        reliable,
        transient_local: true,
    };
    // A best-effort, volatile reader takes every writer.
    for w in [RELIABLE_VOLATILE, BEST_EFFORT_VOLATILE, tl(true), tl(false)] {
        assert_eq!(incompatibility(BEST_EFFORT_VOLATILE, w), None, "{w:?}");
    }
    assert_eq!(incompatibility(RELIABLE_VOLATILE, RELIABLE_VOLATILE), None);
    assert_eq!(incompatibility(RELIABLE_VOLATILE, tl(true)), None);
    let why = incompatibility(RELIABLE_VOLATILE, BEST_EFFORT_VOLATILE).unwrap();
    assert!(why.contains("requests reliable"), "{why}");
    let why = incompatibility(tl(true), RELIABLE_VOLATILE).unwrap();
    assert!(why.contains("requests transient local"), "{why}");
    let both = incompatibility(tl(true), BEST_EFFORT_VOLATILE).unwrap();
    assert!(
        both.contains("reliable") && both.contains("transient local"),
        "{both}"
    );
}

#[test]
fn offers_of_the_presets_and_the_dds_defaults_of_absent_policies() {
    assert_eq!(Offer::of(&sensor_reliable(10)), RELIABLE_VOLATILE);
    assert_eq!(Offer::of(&clock()), BEST_EFFORT_VOLATILE);
    assert!(Offer::of(&latched()).transient_local);
    // Absent from discovery: writers default to reliable, readers to best effort.
    assert!(Offer::discovered(None, None, true).reliable);
    assert!(!Offer::discovered(None, None, false).reliable);
    assert!(Offer::discovered(None, Some(policy::Durability::Transient), true).transient_local);
}

#[test]
fn each_incompatible_remote_endpoint_is_reported_once_with_the_hint() {
    let mut watch = QosWatch::new();
    watch.subscription(
        "/odom",
        &sensor_reliable(10),
        "set input_reliability: best_effort",
    );
    watch.publication("/clock", &clock(), "subscribe /clock best effort");
    let writers = [
        remote("/odom", 1, BEST_EFFORT_VOLATILE),
        remote("/odom", 2, RELIABLE_VOLATILE),
        remote("/other", 3, BEST_EFFORT_VOLATILE),
    ];
    let readers = [
        remote("/clock", 4, RELIABLE_VOLATILE),
        remote("/clock", 5, BEST_EFFORT_VOLATILE),
    ];
    let first = watch.check_remotes(&writers, &readers);
    assert_eq!(first.len(), 2, "{first:#?}");
    assert!(
        first[0].starts_with("/odom: a publisher (best effort, volatile)"),
        "{}",
        first[0]
    );
    assert!(
        first[0].ends_with("set input_reliability: best_effort"),
        "{}",
        first[0]
    );
    assert!(
        first[1].starts_with("/clock: a subscription (reliable, volatile)"),
        "{}",
        first[1]
    );
    assert!(
        first[1].contains("this publisher (best effort, volatile)"),
        "{}",
        first[1]
    );
    assert!(watch.check_remotes(&writers, &readers).is_empty());
    // A new incompatible endpoint is reported.
    let more = [remote("/odom", 6, BEST_EFFORT_VOLATILE)];
    assert_eq!(watch.check_remotes(&more, &[]).len(), 1);
}

#[test]
fn a_best_effort_subscription_matches_everything() {
    let mut watch = QosWatch::new();
    let be = keep_last(
        ros2_client::qos::Reliability::BestEffort,
        Durability::Volatile,
        10,
    );
    watch.subscription("/odom", &be, "");
    let writers = [
        remote("/odom", 1, BEST_EFFORT_VOLATILE),
        remote("/odom", 2, RELIABLE_VOLATILE),
    ];
    assert!(watch.check_remotes(&writers, &[]).is_empty());
}
