//! The simulator: true motion, noisy odometry and scans, one prediction period per step.
//!
//! ```
//! use sim_node::config::SimConfig;
//! use sim_node::simulator::Simulator;
//! let cfg = SimConfig::from_yaml_str(r#"
//! landmarks: [{ id: 0, x_m: 0.0, y_m: 5.0 }]
//! initial_pose: { x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }
//! dt_s: 0.1
//! duration_s: 1.0
//! controls: { constant: { v_mps: 1.0, omega_radps: 0.1 } }
//! odometry_noise_std: { v_mps: 0.1, omega_radps: 0.0175 }
//! sensor: { period_s: 0.5, max_range_m: 10.0, noise_std: { range_m: 0.1, bearing_rad: 0.087 } }
//! "#).unwrap();
//! let mut sim = Simulator::new(&cfg, 1).unwrap();
//! let mut scans = 0;
//! while let Some(step) = sim.step() {
//!     if step.scan.is_some() { scans += 1; }
//! }
//! assert_eq!(scans, 2); // at t = 0.5 s and t = 1.0 s
//! ```
//!
//! **Truth** integrates the commanded control exactly over each step
//! ([`crate::world::integrate_exact`]). **Odometry** measures that control with additive
//! Gaussian noise (the course's Q_Sim):
//! ```text
//! v_meas = v + n_v,  n_v ~ N(0, σ_v²);   ω_meas = ω + n_ω,  n_ω ~ N(0, σ_ω²)
//! Δs = v_meas·dt,    Δθ = ω_meas·dt
//! ```
//! **Scans** are taken after the motion of every step whose end time `k·dt` is a multiple
//! of the sensor period, from the true pose at that time ([`crate::sensor`]).
//!
//! **Random streams.** Four independent `StdRng` streams are derived from the seed:
//! motion noise, sensor noise, faults and detection order. Changing the fault settings
//! therefore never changes the odometry noise sequence (nor, for landmarks that are still
//! detected, their measurement noise). Same seed and config ⇒ bit-identical run (with the
//! same `rand` version: `StdRng` is not guaranteed stable across `rand` releases).

use crate::config::{SimConfig, SimError, TruthMotion};
use crate::path::ControlSchedule;
use crate::sensor::{ScanRngs, Sensor};
use crate::world::{integrate_euler, integrate_exact, TrueLandmark};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

pub use crate::sensor::{Detection, Scan, ScanTruth};

/// Noisy odometry of one step, in both parametrisations of the same measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Step length, s.
    pub dt_s: f64,
    /// Measured forward speed, m/s.
    pub v_mps: f64,
    /// Measured turn rate, rad/s.
    pub omega_radps: f64,
    /// Measured travelled distance `v_mps·dt_s`, m.
    pub ds_m: f64,
    /// Measured heading change `omega_radps·dt_s`, rad.
    pub dtheta_rad: f64,
}

/// Evaluator-only true pose at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthSnapshot {
    /// Time, s.
    pub time_s: f64,
    /// True pose `[x_m, y_m, theta_rad]`, heading wrapped to (−π, π].
    pub pose: [f64; 3],
}

/// Everything produced by one simulator step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimStep {
    /// Time at the END of the step, s (`k·dt_s` for the k-th step, k = 1, 2, …).
    pub time_s: f64,
    /// Noisy odometry over the step (estimator input).
    pub odometry: Odometry,
    /// Scan taken at `time_s`, if the sensor fired (estimator input).
    pub scan: Option<Scan>,
    /// True pose at `time_s` (evaluator only).
    pub truth: TruthSnapshot,
    /// Truth of `scan`, detection by detection (evaluator only); `Some` iff `scan` is.
    pub scan_truth: Option<ScanTruth>,
}

/// SplitMix64 finalizer, used to derive well-separated stream seeds from one seed.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of random stream `stream` (0 motion, 1 sensor noise, 2 faults, 3 order).
fn stream_rng(seed: u64, stream: u64) -> StdRng {
    StdRng::seed_from_u64(splitmix64(seed ^ splitmix64(stream.wrapping_add(1))))
}

/// The ROS-free simulator. See the module documentation.
#[derive(Debug)]
pub struct Simulator {
    config: SimConfig,
    seed: u64,
    landmarks: Vec<TrueLandmark>,
    schedule: ControlSchedule,
    sensor: Sensor,
    total_steps: u64,
    steps_per_scan: u64,
    /// Steps done so far.
    k: u64,
    pose: [f64; 3],
    rng_motion: StdRng,
    rng_noise: StdRng,
    rng_faults: StdRng,
    rng_order: StdRng,
}

