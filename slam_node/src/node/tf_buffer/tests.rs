use std::f64::consts::FRAC_PI_2;

use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{Quaternion as Q, Transform, TransformStamped, Vector3};
use msgs::std_msgs::Header;
use nalgebra::{Point3, Vector3 as V3};

use super::*;

fn xyyaw(x: f64, y: f64, yaw: f64) -> Transform3 {
    Isometry3::new(V3::new(x, y, 0.0), V3::new(0.0, 0.0, yaw))
}

fn close(a: [f64; 3], b: [f64; 3]) {
    for (u, v) in a.iter().zip(&b) {
        assert!((u - v).abs() < 1e-12, "{a:?} vs {b:?}");
    }
}

const S: i64 = 1_000_000_000;

#[test]
fn a_static_chain_composes_and_inverts() {
    let mut b = TfBuffer::default();
    b.insert("base_link", "mast", 0, xyyaw(1.0, 0.0, FRAC_PI_2), true)
        .unwrap();
    b.insert("mast", "camera_link", 0, xyyaw(0.5, 0.0, 0.0), true)
        .unwrap();
    // camera at mast (1, 0) rotated 90°, then 0.5 along the mast's x = base's y.
    let t = b.lookup("base_link", "camera_link", 123).unwrap();
    close(planar(&t), [1.0, 0.5, FRAC_PI_2]);
    let back = b.lookup("camera_link", "base_link", 123).unwrap();
    close(planar(&(t * back)), [0.0, 0.0, 0.0]);
    // Siblings: through the common parent.
    b.insert("base_link", "lidar", 0, xyyaw(-1.0, 0.0, 0.0), true)
        .unwrap();
    let t = b.lookup("lidar", "mast", 0).unwrap();
    close(planar(&t), [2.0, 0.0, FRAC_PI_2]);
    assert_eq!(b.lookup("mast", "mast", 0).unwrap(), Transform3::identity());
}

#[test]
fn three_d_chains_compose_in_full_before_the_planar_part() {
    // A camera mounted upside down (rolled 180°) and turned 30° on its mount: its yaw in
    // the base is −30°, where composing only the planar parts would give +30°.
    let mut b = TfBuffer::default();
    let flip = Isometry3::new(
        V3::new(0.0, 0.0, 1.0),
        V3::new(std::f64::consts::PI, 0.0, 0.0),
    );
    let turn = xyyaw(0.2, 0.0, 30f64.to_radians());
    b.insert("base_link", "flipped", 0, flip, true).unwrap();
    b.insert("flipped", "cam", 0, turn, true).unwrap();
    let t = b.lookup("base_link", "cam", 0).unwrap();
    assert!((t.to_homogeneous() - (flip * turn).to_homogeneous()).norm() < 1e-12);
    close(planar(&t), [0.2, 0.0, -30f64.to_radians()]);
    let p = t * Point3::new(0.0, 1.0, 0.0);
    assert!((p - Point3::new(0.2 - 0.5, -(0.75f64.sqrt()), 1.0)).norm() < 1e-12);
}

#[test]
fn dynamic_edges_interpolate_linearly_and_by_slerp() {
    let mut b = TfBuffer::default();
    b.insert("odom", "base_link", 2 * S, xyyaw(2.0, 0.0, 1.0), false)
        .unwrap();
    b.insert("odom", "base_link", 0, xyyaw(0.0, 0.0, 0.0), false)
        .unwrap();
    let t = b.lookup("odom", "base_link", S / 2).unwrap();
    close(planar(&t), [0.5, 0.0, 0.25]);
    close(
        planar(&b.lookup("odom", "base_link", 2 * S).unwrap()),
        [2.0, 0.0, 1.0],
    );
    // A static mount below a dynamic edge: both compose.
    b.insert("base_link", "camera_link", 0, xyyaw(1.0, 0.0, 0.0), true)
        .unwrap();
    let t = b.lookup("odom", "camera_link", S).unwrap();
    close(planar(&t), [1.0 + 0.5f64.cos(), 0.5f64.sin(), 0.5]);
}

