use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{Point as P, Pose, Quaternion};
use msgs::std_msgs::Header;

use super::*;

fn check() -> DetectionCheck {
    DetectionCheck {
        base_frame: "base_link".into(),
        max_detections: 5,
        noise_override: None,
        fallback_noise: ObservationNoiseStd {
            range_m: 0.5,
            bearing_rad: 0.05,
        },
    }
}

fn det(range: f64, yaw: f64, id: i32) -> SingleRangeBearingObservation {
    SingleRangeBearingObservation {
        range,
        yaw,
        pitch: 0.0,
        id,
    }
}

fn msg(data: Vec<SingleRangeBearingObservation>) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(
            Time {
                sec: 3,
                nanosec: 250_000_000,
            },
            "base_link",
        ),
        sensor_pose_on_robot: Pose {
            position: P::new(0.2, -0.1, 0.5),
            orientation: Quaternion::from_yaw(0.3),
        },
        sensor_std_range: 0.1,
        sensor_std_yaw: 0.02,
        sensed_data: data,
        ..Default::default()
    }
}

#[test]
fn detections_convert_with_mount_noise_and_ids() {
    let c =
        detections_from_msg(&msg(vec![det(2.0, 0.5, 4), det(3.0, -1.0, -1)]), &check()).unwrap();
    assert!(c.dropped.is_empty() && !c.noise_fallback);
    let b = &c.batch;
    assert_eq!(b.stamp_ns, 3_250_000_000);
    assert_eq!(
        b.observations,
        vec![
            Observation {
                range_m: 2.0,
                bearing_rad: 0.5,
                id: Some(4)
            },
            Observation {
                range_m: 3.0,
                bearing_rad: -1.0,
                id: None
            }
        ]
    );
    assert_eq!((b.sensor.mount.x_m, b.sensor.mount.y_m), (0.2, -0.1));
    assert!((b.sensor.mount.yaw_rad - 0.3).abs() < 1e-15);
    assert_eq!(b.sensor.noise.range_m, 0.1);
    assert_eq!(b.sensor.noise.bearing_rad, 0.02);

    // The parameter override wins; an unusable message σ falls back.
    let mut ck = check();
    ck.noise_override = Some(ObservationNoiseStd {
        range_m: 1.0,
        bearing_rad: 0.1,
    });
    let c = detections_from_msg(&msg(vec![]), &ck).unwrap();
    assert_eq!(c.batch.sensor.noise.range_m, 1.0);
    let mut m = msg(vec![]);
    m.sensor_std_yaw = f64::NAN;
    let c = detections_from_msg(&m, &check()).unwrap();
    assert!(c.noise_fallback);
    assert_eq!(c.batch.sensor.noise, check().fallback_noise);
    // An identity sensor pose is exactly the zero mount.
    let mut m = msg(vec![]);
    m.sensor_pose_on_robot = Pose::default();
    let mount = detections_from_msg(&m, &check())
        .unwrap()
        .batch
        .sensor
        .mount;
    assert_eq!((mount.x_m, mount.y_m, mount.yaw_rad), (0.0, 0.0, 0.0));
}

#[test]
fn bad_detections_are_dropped_with_reasons() {
    let pi = std::f64::consts::PI;
    let data = vec![
        det(f64::NAN, 0.0, 1),
        det(1.0, f64::INFINITY, 2),
        det(-0.1, 0.0, 3),
        det(1.0, pi + 1e-9, 4),
        det(1.0, -pi, 5),
    ];
    let c = detections_from_msg(&msg(data), &check()).unwrap();
    assert_eq!(
        c.dropped,
        vec![
            (0, DropReason::NonFiniteDetection),
            (1, DropReason::NonFiniteDetection),
            (2, DropReason::NegativeRange),
            (3, DropReason::BearingOutOfRange)
        ]
    );
    assert_eq!(c.batch.observations.len(), 1);
    assert_eq!(c.batch.observations[0].id, Some(5));

    let c = detections_from_msg(
        &msg(vec![
            det(1.0, 0.0, 7),
            det(2.0, 0.0, -2),
            det(3.0, 0.0, 7),
            det(4.0, 0.0, -1),
            det(5.0, 0.0, -1),
        ]),
        &check(),
    )
    .unwrap();
    assert_eq!(
        c.dropped,
        vec![
            (0, DropReason::DuplicateId),
            (1, DropReason::InvalidId),
            (2, DropReason::DuplicateId)
        ]
    );
    // Several unknown-ID detections are fine.
    assert_eq!(c.batch.observations.len(), 2);

    let mut m = msg(vec![det(1.0, 0.0, 1); 6]);
    assert_eq!(
        detections_from_msg(&m, &check()),
        Err(DropReason::TooManyDetections)
    );
    m.sensed_data.truncate(1);
    m.header.frame_id = "laser".into();
    assert_eq!(
        detections_from_msg(&m, &check()),
        Err(DropReason::DetectionUnexpectedFrame)
    );
    m.header.frame_id = "base_link".into();
    m.sensor_pose_on_robot.orientation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    assert_eq!(
        detections_from_msg(&m, &check()),
        Err(DropReason::BadSensorPose)
    );
    m.sensor_pose_on_robot = Pose::default();
    m.sensor_pose_on_robot.position.x = f64::NAN;
    assert_eq!(
        detections_from_msg(&m, &check()),
        Err(DropReason::BadSensorPose)
    );
}

#[test]
fn detections_in_a_sensor_frame_take_its_pose_in_the_base_frame() {
    use nalgebra::{Isometry3, Vector3};
    // camera_link at (1, 0.5) in base_link, turned 90°; the message's sensor pose
    // (0.2, −0.1, yaw 0.3) is in camera_link.
    let camera = Isometry3::new(
        Vector3::new(1.0, 0.5, 0.3),
        Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
    );
    let mut m = msg(vec![det(2.0, 0.5, 4)]);
    m.header.frame_id = "camera_link".into();
    let mount = detections_from_msg_in_frame(&m, &check(), Some(&camera))
        .unwrap()
        .batch
        .sensor
        .mount;
    let expected = [1.0 + 0.1, 0.5 + 0.2, std::f64::consts::FRAC_PI_2 + 0.3];
    for (a, b) in [mount.x_m, mount.y_m, mount.yaw_rad].iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{mount:?} vs {expected:?}");
    }
    // In base_frame the transform is not used: today's mount exactly.
    m.header.frame_id = "base_link".into();
    assert_eq!(
        detections_from_msg_in_frame(&m, &check(), Some(&camera)),
        detections_from_msg(&m, &check())
    );
}
