use super::*;
use crate::config::{SensorMount, SensorNoiseStd};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::f64::consts::{PI, TAU};

fn cfg(fov: f64, min: f64, max: f64, sr: f64, sb: f64) -> SensorConfig {
    SensorConfig {
        period_s: 1.0,
        max_range_m: max,
        min_range_m: min,
        fov_rad: fov,
        noise_std: SensorNoiseStd {
            range_m: sr,
            bearing_rad: sb,
        },
        ids: IdMode::Supplied,
        mount: SensorMount::default(),
    }
}

fn lm(id: u32, x: f64, y: f64) -> TrueLandmark {
    TrueLandmark { id, x_m: x, y_m: y }
}

fn run(s: &Sensor, pose: [f64; 3], lms: &[TrueLandmark], seed: u64) -> (Scan, ScanTruth) {
    let mut a = StdRng::seed_from_u64(seed);
    let mut b = StdRng::seed_from_u64(seed + 1);
    let mut c = StdRng::seed_from_u64(seed + 2);
    s.scan(
        0.0,
        pose,
        lms,
        ScanRngs {
            noise: &mut a,
            faults: &mut b,
            order: &mut c,
        },
    )
}

#[test]
fn fov_and_range_gating() {
    // 90° FOV, 1..5 m
    let c = cfg(PI / 2.0, 1.0, 5.0, 0.0, 0.0);
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let lms = [
        lm(0, 3.0, 0.0),   // ahead, 3 m: visible
        lm(1, 3.0, 2.9),   // 44° left: visible
        lm(2, 3.0, 3.1),   // 46° left: outside FOV
        lm(3, 0.5, 0.0),   // too close
        lm(4, 5.5, 0.0),   // too far
        lm(5, -3.0, 0.0),  // behind
        lm(6, 2.0, -1.99), // 44.9° right: visible
        lm(7, 5.0, 0.0),   // exactly max range: visible
    ];
    let (scan, truth) = run(&s, [0.0, 0.0, 0.0], &lms, 1);
    let mut seen: Vec<u32> = truth.landmark.iter().map(|t| t.unwrap()).collect();
    seen.sort();
    assert_eq!(seen, vec![0, 1, 6, 7]);
    // noise-free: exact geometry, IDs supplied and consistent with truth
    for (d, t) in scan.detections.iter().zip(&truth.landmark) {
        assert_eq!(d.id, *t);
        let l = lms[t.unwrap() as usize];
        let (r, b) = range_bearing([0.0, 0.0, 0.0], l.x_m, l.y_m);
        assert_eq!((d.range_m, d.bearing_rad), (r, b));
    }
    // 360°: everything within range, including behind
    let c = cfg(TAU, 1.0, 5.0, 0.0, 0.0);
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let (_, truth) = run(&s, [0.0, 0.0, 0.0], &lms, 1);
    assert_eq!(truth.landmark.len(), 6);
}

#[test]
fn bearing_wraps_near_pi() {
    // Landmark straight behind; bearing noise makes it straddle ±π.
    let c = cfg(TAU, 0.0, 10.0, 0.01, 0.05);
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let lms = [lm(0, -3.0, 0.0)];
    let (mut pos, mut neg) = (0, 0);
    for seed in 0..400 {
        let (scan, _) = run(&s, [0.0, 0.0, 0.0], &lms, seed * 7);
        let b = scan.detections[0].bearing_rad;
        assert!(b > -PI && b <= PI, "{b}");
        assert!(PI - b.abs() < 0.3, "{b}");
        if b > 0.0 {
            pos += 1
        } else {
            neg += 1
        }
    }
    assert!(pos > 100 && neg > 100, "{pos} {neg}");
}

#[test]
fn ids_withheld() {
    let mut c = cfg(TAU, 0.0, 10.0, 0.1, 0.01);
    c.ids = IdMode::Withheld;
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let lms = [lm(4, 1.0, 0.0), lm(9, 0.0, 2.0)];
    let (scan, truth) = run(&s, [0.0, 0.0, 0.0], &lms, 3);
    assert!(scan.detections.iter().all(|d| d.id.is_none()));
    let mut t: Vec<_> = truth.landmark.iter().map(|x| x.unwrap()).collect();
    t.sort();
    assert_eq!(t, vec![4, 9]);
}

#[test]
fn negative_range_is_redrawn_never_clamped() {
    // Huge noise relative to the range: reported ranges must be ≥ 0 and not pile up at 0.
    let c = cfg(TAU, 0.0, 10.0, 1.0, 0.0);
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let lms = [lm(0, 0.2, 0.0)];
    let mut zeros = 0;
    for seed in 0..500 {
        let (scan, _) = run(&s, [0.0, 0.0, 0.0], &lms, seed * 3);
        assert_eq!(scan.detections.len(), 1);
        let r = scan.detections[0].range_m;
        assert!(r >= 0.0);
        if r == 0.0 {
            zeros += 1;
        }
    }
    assert_eq!(zeros, 0);
    // A bias that makes every draw negative drops the detection instead.
    let f = FaultsConfig {
        range_bias_m: -100.0,
        ..FaultsConfig::default()
    };
    let s = Sensor::new(&c, &f).unwrap();
    let (scan, truth) = run(&s, [0.0, 0.0, 0.0], &lms, 1);
    assert!(scan.detections.is_empty() && truth.landmark.is_empty());
}

#[test]
fn shuffled_order() {
    let c = cfg(TAU, 0.0, 100.0, 0.0, 0.0);
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let lms: Vec<_> = (0..10).map(|i| lm(i, i as f64 + 1.0, 0.5)).collect();
    let mut in_order = 0;
    for seed in 0..20 {
        let (_, truth) = run(&s, [0.0, 0.0, 0.0], &lms, seed * 5);
        let ids: Vec<u32> = truth.landmark.iter().map(|t| t.unwrap()).collect();
        if ids == (0..10).collect::<Vec<_>>() {
            in_order += 1;
        }
    }
    assert!(in_order <= 1);
}

#[test]
fn a_mounted_sensor_measures_from_its_own_pose() {
    // Robot at (1, 2) facing +y; sensor 0.5 m ahead of it, turned 90° left (facing −x).
    // The landmark at (−2, 2.5) is 3 m straight ahead of the sensor at (1, 2.5).
    let mut c = cfg(PI / 2.0, 0.0, 10.0, 0.0, 0.0);
    c.mount = SensorMount {
        x_m: 0.5,
        y_m: 0.0,
        yaw_rad: PI / 2.0,
    };
    let s = Sensor::new(&c, &FaultsConfig::default()).unwrap();
    let (scan, _) = run(
        &s,
        [1.0, 2.0, PI / 2.0],
        &[lm(1, -2.0, 2.5), lm(2, 1.0, 5.0)],
        3,
    );
    // The second landmark is straight ahead of the robot but 90° off the sensor's axis,
    // outside its 90° field of view.
    assert_eq!(scan.detections.len(), 1);
    let d = scan.detections[0];
    assert_eq!(d.id, Some(1));
    assert!((d.range_m - 3.0).abs() < 1e-12, "{d:?}");
    assert!(d.bearing_rad.abs() < 1e-12, "{d:?}");
}