#[test]
fn a_lookup_outside_the_samples_is_refused() {
    let mut b = TfBuffer::default();
    for s in [S, 2 * S] {
        b.insert("odom", "base_link", s, xyyaw(0.0, 0.0, 0.0), false)
            .unwrap();
    }
    for at in [S - 1, 2 * S + 1] {
        assert_eq!(
            b.lookup("odom", "base_link", at),
            Err(TfError::Extrapolation {
                parent: "odom".into(),
                child: "base_link".into(),
                at_ns: at,
                oldest_ns: S,
                newest_ns: 2 * S,
            })
        );
    }
    // A stale edge above the common ancestor does not matter.
    b.insert("base_link", "camera_link", 0, xyyaw(1.0, 0.0, 0.0), true)
        .unwrap();
    assert!(b.lookup("base_link", "camera_link", 99 * S).is_ok());
    assert!(b.lookup("odom", "camera_link", 99 * S).is_err());
}

#[test]
fn unknown_and_unconnected_frames_are_errors() {
    let mut b = TfBuffer::default();
    b.insert("base_link", "camera_link", 0, xyyaw(1.0, 0.0, 0.0), true)
        .unwrap();
    b.insert("map", "odom", 0, xyyaw(1.0, 0.0, 0.0), true)
        .unwrap();
    assert_eq!(
        b.lookup("base_link", "lidar", 0),
        Err(TfError::UnknownFrame("lidar".into()))
    );
    assert_eq!(
        b.lookup("odom", "camera_link", 0),
        Err(TfError::NotConnected {
            target: "odom".into(),
            from: "camera_link".into()
        })
    );
    // tf2 ignores a leading slash.
    assert!(b.lookup("/base_link", "camera_link", 0).is_ok());
    assert!(b.insert("a", "a", 0, Transform3::identity(), true).is_err());
}

#[test]
fn memory_stays_bounded() {
    let mut b = TfBuffer::new(10.0, 50);
    for i in 0..10_000 {
        b.insert(
            "odom",
            "base_link",
            i * S / 100,
            xyyaw(0.0, 0.0, 0.0),
            false,
        )
        .unwrap();
    }
    assert_eq!(b.dynamic_samples(), 50);
    // The time bound: 1 Hz for 100 s keeps the last 10 s (11 samples, both ends in).
    let mut b = TfBuffer::new(10.0, 1000);
    for i in 0..100 {
        b.insert("odom", "base_link", i * S, xyyaw(0.0, 0.0, 0.0), false)
            .unwrap();
    }
    assert_eq!(b.dynamic_samples(), 11);
    assert!(b.lookup("odom", "base_link", 89 * S).is_ok());
    assert!(b.lookup("odom", "base_link", 88 * S).is_err());
    // A repeated stamp replaces, never grows.
    b.insert("odom", "base_link", 99 * S, xyyaw(5.0, 0.0, 0.0), false)
        .unwrap();
    assert_eq!(b.dynamic_samples(), 11);
    close(
        planar(&b.lookup("odom", "base_link", 99 * S).unwrap()),
        [5.0, 0.0, 0.0],
    );
}

#[test]
fn messages_fill_the_buffer_and_bad_transforms_are_refused() {
    let ts = |child: &str, q: Q| TransformStamped {
        header: Header::new(Time::from_nanos(5), "base_link"),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3::new(0.3, 0.0, 0.2),
            rotation: q,
        },
    };
    let msg = TFMessage {
        transforms: vec![
            ts("camera_link", Q::from_yaw(0.4)),
            ts(
                "broken",
                Q {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 0.0,
                },
            ),
        ],
    };
    let mut b = TfBuffer::default();
    let refused = b.insert_msg(&msg, true);
    assert_eq!(
        refused,
        vec![TfInsertError::BadTransform {
            parent: "base_link".into(),
            child: "broken".into()
        }]
    );
    close(
        planar(&b.lookup("base_link", "camera_link", 0).unwrap()),
        [0.3, 0.0, 0.4],
    );
    assert!(!b.knows("broken"));
}
