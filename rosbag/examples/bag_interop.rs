//! Bag interop helper for the Python checks in tests/interop/test_bags.py.
//!
//! ```text
//! bag_interop write-sample BAG_DIR EXPECTED_JSON [none|zstd|lz4]
//!     writes a bag with one topic of every type the nodes publish, and a JSON file of the
//!     values written: {"topics": {name: {type, qos: [...]}}, "messages": [{topic,
//!     log_time_ns, publish_time_ns, value}]}
//! bag_interop dump BAG
//!     reads a bag (ours or another tool's) and prints the same JSON layout, each message
//!     decoded into its msgs type
//! ```
//!
//! Values are serde_json renderings of the msgs types, whose field names are the .msg
//! names; float32 values are chosen exactly representable, so that every reader's decoded
//! number equals the written one.

use std::collections::BTreeMap;
use std::process::ExitCode;

use msgs::builtin_interfaces::{Duration, Time};
use msgs::ekf_slam_msgs::{Associations, EvaluationState, SlamState, UpdateDetails};
use msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Transform,
    TransformStamped, Vector3,
};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::{Odometry, Path};
use msgs::rosgraph_msgs::Clock;
use msgs::sensor_msgs::CompressedImage;
use msgs::std_msgs::{ColorRGBA, Header};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use rosbag::{Bag, BagError, BagWriter, Compression, QosProfile, RosMessage, WriterOptions};
use serde_json::{json, Value};

type Decoder = fn(&Bag, &rosbag::BagMessage) -> Result<Value, BagError>;

fn decoder<M: RosMessage + serde::de::DeserializeOwned + serde::Serialize>() -> (String, Decoder) {
    (M::ros_type_name(), |bag, m| {
        Ok(serde_json::to_value(bag.decode::<M>(m)?).expect("msgs types serialize"))
    })
}

fn decoders() -> BTreeMap<String, Decoder> {
    BTreeMap::from([
        decoder::<Odometry>(),
        decoder::<ObservationRangeBearing>(),
        decoder::<PoseStamped>(),
        decoder::<PoseWithCovarianceStamped>(),
        decoder::<Path>(),
        decoder::<TFMessage>(),
        decoder::<MarkerArray>(),
        decoder::<Clock>(),
        decoder::<SlamState>(),
        decoder::<EvaluationState>(),
        decoder::<Associations>(),
        decoder::<UpdateDetails>(),
    ])
}

fn stamp(k: i64) -> Header {
    Header::new(
        Time::from_nanos(1_700_000_000_000_000_000 + k * 50_000_000),
        "map",
    )
}

fn qos_json(q: &QosProfile) -> Value {
    json!({
        "history": q.history.as_str(),
        "depth": q.depth,
        "reliability": q.reliability.as_str(),
        "durability": q.durability.as_str(),
    })
}

