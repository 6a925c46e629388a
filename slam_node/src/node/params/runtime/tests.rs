use ros2_client::ParameterValue as P;
use ros_runtime::RosArgs;

use super::*;
use crate::node::params::resolve_settings;

fn start() -> RuntimeParams {
    let args = RosArgs::parse(std::iter::empty::<&str>()).unwrap();
    let (settings, params) = resolve_settings(&args, "/slam_node", &[]).unwrap();
    RuntimeParams::new(params, settings)
}

fn set(p: &mut RuntimeParams, name: &str, v: P) -> Result<(), String> {
    p.set(&[(name.to_owned(), v)])
}

/// A descriptor's range is what the validation enforces: its bounds pass, the next value
/// out does not.
#[test]
fn ranges_agree_with_the_validation() {
    let names = RUNTIME
        .iter()
        .map(|(n, _, _)| *n)
        .chain(FIXED_RANGES.iter().map(|(n, _)| *n));
    for name in names {
        let check = |v: P, ok: bool| {
            let mut candidate = start().params.clone();
            candidate
                .set(name, yaml_of(&v), ParamOrigin::Other("test".into()))
                .unwrap();
            let r = settings_from_params(candidate);
            assert_eq!(r.is_ok(), ok, "{name} = {v:?}: {:?}", r.err());
        };
        match range_of(name).unwrap() {
            Range::Float(lo, _) => {
                check(P::Double(lo), true);
                check(P::Double(if lo > 0.0 { 0.0 } else { -1e-9 }), false);
            }
            Range::Int(lo, _) => {
                check(P::Integer(lo), true);
                check(P::Integer(lo - 1), false);
            }
        }
    }
}

#[test]
fn a_runtime_parameter_changes_the_settings() {
    let mut p = start();
    set(&mut p, "mahalanobis_threshold", P::Double(13.8)).unwrap();
    assert_eq!(p.settings().filter.mahalanobis_threshold, 13.8);
    let changed = p.take_changed().unwrap();
    assert_eq!(changed.filter.mahalanobis_threshold, 13.8);
    assert!(p.take_changed().is_none());
    set(&mut p, "map_publish_rate_hz", P::Integer(4)).unwrap();
    assert_eq!(p.settings().node.map_publish_rate_hz, 4.0);
}

#[test]
fn others_out_of_range_and_unknown_are_refused_with_the_reason() {
    let mut p = start();
    let e = set(&mut p, "input_reliability", P::String("reliable".into())).unwrap_err();
    assert!(e.contains("read-only at run time"), "{e}");
    let e = set(&mut p, "map_publish_rate_hz", P::Double(-1.0)).unwrap_err();
    assert!(
        e.contains("map_publish_rate_hz must be finite and ≥ 0"),
        "{e}"
    );
    let e = set(&mut p, "mahalanobis_threshold", P::String("x".into())).unwrap_err();
    assert!(e.contains("mahalanobis_threshold"), "{e}");
    let e = set(&mut p, "no_such", P::Boolean(true)).unwrap_err();
    assert!(e.contains("no parameter `no_such`"), "{e}");
    assert!(p.take_changed().is_none());
    assert_eq!(p.settings(), start().settings());
}

#[test]
fn descriptors_say_what_can_change_and_carry_ranges() {
    let p = start();
    let d = p
        .describe("mahalanobis_threshold", &P::Double(9.21))
        .unwrap();
    assert!(!d.read_only);
    assert_eq!(d.r#type, rcl::parameter_type::DOUBLE);
    assert_eq!(d.floating_point_range.len(), 1);
    assert!(d.description.contains("Mahalanobis"));
    let d = p.describe("odom_qos_depth", &P::Integer(1000)).unwrap();
    assert!(d.read_only);
    assert_eq!(d.integer_range[0].from_value, 1);
    assert!(p.describe("no_such", &P::Boolean(true)).is_none());
}

#[test]
fn whole_numbers_of_float_parameters_are_declared_as_floats() {
    let args = RosArgs::parse(["--ros-args", "-p", "map_publish_rate_hz:=2"]).unwrap();
    let (_, params) = resolve_settings(&args, "/slam_node", &[]).unwrap();
    assert_eq!(params.get("map_publish_rate_hz"), Some(&Value::from(2)));
    let params = floats_as_floats(params);
    assert_eq!(params.get("map_publish_rate_hz"), Some(&Value::from(2.0)));
    assert_eq!(
        params.get("odom_qos_depth").and_then(Value::as_i64),
        Some(1000)
    );
}