impl Simulator {
    /// Validates `config` and prepares a run seeded with `seed`.
    pub fn new(config: &SimConfig, seed: u64) -> Result<Simulator, SimError> {
        config.validate()?;
        let landmarks = config
            .landmarks
            .iter()
            .map(|l| TrueLandmark {
                id: l.id,
                x_m: l.x_m,
                y_m: l.y_m,
            })
            .collect();
        let mut pose = config.initial_pose.to_array();
        pose[2] = crate::angle::wrap_angle(pose[2]);
        Ok(Simulator {
            config: config.clone(),
            seed,
            landmarks,
            schedule: ControlSchedule::new(&config.controls, config.dt_s)?,
            sensor: Sensor::new(&config.sensor, &config.faults)?,
            total_steps: config.total_steps(),
            steps_per_scan: config.steps_per_scan(),
            k: 0,
            pose,
            rng_motion: stream_rng(seed, 0),
            rng_noise: stream_rng(seed, 1),
            rng_faults: stream_rng(seed, 2),
            rng_order: stream_rng(seed, 3),
        })
    }

    /// Advances one prediction period; `None` once the run is over.
    pub fn step(&mut self) -> Option<SimStep> {
        if self.k >= self.total_steps {
            return None;
        }
        let dt = self.config.dt_s;
        let u = self.schedule.control_at_step(self.k);

        // Truth: exact arc under the commanded control, or the course's Euler step.
        self.pose = match self.config.truth_motion {
            TruthMotion::ExactArc => integrate_exact(self.pose, u.v_mps, u.omega_radps, dt),
            TruthMotion::Euler => integrate_euler(self.pose, u.v_mps, u.omega_radps, dt),
        };

        // Odometry: v_meas = v + N(0, σv²), ω_meas = ω + N(0, σω²) (always two draws).
        let n_v: f64 = StandardNormal.sample(&mut self.rng_motion);
        let n_w: f64 = StandardNormal.sample(&mut self.rng_motion);
        let v_meas = u.v_mps + self.config.odometry_noise_std.v_mps * n_v;
        let w_meas = u.omega_radps + self.config.odometry_noise_std.omega_radps * n_w;
        let odometry = Odometry {
            dt_s: dt,
            v_mps: v_meas,
            omega_radps: w_meas,
            ds_m: v_meas * dt,
            dtheta_rad: w_meas * dt,
        };

        self.k += 1;
        // k·dt, not a running sum, so that times do not accumulate rounding error.
        let time_s = self.k as f64 * dt;

        let (scan, scan_truth) = if self.k.is_multiple_of(self.steps_per_scan) {
            let (s, t) = self.sensor.scan(
                time_s,
                self.pose,
                &self.landmarks,
                ScanRngs {
                    noise: &mut self.rng_noise,
                    faults: &mut self.rng_faults,
                    order: &mut self.rng_order,
                },
            );
            (Some(s), Some(t))
        } else {
            (None, None)
        };

        Some(SimStep {
            time_s,
            odometry,
            scan,
            truth: TruthSnapshot {
                time_s,
                pose: self.pose,
            },
            scan_truth,
        })
    }

    /// The true landmarks (evaluator only), in configuration order.
    pub fn landmarks(&self) -> &[TrueLandmark] {
        &self.landmarks
    }

    /// The (validated) configuration of this run.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The initial pose `[x_m, y_m, theta_rad]` (true, and the one the estimator is told).
    pub fn initial_pose(&self) -> [f64; 3] {
        let mut p = self.config.initial_pose.to_array();
        p[2] = crate::angle::wrap_angle(p[2]);
        p
    }

    /// The seed of this run.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Total number of steps of the run.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Number of steps done so far.
    pub fn steps_done(&self) -> u64 {
        self.k
    }

    /// Current time, s (`steps_done · dt_s`).
    pub fn time_s(&self) -> f64 {
        self.k as f64 * self.config.dt_s
    }

    /// Current true pose (evaluator only).
    pub fn true_pose(&self) -> [f64; 3] {
        self.pose
    }
}

impl Iterator for Simulator {
    type Item = SimStep;