/// One message of every published type, with non-trivial values.
struct Sample {
    messages: Vec<(&'static str, u64, Value, Vec<u8>)>,
    topics: Vec<(&'static str, String, QosProfile)>,
}

impl Sample {
    fn push<M: RosMessage + serde::Serialize>(
        &mut self,
        topic: &'static str,
        qos: QosProfile,
        t: u64,
        m: M,
    ) {
        if !self.topics.iter().any(|(n, _, _)| *n == topic) {
            self.topics.push((topic, M::ros_type_name(), qos));
        }
        let value = serde_json::to_value(&m).expect("msgs types serialize");
        self.messages
            .push((topic, t, value, msgs::to_cdr(&m).expect("serializes")));
    }
}

fn sample() -> Sample {
    let mut s = Sample {
        messages: Vec::new(),
        topics: Vec::new(),
    };
    let t0 = 1_700_000_000_000_000_000u64;
    let reliable = QosProfile::reliable(100);
    for k in 0..3i64 {
        let t = t0 + k as u64 * 50_000_000;
        s.push(
            "/clock",
            QosProfile::best_effort(1),
            t,
            Clock {
                clock: stamp(k).stamp,
            },
        );
        let mut odom = Odometry {
            header: Header::new(stamp(k).stamp, "odom"),
            child_frame_id: "base_link".into(),
            ..Default::default()
        };
        odom.pose.pose = Pose::from_xy_yaw(0.1 * k as f64, -0.25, 0.3 * k as f64 - 3.0);
        odom.pose.covariance = std::array::from_fn(|i| i as f64 * 1e-3 - 0.01);
        odom.twist.twist.linear.x = 1.5;
        odom.twist.twist.angular.z = -0.2;
        odom.twist.covariance[35] = 4e-4;
        s.push("/odom", reliable, t + 1, odom);
        let sensed_data = (0..k)
            .map(|i| SingleRangeBearingObservation {
                range: 2.0 + i as f64 / 3.0,
                yaw: -1.0 + 0.7 * i as f64,
                pitch: 0.0,
                id: if i == 1 {
                    SingleRangeBearingObservation::INVALID_LANDMARK_ID
                } else {
                    40 + i as i32
                },
            })
            .collect();
        s.push(
            "/landmark_detections",
            reliable,
            t + 2,
            ObservationRangeBearing {
                header: Header::new(stamp(k).stamp, "base_link"),
                sensor_pose_on_robot: Pose::from_xy_yaw(0.2, 0.0, 0.0),
                min_sensor_distance: 0.1,
                max_sensor_distance: 12.0,
                sensor_std_range: 0.1,
                sensor_std_yaw: 0.035,
                sensor_std_pitch: 0.0,
                sensed_data,
            },
        );
    }
    let pose = Pose::from_xy_yaw(4.0, 0.5, std::f64::consts::FRAC_PI_2);
    let mut pwc = PoseWithCovariance {
        pose,
        ..Default::default()
    };
    pwc.covariance[0] = 0.04;
    pwc.covariance[7] = 0.09;
    pwc.covariance[35] = 0.0025;
    s.push(
        "/slam/pose",
        reliable,
        t0 + 10,
        PoseWithCovarianceStamped {
            header: stamp(0),
            pose: pwc,
        },
    );
    s.push(
        "/truth/pose",
        reliable,
        t0 + 11,
        PoseStamped {
            header: stamp(0),
            pose,
        },
    );
    s.push(
        "/slam/path",
        QosProfile::reliable(1).transient_local(),
        t0 + 12,
        Path {
            header: stamp(1),
            poses: vec![
                PoseStamped {
                    header: stamp(0),
                    pose,
                },
                PoseStamped {
                    header: stamp(1),
                    pose: Pose::default(),
                },
            ],
        },
    );
    s.push(
        "/tf",
        QosProfile::reliable(100),
        t0 + 13,
        TFMessage {
            transforms: vec![TransformStamped {
                header: stamp(0),
                child_frame_id: "odom".into(),
                transform: Transform {
                    translation: Vector3::new(0.5, -0.5, 0.0),
                    rotation: pose.orientation,
                },
            }],
        },
    );
    s.push(
        "/tf_static",
        QosProfile::reliable(1).transient_local(),
        t0 + 14,
        TFMessage::default(),
    );
    s.push(
        "/slam/markers",
        QosProfile::reliable(1).transient_local(),
        t0 + 15,
        MarkerArray {
            markers: vec![
                Marker {
                    header: stamp(0),
                    ns: "landmarks — ü".into(),
                    id: 3,
                    type_: Marker::SPHERE,
                    action: Marker::ADD,
                    pose,
                    scale: Vector3::new(0.2, 0.2, 0.01),
                    color: ColorRGBA::new(0.25, 0.5, 0.75, 1.0),
                    lifetime: Duration {
                        sec: 2,
                        nanosec: 500,
                    },
                    frame_locked: true,
                    points: vec![Point::new(1.0, 2.0, 3.0)],
                    colors: vec![ColorRGBA::new(1.0, 0.0, 0.5, 0.125)],
                    texture_resource: String::new(),
                    texture: CompressedImage {
                        header: stamp(0),
                        format: "png".into(),
                        data: vec![0, 1, 254, 255],
                    },
                    uv_coordinates: vec![UVCoordinate { u: 0.5, v: -0.25 }],
                    text: "L3".into(),
                    mesh_resource: String::new(),
                    mesh_file: MeshFile {
                        filename: "m.stl".into(),
                        data: vec![7, 8],
                    },
                    mesh_use_embedded_materials: false,
                },
                Marker {
                    header: stamp(0),
                    action: Marker::DELETEALL,
                    ..Default::default()
                },
            ],
        },
    );
    s.push(
        "/slam/state",
        QosProfile::reliable(10),
        t0 + 16,
        SlamState {
            header: stamp(1),
            landmark_ids: vec![7, 9],
            mean: vec![4.0, 0.5, 1.5, 1.0, 2.0, -3.0, 4.0],
            covariance_layout: SlamState::COVARIANCE_FULL,
            covariance: (0..49)
                .map(|i| {
                    if i % 8 == 0 {
                        0.01 * (1 + i / 8) as f64
                    } else {
                        1e-5 * i as f64
                    }
                })
                .collect(),
        },
    );
    s.push(
        "/slam/evaluation",
        QosProfile::reliable(10),
        t0 + 17,
        EvaluationState {
            header: stamp(1),
            position_error_m: 0.075,
            heading_error_rad: -0.0574,
            map_rms_m: 0.542,
            landmarks_mapped: 4,
            landmarks_total: 4,
            pose_nees: 2.86,
            wrong_associations: 0,
        },
    );
    s.push(
        "/slam/associations",
        QosProfile::reliable(10),
        t0 + 18,
        Associations {
            header: stamp(1),
            outcomes: vec![
                Associations::UPDATED,
                Associations::INITIALIZED,
                Associations::REJECTED,
            ],
            landmark_ids: vec![7, 9, -1],
            reject_reasons: vec![String::new(), String::new(), "innovation_gate".into()],
            confirmed_ids: vec![9],
            removed_ids: vec![],
            nis_dof: 2,
            nis: 0.5,
            innovation_log_det: -3.0,
        },
    );
    // One fused detection; the placement arrays, NaN in the node's messages, are zeros
    // here so that the JSON comparison (no NaN in JSON) sees every field.
    let seq = |k: usize, base: f64| (0..k).map(|j| base + 0.25 * j as f64).collect::<Vec<_>>();
    s.push(
        "/slam/update",
        QosProfile::reliable(10),
        t0 + 19,
        UpdateDetails {
            header: stamp(1),
            jacobians: "invariant".into(),
            prior_pose: [1.0, 2.0, 0.5],
            nis_dof: 2,
            nis: 0.5,
            prior_state_rows: vec![0, 1, 2, 3, 4],
            prior_mean: seq(5, 1.0),
            prior_covariance: seq(25, 0.01),
            outcomes: vec![UpdateDetails::UPDATED],
            landmark_ids: vec![7],
            reject_reasons: vec![String::new()],
            measured: vec![3.5, 0.25],
            state_indices: vec![3],
            fused_rows: vec![UpdateDetails::ROW_RANGE | UpdateDetails::ROW_BEARING],
            predicted: vec![3.4, 0.24],
            innovation: vec![0.1, 0.01],
            innovation_covariance: seq(4, 0.02),
            measurement_noise: vec![0.01, 0.0, 0.0, 0.0012],
            detection_nis: vec![0.5],
            h_robot: seq(6, -1.0),
            h_landmark: seq(4, 0.5),
            gain_robot: seq(6, 0.1),
            gain_landmark: seq(4, 0.2),
            landmark_position: vec![0.0; 2],
            g_robot: vec![0.0; 6],
            g_measurement: vec![0.0; 4],
            robot_covariance: vec![0.0; 9],
            landmark_covariance: vec![0.0; 4],
            landmark_robot_covariance: vec![0.0; 6],
        },
    );
    s
}

fn write_sample(dir: &str, expected: &str, compression: Compression) -> Result<(), BagError> {
    let s = sample();
    let mut w = BagWriter::create(
        dir,
        WriterOptions {
            compression,
            ..Default::default()
        },
    )?;
    let mut ids = BTreeMap::new();
    let mut topics = serde_json::Map::new();
    for (name, type_name, qos) in &s.topics {
        ids.insert(*name, w.add_topic(name, type_name, &[*qos])?);
        topics.insert(
            name.to_string(),
            json!({"type": type_name, "qos": [qos_json(qos)]}),
        );
    }
    let mut messages = Vec::new();
    for (topic, t, value, cdr) in &s.messages {
        w.write_raw(ids[topic], *t, *t, cdr)?;
        messages
            .push(json!({"topic": topic, "log_time_ns": t, "publish_time_ns": t, "value": value}));
    }
    w.finish()?;
    let doc = json!({"topics": topics, "messages": messages});
    std::fs::write(expected, serde_json::to_string_pretty(&doc).expect("JSON")).map_err(|e| {
        BagError::Io {
            path: expected.into(),
            source: e,
        }
    })
}

fn dump(path: &str) -> Result<Value, BagError> {
    let bag = Bag::open(path)?;
    let decoders = decoders();
    let topics: serde_json::Map<String, Value> = bag
        .topics()
        .iter()
        .map(|t| {
            let qos: Vec<Value> = t.offered_qos_profiles.iter().map(qos_json).collect();
            (t.name.clone(), json!({"type": t.type_name, "qos": qos, "message_count": t.message_count, "type_description_hash": t.type_description_hash}))
        })
        .collect();
    let mut messages = Vec::new();
    for m in bag.messages() {
        let topic = &bag.topics()[m.topic];
        let value = match decoders.get(&topic.type_name) {
            Some(decode) => decode(&bag, m)?,
            None => Value::Null,
        };
        messages.push(json!({"topic": topic.name, "log_time_ns": m.log_time_ns, "publish_time_ns": m.publish_time_ns, "value": value}));
    }
    Ok(json!({"topics": topics, "messages": messages}))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["write-sample", dir, expected, ref rest @ ..] => {
            let compression = match rest.first().copied().unwrap_or("none") {
                "none" => Compression::None,
                "zstd" => Compression::Zstd,
                "lz4" => Compression::Lz4,
                other => {
                    eprintln!("bag_interop: unknown compression {other:?}");
                    return ExitCode::from(2);
                }
            };
            write_sample(dir, expected, compression)
        }
        ["dump", path] => dump(path).map(|doc| println!("{doc}")),
        _ => {
            eprintln!(
                "usage: bag_interop write-sample BAG_DIR EXPECTED_JSON [none|zstd|lz4] | dump BAG"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bag_interop: {e}");
            ExitCode::FAILURE
        }
    }
}
