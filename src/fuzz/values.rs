//! Hostile scalars, stamps, frame names and array lengths: each generator gives a plausible
//! value most of the time and, with probability `hostility`, one of the values a sender
//! gets wrong (NaN, ±∞, subnormals, extremes, negative where a σ is expected).

use std::f64::consts::PI;

use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{Point, Pose, Quaternion};
use rand::rngs::StdRng;
use rand::RngExt;

/// Floating-point values that break arithmetic that assumes "an ordinary number".
pub const HOSTILE_F64: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,                  // smallest subnormal
    f64::MIN_POSITIVE / 2.0, // subnormal
    f64::MIN_POSITIVE,
    f64::MAX,
    -f64::MAX,
    1e300,
    -1e300,
    1e-300,
    1e12,
    -1.0,
    1e154, // its square overflows
];

/// A seeded source of plausible-or-hostile values.
pub struct Values {
    /// The generator (seeded; the whole run is reproducible from the seed).
    pub rng: StdRng,
    /// Probability that one field is hostile.
    pub hostility: f64,
}

impl Values {
    /// Whether this field goes hostile.
    pub fn hostile(&mut self) -> bool {
        self.hostility > 0.0 && self.rng.random_bool(self.hostility)
    }

    /// Uniform in `[lo, hi)` or, hostile, a value of [`HOSTILE_F64`] or a random bit pattern.
    pub fn f64_in(&mut self, lo: f64, hi: f64) -> f64 {
        if self.hostile() {
            return self.any_f64();
        }
        self.rng.random_range(lo..hi)
    }

    /// `v` as it is or, hostile, replaced.
    pub fn or_hostile(&mut self, v: f64) -> f64 {
        if self.hostile() {
            self.any_f64()
        } else {
            v
        }
    }

    /// A hostile float: a listed one, or (a quarter of the time) any 64-bit pattern.
    pub fn any_f64(&mut self) -> f64 {
        if self.rng.random_bool(0.25) {
            f64::from_bits(self.rng.random())
        } else {
            HOSTILE_F64[self.rng.random_range(0..HOSTILE_F64.len())]
        }
    }

    /// A 36-entry covariance: diagonal `sigma²`, or hostile (NaN, negative, huge,
    /// asymmetric, random).
    pub fn covariance36(&mut self, sigma: f64) -> [f64; 36] {
        let mut c = [0.0; 36];
        for i in 0..6 {
            c[i * 7] = sigma * sigma;
        }
        if self.hostile() {
            match self.rng.random_range(0..4) {
                0 => c[self.rng.random_range(0..36)] = self.any_f64(),
                1 => c[self.rng.random_range(0..6) * 7] = -1.0,
                2 => c[1] = 1e3, // asymmetric: c[6] stays 0
                _ => c.iter_mut().for_each(|v| *v = self.any_f64()),
            }
        }
        c
    }

    /// A frame name: `expected`, or hostile: empty, another frame, a leading slash,
    /// control characters, a very long name.
    pub fn frame(&mut self, expected: &str) -> String {
        if !self.hostile() {
            return expected.to_owned();
        }
        match self.rng.random_range(0..6) {
            0 => String::new(),
            1 => {
                ["map", "odom", "base_link", "laser", "camera"][self.rng.random_range(0..5)].into()
            }
            2 => format!("/{expected}"),
            3 => format!("{expected}\0\u{7}é"),
            4 => "f".repeat(self.rng.random_range(100..5000)),
            _ => format!("frame_{}", self.rng.random_range(0..1000u32)),
        }
    }

    /// A stamp `ns` or, hostile, far past or future, negative, a step back, or an
    /// out-of-range `nanosec`.
    pub fn stamp(&mut self, ns: i64) -> Time {
        if !self.hostile() {
            return Time::from_nanos(ns);
        }
        match self.rng.random_range(0..7) {
            0 => Time {
                sec: i32::MAX,
                nanosec: 999_999_999,
            },
            1 => Time {
                sec: i32::MIN,
                nanosec: 0,
            },
            2 => Time::ZERO,
            3 => Time::from_nanos(ns - self.rng.random_range(1..20_000_000_000i64)),
            4 => Time::from_nanos(ns + self.rng.random_range(1..20_000_000_000i64)),
            5 => Time {
                sec: (ns / 1_000_000_000) as i32,
                nanosec: u32::MAX,
            },
            _ => Time {
                sec: self.rng.random(),
                nanosec: self.rng.random(),
            },
        }
    }

    /// A length: `0..typical`, or hostile: empty, or `huge_lo..huge_hi`.
    pub fn len(&mut self, typical: usize, huge: std::ops::Range<usize>) -> usize {
        if self.hostile() {
            if self.rng.random_bool(0.5) {
                0
            } else {
                self.rng.random_range(huge)
            }
        } else {
            self.rng.random_range(0..typical)
        }
    }

    /// A planar pose as a ROS pose, each field possibly hostile; a hostile quaternion
    /// is zero, unnormalised or non-finite.
    pub fn pose(&mut self, x: f64, y: f64, yaw: f64) -> Pose {
        let mut q = Quaternion::from_yaw(yaw);
        if self.hostile() {
            q = match self.rng.random_range(0..3) {
                0 => Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 0.0,
                },
                1 => Quaternion {
                    x: 3.0,
                    y: -2.0,
                    z: 7.0,
                    w: 0.5,
                },
                _ => Quaternion {
                    x: self.any_f64(),
                    y: q.y,
                    z: q.z,
                    w: self.any_f64(),
                },
            };
        }
        Pose {
            position: Point {
                x: self.or_hostile(x),
                y: self.or_hostile(y),
                z: self.or_hostile(0.0),
            },
            orientation: q,
        }
    }

    /// A bearing in (−π, π], or hostile.
    pub fn bearing(&mut self) -> f64 {
        self.f64_in(-PI, PI)
    }
}