    fn next(&mut self) -> Option<SimStep> {
        self.step()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::tests::basic;
    use crate::config::IdMode;

    fn all_steps(cfg: &SimConfig, seed: u64) -> Vec<SimStep> {
        Simulator::new(cfg, seed).unwrap().collect()
    }

    #[test]
    fn step_count_times_and_scans() {
        let mut c = basic();
        c.sensor.period_s = 0.5;
        let steps = all_steps(&c, 1);
        assert_eq!(steps.len(), 100);
        for (i, s) in steps.iter().enumerate() {
            let k = i as u64 + 1;
            assert_eq!(s.time_s, k as f64 * 0.1);
            assert_eq!(s.truth.time_s, s.time_s);
            assert_eq!(s.scan.is_some(), k.is_multiple_of(5));
            assert_eq!(s.scan.is_some(), s.scan_truth.is_some());
            if let (Some(scan), Some(t)) = (&s.scan, &s.scan_truth) {
                assert_eq!(scan.time_s, s.time_s);
                assert_eq!(scan.detections.len(), t.landmark.len());
            }
            let o = s.odometry;
            assert_eq!(o.dt_s, 0.1);
            assert_eq!(o.ds_m, o.v_mps * 0.1);
            assert_eq!(o.dtheta_rad, o.omega_radps * 0.1);
        }
        let mut c = basic();
        c.duration_s = None;
        c.steps = Some(7);
        assert_eq!(all_steps(&c, 1).len(), 7);
    }

    #[test]
    fn truth_follows_exact_arc() {
        let c = basic();
        let steps = all_steps(&c, 3);
        let mut p = [0.0, 0.0, 0.0];
        for s in &steps {
            p = integrate_exact(p, 1.0, 0.1, 0.1);
            assert_eq!(s.truth.pose, p);
        }
        // circle of radius v/ω = 10 centred at (0, 10)
        let last = steps.last().unwrap().truth.pose;
        assert!((last[0].hypot(last[1] - 10.0) - 10.0).abs() < 1e-9);
    }

    #[test]
    fn deterministic_with_seed() {
        let mut c = basic();
        c.faults.clutter_mean_per_scan = 1.5;
        c.faults.detection_probability = 0.8;
        c.faults.wrong_id_fraction = 0.1;
        let a = all_steps(&c, 42);
        let b = all_steps(&c, 42);
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            // bitwise: serialize the f64s through their bit patterns
            assert_eq!(format!("{x:?}"), format!("{y:?}"));
            assert_eq!(x, y);
            assert_eq!(x.odometry.v_mps.to_bits(), y.odometry.v_mps.to_bits());
        }
        let d = all_steps(&c, 43);
        assert_ne!(a[0].odometry, d[0].odometry);
    }

