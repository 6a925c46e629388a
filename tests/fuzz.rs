//! `ekf-slam fuzz` at a short length: hostile and mutated inputs of every type slam_node
//! takes cause no panic, no NaN or ∞ in the state, no asymmetric `P`, no negative variance
//! and no unbounded queue, and every hostile class is actually rejected by the node's own rules (so each
//! check has inputs that could fail it). The full run is in docs/reliability.md.

use ekf_slam::fuzz::{self, inputs::Kind, Mode};
use slam_node::node::diagnostics::DropReason;

#[test]
fn twenty_thousand_hostile_inputs_cause_no_panic_and_no_nan() {
    let t = fuzz::run(20_000, 1, Mode::Both);
    assert_eq!(t.inputs, 20_000);
    let failures = format!("{:#?}", t.failures);
    assert_eq!(t.panics, 0, "{failures}");
    assert_eq!(t.nan, 0, "{failures}");
    assert_eq!(t.asymmetric, 0, "{failures}");
    assert_eq!(t.negative_variance, 0, "{failures}");
    assert_eq!(t.unbounded, 0, "{failures}");
    // Every drop reason of the node, the undecodable bytes among them; overload needs a
    // node busier than its input, which slam_node's own tests of the rule make.
    for reason in DropReason::ALL
        .into_iter()
        .filter(|r| *r != DropReason::DetectionOverload)
    {
        assert!(
            t.rejected(reason.as_str()) > 0,
            "no input was dropped as {reason}: {:#?}",
            t.rejected
        );
    }
    // The filter's own refusal of a first sighting that would overflow.
    assert!(t.rejected("filter:non_finite") > 0, "{:#?}", t.rejected);
    // Services and parameters: some requests refused, some carried out.
    for service in [
        "initialpose",
        "set_pose",
        "pause",
        "resume",
        "set_parameters",
    ] {
        assert!(t.rejected(service) > 0, "{service}: {:#?}", t.rejected);
        assert!(
            t.accepted.get(service).copied().unwrap_or(0) > 0,
            "{service}: {:#?}",
            t.accepted
        );
    }
    for warning in ["bad_transform", "sensor_noise_fallback", "time_jump"] {
        assert!(t.warnings.contains_key(warning), "{:#?}", t.warnings);
    }
    // The valid path was exercised too.
    assert!(t.accepted["detections_applied"] > 1000, "{:#?}", t.accepted);
    assert!(t.accepted["predictions"] > 1000, "{:#?}", t.accepted);
    // Every kind reached the node, and mutated bytes of every kind both decoded and not.
    for kind in Kind::ALL {
        let name = kind.as_str();
        assert!(
            t.fed.get(name).copied().unwrap_or(0) > 0,
            "{name} never fed"
        );
        let [made, decoded] = t.bytes[name];
        assert!(
            decoded > 0 && decoded < made,
            "{name}: {decoded} of {made} decoded"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_counts() {
    let a = fuzz::run(2_000, 7, Mode::Both);
    let b = fuzz::run(2_000, 7, Mode::Both);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let c = fuzz::run(2_000, 8, Mode::Both);
    assert_ne!(format!("{a:?}"), format!("{c:?}"));
}
