use super::*;

fn map() -> MapFile {
    // Numbers with long decimal expansions, a subnormal and a negative zero.
    MapFile::new(
        "map",
        Some([1.0 / 3.0, -2.0e-310, std::f64::consts::PI]),
        vec![7, 2],
        vec![0.1 + 0.2, -0.0, 1e300, 5.0 / 7.0],
        vec![
            0.3,
            0.01,
            1e-20,
            0.0, //
            0.01,
            0.2,
            0.0,
            1e-3, //
            1e-20,
            0.0,
            0.5,
            1.0 / 9.0, //
            0.0,
            1e-3,
            1.0 / 9.0,
            0.7,
        ],
    )
}

#[test]
fn yaml_round_trip_is_bit_for_bit() {
    let m = map();
    m.validate().unwrap();
    let back = MapFile::from_yaml(&m.to_yaml()).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back.landmark_mean), bits(&m.landmark_mean));
    assert_eq!(
        bits(&back.landmark_covariance),
        bits(&m.landmark_covariance)
    );
    assert_eq!(
        bits(&back.robot_pose.unwrap()),
        bits(&m.robot_pose.unwrap())
    );
    assert_eq!(back, m);
    assert!(m.to_yaml().contains("format: ekf_slam_map\nversion: 1\n"));
}

#[test]
fn bad_files_are_refused_with_the_reason() {
    let with = |f: &dyn Fn(&mut MapFile)| {
        let mut m = map();
        f(&mut m);
        m.validate().unwrap_err()
    };
    assert!(with(&|m| m.format = "x".into()).contains("not a map file"));
    assert!(with(&|m| m.version = 2).contains("version 2 is not supported"));
    assert!(with(&|m| m.landmark_ids = vec![7, 7]).contains("appears twice"));
    assert!(with(&|m| {
        m.landmark_mean.pop();
    })
    .contains("landmark_mean"));
    assert!(with(&|m| m.landmark_covariance[1] = 0.02).contains("not symmetric"));
    assert!(with(&|m| m.landmark_covariance[0] = 0.0).contains("not positive"));
    assert!(with(&|m| m.landmark_mean[0] = f64::NAN).contains("not finite"));
    let e = MapFile::from_yaml("format: ekf_slam_map\nversion: 1\n").unwrap_err();
    assert!(e.contains("not a valid map file"), "{e}");
    let e = MapFile::read(Path::new("/nonexistent/map.yaml")).unwrap_err();
    assert!(e.contains("cannot read /nonexistent/map.yaml"), "{e}");
}