    #[test]
    fn fault_stream_does_not_change_odometry_or_kept_noise() {
        let clean = basic();
        let mut faulty = basic();
        faulty.faults.clutter_mean_per_scan = 3.0;
        faulty.faults.detection_probability = 0.5;
        let a = all_steps(&clean, 9);
        let b = all_steps(&faulty, 9);
        let mut kept = 0;
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.odometry, y.odometry);
            assert_eq!(x.truth, y.truth);
            let (sa, ta) = (x.scan.as_ref().unwrap(), x.scan_truth.as_ref().unwrap());
            let (sb, tb) = (y.scan.as_ref().unwrap(), y.scan_truth.as_ref().unwrap());
            // every real detection of the faulty run equals the clean one of that landmark
            for (d, t) in sb.detections.iter().zip(&tb.landmark) {
                if let Some(id) = t {
                    let i = ta.landmark.iter().position(|u| u == &Some(*id)).unwrap();
                    assert_eq!(sa.detections[i], *d);
                    kept += 1;
                }
            }
        }
        assert!(kept > 0);
    }

    #[test]
    fn odometry_noise_statistics() {
        let mut c = basic();
        c.duration_s = None;
        c.steps = Some(40_000);
        c.sensor.period_s = 1000.0;
        c.odometry_noise_std.v_mps = 0.2;
        c.odometry_noise_std.omega_radps = 0.05;
        let mut sim = Simulator::new(&c, 5).unwrap();
        let (mut sv, mut sv2, mut sw, mut sw2, mut svw) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut n = 0.0;
        while let Some(s) = sim.step() {
            let ev = s.odometry.v_mps - 1.0;
            let ew = s.odometry.omega_radps - 0.1;
            sv += ev;
            sv2 += ev * ev;
            sw += ew;
            sw2 += ew * ew;
            svw += ev * ew;
            n += 1.0;
        }
        let (mv, mw) = (sv / n, sw / n);
        let (stdv, stdw) = ((sv2 / n - mv * mv).sqrt(), (sw2 / n - mw * mw).sqrt());
        // mean within 4 standard errors, std within 2 %
        assert!(mv.abs() < 4.0 * 0.2 / n.sqrt(), "{mv}");
        assert!(mw.abs() < 4.0 * 0.05 / n.sqrt(), "{mw}");
        assert!((stdv / 0.2 - 1.0).abs() < 0.02, "{stdv}");
        assert!((stdw / 0.05 - 1.0).abs() < 0.02, "{stdw}");
        // uncorrelated
        assert!((svw / n / (0.2 * 0.05)).abs() < 4.0 / n.sqrt());
    }

    #[test]
    fn sensor_noise_statistics() {
        let mut c = basic();
        c.duration_s = None;
        c.steps = Some(20_000);
        c.controls.constant = Some(crate::config::ControlInput {
            v_mps: 0.0,
            omega_radps: 0.0,
        });
        let (sr, sb) = (c.sensor.noise_std.range_m, c.sensor.noise_std.bearing_rad);
        let sim = Simulator::new(&c, 11).unwrap();
        let lms = sim.landmarks().to_vec();
        let (mut er, mut er2, mut eb, mut eb2, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for s in sim {
            let scan = s.scan.unwrap();
            let truth = s.scan_truth.unwrap();
            for (d, t) in scan.detections.iter().zip(&truth.landmark) {
                let l = lms.iter().find(|l| Some(l.id) == *t).unwrap();
                let (r, b) = crate::world::range_bearing(s.truth.pose, l.x_m, l.y_m);
                let (dr, db) = (d.range_m - r, crate::angle::wrap_angle(d.bearing_rad - b));
                er += dr;
                er2 += dr * dr;
                eb += db;
                eb2 += db * db;
                n += 1.0;
            }
        }
        assert!(n > 10_000.0);
        assert!((er / n).abs() < 4.0 * sr / n.sqrt());
        assert!((eb / n).abs() < 4.0 * sb / n.sqrt());
        assert!(((er2 / n).sqrt() / sr - 1.0).abs() < 0.03);
        assert!(((eb2 / n).sqrt() / sb - 1.0).abs() < 0.03);
    }

    #[test]
    fn fault_rates() {
        let mut c = basic();
        c.duration_s = None;
        c.steps = Some(20_000);
        c.controls.constant = Some(crate::config::ControlInput {
            v_mps: 0.0,
            omega_radps: 0.0,
        });
        // both landmarks visible from the origin (5 m and 11.05 m → raise range)
        c.sensor.max_range_m = 20.0;
        c.sensor.min_range_m = 0.5;
        c.faults.detection_probability = 0.7;
        c.faults.clutter_mean_per_scan = 2.0;
        c.faults.wrong_id_fraction = 0.2;
        let sim = Simulator::new(&c, 21).unwrap();
        let (mut real, mut clutter, mut wrong, mut scans) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        let mut clutter_sq = 0.0_f64;
        for s in sim {
            let scan = s.scan.unwrap();
            let truth = s.scan_truth.unwrap();
            scans += 1.0;
            let mut nc = 0.0;
            for (d, t) in scan.detections.iter().zip(&truth.landmark) {
                match t {
                    Some(id) => {
                        real += 1.0;
                        if d.id != Some(*id) {
                            wrong += 1.0;
                            assert!(d.id.is_some());
                        }
                    }
                    None => {
                        nc += 1.0;
                        assert!(d.id.is_none());
                        assert!(d.range_m >= 0.5 && d.range_m <= 20.0);
                    }
                }
            }
            clutter += nc;
            clutter_sq += nc * nc;
        }
        let det_rate = real / (2.0 * scans);
        assert!((det_rate - 0.7).abs() < 0.01, "{det_rate}");
        let mean_c = clutter / scans;
        let var_c = clutter_sq / scans - mean_c * mean_c;
        assert!((mean_c - 2.0).abs() < 0.05, "{mean_c}");
        assert!((var_c - 2.0).abs() < 0.15, "{var_c}"); // Poisson: var = mean
        let wrong_rate = wrong / real;
        assert!((wrong_rate - 0.2).abs() < 0.015, "{wrong_rate}");
    }

    #[test]
    fn withheld_ids_and_fov_in_simulation() {
        let mut c = basic();
        c.sensor.ids = IdMode::Withheld;
        for s in all_steps(&c, 2) {
            assert!(s.scan.unwrap().detections.iter().all(|d| d.id.is_none()));
        }
    }

    #[test]
    fn rejects_invalid_config() {
        let mut c = basic();
        c.dt_s = -1.0;
        assert!(Simulator::new(&c, 0).is_err());
    }

    #[test]
    fn euler_truth_follows_the_course_step() {
        let mut c = crate::config::tests::basic();
        c.truth_motion = TruthMotion::Euler;
        let mut sim = Simulator::new(&c, 3).unwrap();
        let mut p = sim.initial_pose();
        let sched = crate::path::ControlSchedule::new(&c.controls, c.dt_s).unwrap();
        for k in 0..20 {
            let u = sched.control_at_step(k);
            let step = sim.step().unwrap();
            p = [
                p[0] + u.v_mps * c.dt_s * p[2].cos(),
                p[1] + u.v_mps * c.dt_s * p[2].sin(),
                crate::angle::wrap_angle(p[2] + u.omega_radps * c.dt_s),
            ];
            assert_eq!(step.truth.pose, p);
        }
    }
}
