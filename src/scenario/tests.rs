use super::*;

const GOOD: &str = r#"
name: t
description: d
seed: 1
simulation:
  landmarks: [{ id: 0, x_m: 0.0, y_m: 5.0 }]
  initial_pose: { x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }
  dt_s: 0.1
  steps: 10
  controls: { constant: { v_mps: 1.0, omega_radps: 0.1 } }
  odometry_noise_std: { v_mps: 0.1, omega_radps: 0.02 }
  sensor:
    period_s: 0.1
    max_range_m: 10.0
    noise_std: { range_m: 0.1, bearing_rad: 0.05 }
filter:
  motion_model: velocity
  motion_noise_std: { v_mps: 0.1, omega_radps: 0.02 }
  observation_noise_std: { range_m: 0.1, bearing_rad: 0.05 }
"#;

fn err(text: &str) -> ScenarioError {
    Scenario::from_yaml_str("dir/bad.yaml", text).unwrap_err()
}

#[test]
fn good_file_parses() {
    let s = Scenario::from_yaml_str("x.yaml", GOOD).unwrap();
    assert_eq!(s.simulation.total_steps(), 10);
}

#[test]
fn missing_key_names_file_and_full_path() {
    let e = err(&GOOD.replace("    max_range_m: 10.0\n", ""));
    let msg = e.to_string();
    assert!(msg.contains("dir/bad.yaml"), "{msg}");
    assert_eq!(e.key(), Some("simulation.sensor.max_range_m"), "{msg}");
    assert!(msg.contains("missing field"), "{msg}");
    // a missing top-level key
    let e = err(&GOOD.replace("seed: 1\n", ""));
    assert_eq!(e.key(), Some("seed"), "{e}");
}

#[test]
fn unknown_key_names_file_and_full_path() {
    let e = err(&GOOD.replace("max_range_m: 10.0", "max_rang_m: 10.0"));
    let msg = e.to_string();
    assert!(msg.contains("dir/bad.yaml"), "{msg}");
    assert!(msg.contains("simulation.sensor.max_rang_m"), "{msg}");
    assert!(msg.contains("unknown field"), "{msg}");
    let e = err(&GOOD.replace("  motion_model:", "  motion_modle:"));
    assert!(e.to_string().contains("filter.motion_modle"), "{e}");
}

#[test]
fn wrong_type_names_file_and_full_path() {
    let e = err(&GOOD.replace("dt_s: 0.1", "dt_s: fast"));
    let msg = e.to_string();
    assert!(msg.contains("dir/bad.yaml"), "{msg}");
    assert_eq!(e.key(), Some("simulation.dt_s"), "{msg}");
    let e = err(&GOOD.replace("landmarks: [{ id: 0,", "landmarks: [{ id: -1,"));
    assert_eq!(e.key(), Some("simulation.landmarks[0].id"), "{e}");
    let e = err(&GOOD.replace("motion_model: velocity", "motion_model: teleport"));
    assert_eq!(e.key(), Some("filter.motion_model"), "{e}");
}

#[test]
fn invalid_values_name_the_key() {
    let e = err(&GOOD.replace(
        "range_m: 0.1, bearing_rad: 0.05 }\nfilter",
        "range_m: -0.1, bearing_rad: 0.05 }\nfilter",
    ));
    assert_eq!(e.key(), Some("simulation.sensor.noise_std.range_m"), "{e}");
    assert!(e.to_string().contains("dir/bad.yaml"));
    let e = err(&GOOD.replace(
        "observation_noise_std: { range_m: 0.1",
        "observation_noise_std: { range_m: 0.0",
    ));
    assert_eq!(e.key(), Some("filter.observation_noise_std.range_m"), "{e}");
    let e = err(&GOOD.replace(
        "noise_std: { range_m: 0.1, bearing_rad: 0.05 }\nfilter",
        "noise_std: { range_m: 0.1, bearing_rad: 0.05 }\n    ids: withheld\nfilter",
    ));
    assert_eq!(e.key(), Some("filter.association"), "{e}");
}

#[test]
fn the_sensor_mount_is_the_same_in_both_sections() {
    let mounted = GOOD.replace(
        "noise_std: { range_m: 0.1, bearing_rad: 0.05 }\nfilter",
        "noise_std: { range_m: 0.1, bearing_rad: 0.05 }\n    \
         mount: { x_m: 0.2, y_m: 0.0, yaw_rad: 0.5 }\nfilter",
    );
    let e = err(&mounted);
    assert_eq!(e.key(), Some("filter.sensor_mount"), "{e}");
    let both = format!("{mounted}  sensor_mount: {{ x_m: 0.2, y_m: 0.0, yaw_rad: 0.5 }}\n");
    let s = Scenario::from_yaml_str("x.yaml", &both).unwrap();
    assert_eq!(s.simulation.sensor.mount.pose(), [0.2, 0.0, 0.5]);
}

#[test]
fn shipped_scenarios_load_by_name() {
    for name in ["lab_yard", "course_default", "q3_noise_equal"] {
        let s = Scenario::load_arg(name).unwrap();
        assert_eq!(s.name, name);
    }
    assert!(matches!(
        Scenario::load_arg("no_such_scenario"),
        Err(ScenarioError::NotFound { .. })
    ));
}
