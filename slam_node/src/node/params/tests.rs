use super::*;
use crate::config::{AssociationMode, FilterMode, MotionModelKind};

fn resolve(argv: &[&str]) -> Result<SlamNodeSettings, SettingsError> {
    let args = RosArgs::parse(argv.iter().copied()).unwrap();
    resolve_settings(&args, "/slam_node", &[]).map(|(s, _)| s)
}

#[test]
fn defaults_are_valid() {
    let s = resolve(&[]).unwrap();
    assert_eq!(s.node, NodeParams::default());
    assert_eq!(s.filter, default_filter_config());
    assert!(!s.use_sim_time);
    assert!(settings_warnings(&s).is_empty());
}

#[test]
fn command_line_sets_nested_filter_and_node_keys() {
    let s = resolve(&[
        "--ros-args",
        "-p",
        "motion_noise_std.v_mps:=0.3",
        "-p",
        "motion_model:=velocity",
        "-p",
        "initial_pose:=[4, 0.0, 1.5]",
        "-p",
        "odometry_source:=twist",
        "-p",
        "use_sim_time:=true",
        "-p",
        "sensor_noise_override.range_m:=0.2",
        "-p",
        "sensor_noise_override.bearing_rad:=0.05",
        "-p",
        "mode:=odometry_only",
    ])
    .unwrap();
    assert_eq!(s.filter.motion_noise_std.v_mps, 0.3);
    assert_eq!(s.filter.motion_model, MotionModelKind::Velocity);
    assert_eq!(s.filter.mode, FilterMode::OdometryOnly);
    assert_eq!(s.node.initial_pose, [4.0, 0.0, 1.5]);
    assert_eq!(s.node.odometry_source, OdometrySource::Twist);
    assert_eq!(
        s.node.sensor_noise_override,
        Some(ObservationNoiseStd {
            range_m: 0.2,
            bearing_rad: 0.05
        })
    );
    assert!(s.use_sim_time);
}

#[test]
fn unknown_and_invalid_parameters_fail_clearly() {
    let e = resolve(&["--ros-args", "-p", "no_such_param:=1"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`no_such_param`") && e.contains("map_frame"),
        "{e}"
    );
    let e = resolve(&["--ros-args", "-p", "motion_noise_std.typo:=1.0"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("motion_noise_std.typo"), "{e}");
    let e = resolve(&["--ros-args", "-p", "odometry_source:=wheels"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("odometry_source"), "{e}");
    let e = resolve(&["--ros-args", "-p", "map_publish_rate_hz:=-1.0"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("map_publish_rate_hz"), "{e}");
    let e = resolve(&["--ros-args", "-p", "diagnostics_rate_hz:=-0.5"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("diagnostics_rate_hz"), "{e}");
    let nan = NodeParams {
        diagnostics_rate_hz: f64::NAN,
        ..NodeParams::default()
    };
    assert!(nan.validate().unwrap_err().contains("diagnostics_rate_hz"));
    let e = resolve(&["--ros-args", "-p", "observation_noise_std.range_m:=0.0"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("observation_noise_std.range_m"), "{e}");
    let e = resolve(&["--ros-args", "-p", "sensor_noise_override.range_m:=0.2"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("bearing_rad"), "{e}");
}

#[test]
fn the_time_jump_threshold_must_exceed_the_detection_latency() {
    for bad in ["1.0", "0.5", "-1.0"] {
        let e = resolve(&["--ros-args", "-p", &format!("time_jump_reset_s:={bad}")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("time_jump_reset_s"), "{bad}: {e}");
    }
    let s = resolve(&["--ros-args", "-p", "time_jump_reset_s:=0.0"]).unwrap();
    assert_eq!(s.node.time_jump_reset_s, 0.0);
    let s = resolve(&[
        "--ros-args",
        "-p",
        "time_jump_reset_s:=5.0",
        "-p",
        "max_detection_latency_s:=4.0",
    ])
    .unwrap();
    assert_eq!(s.node.time_jump_reset_s, 5.0);
}

#[test]
fn shipped_params_file_parses() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../config/slam_node.yaml");
    let s = resolve(&["--ros-args", "--params-file", path]).unwrap();
    assert_eq!(s.node, NodeParams::default());
    assert_eq!(s.filter.association, AssociationMode::Known);
}

#[test]
fn embedded_values_sit_between_defaults_and_the_command_line() {
    let mut cfg = default_filter_config();
    cfg.motion_model = MotionModelKind::Velocity;
    cfg.motion_noise_std.v_mps = 0.7;
    let mut embedded = filter_config_params(&cfg);
    embedded.push(("map_frame".into(), Value::from("world")));
    let args = RosArgs::parse(["--ros-args", "-p", "motion_noise_std.v_mps:=0.9"]).unwrap();
    let (s, _) = resolve_settings(&args, "/slam_node", &embedded).unwrap();
    assert_eq!(s.filter.motion_model, MotionModelKind::Velocity);
    assert_eq!(s.filter.motion_noise_std.v_mps, 0.9);
    assert_eq!(s.node.map_frame, "world");
}
