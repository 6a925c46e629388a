//! Orders odometry and detections by stamp and turns them into filter calls (pure: no DDS,
//! no clock of its own — the caller passes a monotonic "now" in seconds for the timeouts).
//!
//! Odometry and detections arrive on two topics whose relative order is arbitrary (each
//! topic is in order: one reliable DDS writer each). The queue makes the sequence of filter
//! calls depend only on the stamps:
//!
//! * The **first odometry** only sets the time origin: no motion before it is known.
//! * **Odometry** at `t₁` after odometry at `t₀` is applied at once. Pending detections with
//!   stamps in `(t₀, t₁]` split the interval: the motion up to each detection stamp is
//!   predicted first (a fraction of the interval, see below), then the detection is applied,
//!   then the rest of the motion up to `t₁`. Odometry not after the previous one is refused.
//! * A **detection** at `t` is applied as soon as odometry with a stamp `≥ t` has been seen:
//!   at once if the filter is already at `t` (odometry at exactly `t` came first — the
//!   simulator's case), otherwise it waits in a bounded buffer.
//! * A **late detection** — one that arrives after odometry stamped *later* than it, the
//!   normal case for a detector with processing latency — is applied at once to the current
//!   estimate, with its sensor mount moved back along the motion the filter applied since
//!   its stamp (the odometry of `(t, t_now]`, composed noise-free): the filter then predicts
//!   the observation from where the sensor really was. This ignores the motion noise of that
//!   short interval in the correlations, a standard approximation for latencies of a few
//!   odometry periods. Late detections older than `max_latency_s` behind the last odometry
//!   are refused, and so is any detection older than the last detection applied (stamps
//!   going backwards): the filter cannot go back in time. Marked [`Release::Late`].
//! * If no covering odometry arrives within `max_detection_wait_s` of a detection's arrival
//!   (or the buffer of `max_pending` messages is full), the detection is applied **at the
//!   current estimate**, i.e. at the time of the last odometry, without extrapolating the
//!   motion: extrapolation would need a velocity guess that pose-delta odometry does not
//!   give, and the motion of the interval is not lost — it is applied in full when the next
//!   odometry arrives. Such releases are marked [`Release::Timeout`] / [`Release::Overflow`].
//!
//! Motion of the interval `[a, b] ⊆ [t₀, t₁]` (dt = `(b − a) as f64 / 1e9` from integer
//! nanoseconds, as the offline runner's adapter does):
//!
//! | `odometry_source` | `motion_model: velocity` | `motion_model: odometry` |
//! |---|---|---|
//! | `twist` (of the message at `t₁`) | `Velocity { v, ω, dt }` | `Odometry { v·dt, ω·dt, dt }` |
//! | `pose_delta` (`Δs`, `Δθ` between the poses at `t₀`, `t₁`; `T = t₁ − t₀`) | `Velocity { Δs/T, Δθ/T, dt }` | `Odometry { Δs·f, Δθ·f, dt }`, `f = (b−a)/(t₁−t₀)` (`f = 1` exactly for the whole interval) |
//!
//! `Δθ = wrap(θ₁ − θ₀)` and `Δs` is the displacement projected on the midpoint heading
//! `θ₀ + Δθ/2` (signed: negative when reversing) — the inverse of the lab odometry model.
//!
//! Only detections that arrive before the first odometry stamped after them produce the
//! same filter calls whatever the arrival order; late ones are motion-compensated instead.

use std::collections::{BTreeMap, VecDeque};

use serde::{Deserialize, Serialize};

use crate::angle::wrap_angle;
use crate::config::MotionModelKind;
use crate::filter::{Observation, SensorSetup};
use crate::motion_model::{propagate, MotionInput, MotionNoise};
use crate::observation_model::SensorMount;

/// Where the motion input comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum OdometrySource {
    /// `twist.linear.x` and `twist.angular.z` of each message, held over the interval that
    /// ends at its stamp (simulator, and wheel odometry that reports measured speeds).
    Twist,
    /// The relative motion between consecutive odometry poses (the usual choice for real
    /// robots: the pose integrates every wheel tick, the twist is an instantaneous sample).
    #[default]
    PoseDelta,
}

/// One odometry message, reduced to what the queue needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySample {
    /// Stamp (ns).
    pub stamp_ns: i64,
    /// Pose `[x, y, yaw]` in the odometry frame.
    pub pose: [f64; 3],
    /// `twist.linear.x` (m/s).
    pub v_mps: f64,
    /// `twist.angular.z` (rad/s).
    pub omega_radps: f64,
}

/// One detections message, checked and converted.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionBatch {
    /// Stamp (ns).
    pub stamp_ns: i64,
    /// The detections that passed the checks.
    pub observations: Vec<Observation>,
    /// Mount and noise of the sensor.
    pub sensor: SensorSetup,
}

/// Why a detection was released to the filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Release {
    /// Odometry up to its stamp had been applied.
    InOrder,
    /// `max_detection_wait_s` ran out: applied at the last odometry's estimate.
    Timeout,
    /// The pending buffer was full: the oldest was applied at the last odometry's estimate.
    Overflow,
    /// Arrived after newer odometry: applied at the current estimate with the sensor mount
    /// moved back along the motion since its stamp.
    Late,
}

/// One filter call, in the order the filter must see them.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `filter.predict(&input)`, moving the estimate from `from_ns` to `to_ns`.
    Predict {
        /// Start of the interval (ns).
        from_ns: i64,
        /// End of the interval (ns).
        to_ns: i64,
        /// The motion.
        input: MotionInput,
    },
    /// `filter.update_with(&batch.observations, &batch.sensor)`.
    Update {
        /// The detections.
        batch: DetectionBatch,
        /// Why now.
        release: Release,
    },
}

/// Input the queue refuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum QueueError {
    /// Odometry whose stamp is not after the previous odometry's.
    #[error("odometry stamp {stamp_ns} ns is not after the previous odometry at {last_ns} ns")]
    OdometryStampNotIncreasing {
        /// The message's stamp.
        stamp_ns: i64,
        /// The previous odometry's stamp.
        last_ns: i64,
    },
    /// A detection older than the last detection already applied.
    #[error(
        "detection stamp {stamp_ns} ns is older than the last applied detection at {applied_ns} ns"
    )]
    DetectionStampBackwards {
        /// The message's stamp.
        stamp_ns: i64,
        /// The latest detection stamp applied so far.
        applied_ns: i64,
    },
    /// A late detection older than `max_latency_s` behind the last odometry.
    #[error(
        "detection stamp {stamp_ns} ns is more than the allowed latency behind the odometry at {odometry_ns} ns"
    )]
    DetectionTooOld {
        /// The message's stamp.
        stamp_ns: i64,
        /// The last odometry's stamp.
        odometry_ns: i64,
    },
}

/// How the queue turns odometry into motion and how long detections may wait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QueueConfig {
    /// Where the motion comes from.
    pub source: OdometrySource,
    /// Which [`MotionInput`] variant the filter gets.
    pub model: MotionModelKind,
    /// At most this many detection messages wait for odometry (≥ 1).
    pub max_pending: usize,
    /// A detection waits at most this long (s) for covering odometry; `≤ 0` waits forever
    /// (bounded by `max_pending`).
    pub max_wait_s: f64,
    /// A late detection may be at most this far (s, in stamps) behind the last odometry.
    pub max_latency_s: f64,
}

#[derive(Debug, Clone)]
struct Pending {
    batch: DetectionBatch,
    received_s: f64,
}

/// The ordering buffer. See the module documentation for the rules.
#[derive(Debug, Clone)]
pub struct InputQueue {
    config: QueueConfig,
    last_odometry: Option<OdometrySample>,
    applied_ns: Option<i64>,
    last_detection_ns: Option<i64>,
    pending: BTreeMap<(i64, u64), Pending>,
    seq: u64,
    /// The motion applied over the last `max_latency_s`, for late detections.
    history: VecDeque<(i64, i64, MotionInput)>,
}

/// Seconds between two nanosecond stamps, as the offline runner computes dt.
pub fn dt_between(from_ns: i64, to_ns: i64) -> f64 {
    (to_ns - from_ns) as f64 / 1e9
}

/// `(Δs, Δθ)` from pose `p0` to pose `p1`: `Δθ = wrap(θ₁ − θ₀)`, `Δs` the displacement
/// projected on the midpoint heading `θ₀ + Δθ/2` (negative when moving backwards).
pub fn pose_delta(p0: [f64; 3], p1: [f64; 3]) -> (f64, f64) {
    let dtheta = wrap_angle(p1[2] - p0[2]);
    let (s, c) = (p0[2] + 0.5 * dtheta).sin_cos();
    let ds = (p1[0] - p0[0]) * c + (p1[1] - p0[1]) * s;
    (ds, dtheta)
}

/// `input` over the fraction `f` of its period.
fn scale_input(input: &MotionInput, f: f64) -> MotionInput {
    match *input {
        MotionInput::Velocity {
            v_mps,
            omega_radps,
            dt_s,
        } => MotionInput::Velocity {
            v_mps,
            omega_radps,
            dt_s: dt_s * f,
        },
        MotionInput::Odometry {
            ds_m,
            dtheta_rad,
            dt_s,
        } => MotionInput::Odometry {
            ds_m: ds_m * f,
            dtheta_rad: dtheta_rad * f,
            dt_s: dt_s * f,
        },
    }
}

/// The sensor mount, in the robot frame at a later time, of a sensor mounted at `mount`
/// on the robot at an earlier time, when the robot moved by `motion` (its later pose in the
/// frame of its earlier pose) in between: `T_now_then ∘ mount` with `T_now_then = motion⁻¹`.
pub fn mount_before_motion(mount: &SensorMount, motion: [f64; 3]) -> SensorMount {
    let (s, c) = (-motion[2]).sin_cos();
    // motion⁻¹ = (−R(−θ)·p, −θ); then compose with the mount.
    let inv = [
        -(c * motion[0] - s * motion[1]),
        -(s * motion[0] + c * motion[1]),
    ];
    SensorMount {
        x_m: inv[0] + c * mount.x_m - s * mount.y_m,
        y_m: inv[1] + s * mount.x_m + c * mount.y_m,
        yaw_rad: wrap_angle(mount.yaw_rad - motion[2]),
    }
}

impl InputQueue {
    /// An empty queue (no time origin yet).
    pub fn new(mut config: QueueConfig) -> InputQueue {
        config.max_pending = config.max_pending.max(1);
        InputQueue {
            config,
            last_odometry: None,
            applied_ns: None,
            last_detection_ns: None,
            pending: BTreeMap::new(),
            seq: 0,
            history: VecDeque::new(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &QueueConfig {
        &self.config
    }

    /// The last odometry applied (the filter's motion is integrated up to its stamp).
    pub fn last_odometry(&self) -> Option<&OdometrySample> {
        self.last_odometry.as_ref()
    }

    /// The latest stamp applied to the filter (odometry or detection).
    pub fn applied_ns(&self) -> Option<i64> {
        self.applied_ns
    }

    /// Detection messages waiting for odometry.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// The earliest time (in the caller's "now" seconds) at which [`InputQueue::poll`] will
    /// release a pending detection, if any will.
    pub fn next_deadline(&self) -> Option<f64> {
        if self.config.max_wait_s <= 0.0 {
            return None;
        }
        self.pending
            .values()
            .map(|p| p.received_s + self.config.max_wait_s)
            .min_by(f64::total_cmp)
    }

    fn mark_applied(&mut self, stamp_ns: i64) {
        self.applied_ns = Some(self.applied_ns.map_or(stamp_ns, |a| a.max(stamp_ns)));
    }

    fn mark_detection(&mut self, stamp_ns: i64) {
        self.mark_applied(stamp_ns);
        self.last_detection_ns = Some(self.last_detection_ns.map_or(stamp_ns, |a| a.max(stamp_ns)));
    }

    /// The motion over `[a, b]` inside the interval from `o` to `s`.
    fn motion(&self, o: &OdometrySample, s: &OdometrySample, a: i64, b: i64) -> MotionInput {
        let dt = dt_between(a, b);
        match self.config.source {
            OdometrySource::Twist => {
                let (v, w) = (s.v_mps, s.omega_radps);
                match self.config.model {
                    MotionModelKind::Velocity => MotionInput::Velocity {
                        v_mps: v,
                        omega_radps: w,
                        dt_s: dt,
                    },
                    MotionModelKind::Odometry => MotionInput::Odometry {
                        ds_m: v * dt,
                        dtheta_rad: w * dt,
                        dt_s: dt,
                    },
                }
            }
            OdometrySource::PoseDelta => {
                let (ds, dtheta) = pose_delta(o.pose, s.pose);
                match self.config.model {
                    MotionModelKind::Velocity => {
                        let total = dt_between(o.stamp_ns, s.stamp_ns);
                        MotionInput::Velocity {
                            v_mps: ds / total,
                            omega_radps: dtheta / total,
                            dt_s: dt,
                        }
                    }
                    MotionModelKind::Odometry => {
                        let whole = a == o.stamp_ns && b == s.stamp_ns;
                        let f = if whole {
                            1.0
                        } else {
                            (b - a) as f64 / (s.stamp_ns - o.stamp_ns) as f64
                        };
                        MotionInput::Odometry {
                            ds_m: ds * f,
                            dtheta_rad: dtheta * f,
                            dt_s: dt,
                        }
                    }
                }
            }
        }
    }

    /// Applies odometry: returns the filter calls it makes due, in order.
    pub fn push_odometry(&mut self, sample: OdometrySample) -> Result<Vec<Step>, QueueError> {
        if let Some(last) = &self.last_odometry {
            if sample.stamp_ns <= last.stamp_ns {
                return Err(QueueError::OdometryStampNotIncreasing {
                    stamp_ns: sample.stamp_ns,
                    last_ns: last.stamp_ns,
                });
            }
        }
        let mut steps = Vec::new();
        let due = self.take_pending_up_to(sample.stamp_ns);
        match self.last_odometry {
            None => {
                // The time origin: nothing is known about the motion before it.
                for p in due {
                    self.mark_detection(p.batch.stamp_ns);
                    steps.push(Step::Update {
                        batch: p.batch,
                        release: Release::InOrder,
                    });
                }
            }
            Some(o) => {
                let mut cursor = o.stamp_ns;
                for p in due {
                    let t = p.batch.stamp_ns;
                    if t > cursor {
                        steps.push(Step::Predict {
                            from_ns: cursor,
                            to_ns: t,
                            input: self.motion(&o, &sample, cursor, t),
                        });
                        cursor = t;
                    }
                    self.mark_detection(t);
                    steps.push(Step::Update {
                        batch: p.batch,
                        release: Release::InOrder,
                    });
                }
                if sample.stamp_ns > cursor {
                    steps.push(Step::Predict {
                        from_ns: cursor,
                        to_ns: sample.stamp_ns,
                        input: self.motion(&o, &sample, cursor, sample.stamp_ns),
                    });
                }
            }
        }
        self.mark_applied(sample.stamp_ns);
        self.last_odometry = Some(sample);
        self.record_history(&steps, sample.stamp_ns);
        Ok(steps)
    }

    fn record_history(&mut self, steps: &[Step], now_ns: i64) {
        for step in steps {
            if let Step::Predict {
                from_ns,
                to_ns,
                input,
            } = step
            {
                self.history.push_back((*from_ns, *to_ns, *input));
            }
        }
        let keep_ns = (self.config.max_latency_s.max(0.0) * 1e9) as i64;
        while self
            .history
            .front()
            .is_some_and(|&(_, to, _)| to < now_ns - keep_ns)
        {
            self.history.pop_front();
        }
    }

    /// The robot's motion from `from_ns` to the last odometry, as its pose then in the frame
    /// of its pose at `from_ns` (noise-free composition of the applied motion).
    fn motion_since(&self, from_ns: i64) -> [f64; 3] {
        let zero = MotionNoise {
            v_mps: 0.0,
            omega_radps: 0.0,
        };
        let mut pose = nalgebra::Vector3::zeros();
        for &(a, b, input) in &self.history {
            if b <= from_ns || b <= a {
                continue;
            }
            let piece = if a >= from_ns {
                input
            } else {
                scale_input(&input, (b - from_ns) as f64 / (b - a) as f64)
            };
            pose = propagate(&pose, &piece, &zero).pose;
        }
        [pose[0], pose[1], pose[2]]
    }

    fn take_pending_up_to(&mut self, stamp_ns: i64) -> Vec<Pending> {
        let later = self.pending.split_off(&(stamp_ns, u64::MAX));
        std::mem::replace(&mut self.pending, later)
            .into_values()
            .collect()
    }

    /// Accepts a detections message received at `now_s`: returns the filter calls it makes
    /// due (possibly none: it waits for odometry).
    pub fn push_detections(
        &mut self,
        batch: DetectionBatch,
        now_s: f64,
    ) -> Result<Vec<Step>, QueueError> {
        if let Some(last) = self.last_detection_ns {
            if batch.stamp_ns < last {
                return Err(QueueError::DetectionStampBackwards {
                    stamp_ns: batch.stamp_ns,
                    applied_ns: last,
                });
            }
        }
        if let Some(o) = self.last_odometry {
            if batch.stamp_ns == o.stamp_ns {
                self.mark_detection(batch.stamp_ns);
                return Ok(vec![Step::Update {
                    batch,
                    release: Release::InOrder,
                }]);
            }
            if batch.stamp_ns < o.stamp_ns {
                if dt_between(batch.stamp_ns, o.stamp_ns) > self.config.max_latency_s {
                    return Err(QueueError::DetectionTooOld {
                        stamp_ns: batch.stamp_ns,
                        odometry_ns: o.stamp_ns,
                    });
                }
                let mut batch = batch;
                let motion = self.motion_since(batch.stamp_ns);
                batch.sensor.mount = mount_before_motion(&batch.sensor.mount, motion);
                self.mark_detection(batch.stamp_ns);
                return Ok(vec![Step::Update {
                    batch,
                    release: Release::Late,
                }]);
            }
        }
        self.seq += 1;
        self.pending.insert(
            (batch.stamp_ns, self.seq),
            Pending {
                batch,
                received_s: now_s,
            },
        );
        let mut steps = Vec::new();
        while self.pending.len() > self.config.max_pending {
            let Some((_, oldest)) = self.pending.pop_first() else {
                break;
            };
            self.mark_detection(oldest.batch.stamp_ns);
            steps.push(Step::Update {
                batch: oldest.batch,
                release: Release::Overflow,
            });
        }
        Ok(steps)
    }

    /// Releases the detections that waited `max_detection_wait_s` or longer at `now_s` (and
    /// every pending one with an older stamp, to keep the stamp order), at the current
    /// estimate.
    pub fn poll(&mut self, now_s: f64) -> Vec<Step> {
        if self.config.max_wait_s <= 0.0 {
            return Vec::new();
        }
        let wait = self.config.max_wait_s;
        let Some(&(stamp, seq)) = self
            .pending
            .iter()
            .filter(|(_, p)| p.received_s + wait <= now_s)
            .map(|(k, _)| k)
            .next_back()
        else {
            return Vec::new();
        };
        let later = self.pending.split_off(&(stamp, seq + 1));
        let due = std::mem::replace(&mut self.pending, later);
        due.into_values()
            .map(|p| {
                self.mark_detection(p.batch.stamp_ns);
                Step::Update {
                    batch: p.batch,
                    release: Release::Timeout,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ObservationNoiseStd;
    use crate::observation_model::SensorMount;
    use rand::{RngExt, SeedableRng};

    const MS: i64 = 1_000_000;

    fn config(source: OdometrySource, model: MotionModelKind) -> QueueConfig {
        QueueConfig {
            source,
            model,
            max_pending: 1000,
            max_wait_s: 0.0,
            max_latency_s: 1.0,
        }
    }

    fn odom(t_ms: i64, pose: [f64; 3], v: f64, w: f64) -> OdometrySample {
        OdometrySample {
            stamp_ns: t_ms * MS,
            pose,
            v_mps: v,
            omega_radps: w,
        }
    }

    fn det(t_ms: i64, tag: u32) -> DetectionBatch {
        DetectionBatch {
            stamp_ns: t_ms * MS,
            observations: vec![Observation {
                range_m: 1.0,
                bearing_rad: 0.0,
                id: Some(tag),
            }],
            sensor: SensorSetup {
                mount: SensorMount {
                    x_m: 0.0,
                    y_m: 0.0,
                    yaw_rad: 0.0,
                },
                noise: ObservationNoiseStd {
                    range_m: 0.1,
                    bearing_rad: 0.01,
                },
            },
        }
    }

    fn tag(step: &Step) -> Option<u32> {
        match step {
            Step::Update { batch, .. } => batch.observations[0].id,
            Step::Predict { .. } => None,
        }
    }

    #[test]
    fn first_odometry_only_sets_the_origin() {
        let mut q = InputQueue::new(config(OdometrySource::Twist, MotionModelKind::Velocity));
        assert!(q.push_detections(det(0, 1), 0.0).unwrap().is_empty());
        let steps = q.push_odometry(odom(0, [0.0; 3], 1.0, 0.5)).unwrap();
        assert_eq!(steps.len(), 1);
        assert_eq!(tag(&steps[0]), Some(1));
        assert_eq!(q.applied_ns(), Some(0));
        let steps = q.push_odometry(odom(100, [0.0; 3], 2.0, 0.5)).unwrap();
        assert_eq!(
            steps,
            vec![Step::Predict {
                from_ns: 0,
                to_ns: 100 * MS,
                input: MotionInput::Velocity {
                    v_mps: 2.0,
                    omega_radps: 0.5,
                    dt_s: 0.1
                }
            }]
        );
    }

    #[test]
    fn twist_inputs_match_the_offline_adapter_exactly() {
        // dt from integer nanoseconds; the odometry model gets (v·dt, ω·dt, dt).
        let mut q = InputQueue::new(config(OdometrySource::Twist, MotionModelKind::Odometry));
        let (v, w) = (std::f64::consts::FRAC_PI_4, 0.19634954084936207);
        q.push_odometry(odom(0, [0.0; 3], 0.0, 0.0)).unwrap();
        let steps = q.push_odometry(odom(250, [9.0; 3], v, w)).unwrap();
        let dt = 0.25;
        assert_eq!(
            steps,
            vec![Step::Predict {
                from_ns: 0,
                to_ns: 250 * MS,
                input: MotionInput::Odometry {
                    ds_m: v * dt,
                    dtheta_rad: w * dt,
                    dt_s: dt
                }
            }]
        );
        // 0.1 s steps from nanosecond stamps give exactly the f64 0.1.
        let mut q = InputQueue::new(config(OdometrySource::Twist, MotionModelKind::Velocity));
        q.push_odometry(odom(700, [0.0; 3], 0.0, 0.0)).unwrap();
        match q.push_odometry(odom(800, [0.0; 3], v, w)).unwrap()[0] {
            Step::Predict {
                input: MotionInput::Velocity { dt_s, .. },
                ..
            } => assert_eq!(dt_s, 0.1),
            ref s => panic!("{s:?}"),
        }
    }

    #[test]
    fn pose_delta_inverts_the_odometry_model() {
        let p0 = [1.0, 2.0, 3.0];
        let (ds, dth): (f64, f64) = (0.7, 0.4);
        let mid = p0[2] + dth / 2.0;
        let p1 = [
            p0[0] + ds * mid.cos(),
            p0[1] + ds * mid.sin(),
            wrap_angle(p0[2] + dth),
        ];
        let (ds2, dth2) = pose_delta(p0, p1);
        assert!((ds2 - ds).abs() < 1e-12 && (dth2 - dth).abs() < 1e-12);
        // Reversing gives a negative Δs.
        let (back, _) = pose_delta([0.0, 0.0, 0.0], [-0.5, 0.0, 0.0]);
        assert!((back + 0.5).abs() < 1e-15);
    }

    #[test]
    fn a_detection_between_odometry_splits_the_interval() {
        let mut q = InputQueue::new(config(OdometrySource::PoseDelta, MotionModelKind::Odometry));
        q.push_odometry(odom(0, [0.0, 0.0, 0.0], 0.0, 0.0)).unwrap();
        assert!(q.push_detections(det(25, 7), 0.0).unwrap().is_empty());
        assert_eq!(q.pending(), 1);
        let steps = q
            .push_odometry(odom(100, [1.0, 0.0, 0.2], 0.0, 0.0))
            .unwrap();
        assert_eq!(steps.len(), 3);
        let (ds, dth) = pose_delta([0.0; 3], [1.0, 0.0, 0.2]);
        assert_eq!(
            steps[0],
            Step::Predict {
                from_ns: 0,
                to_ns: 25 * MS,
                input: MotionInput::Odometry {
                    ds_m: ds * 0.25,
                    dtheta_rad: dth * 0.25,
                    dt_s: 0.025
                }
            }
        );
        assert_eq!(tag(&steps[1]), Some(7));
        assert!(matches!(
            steps[2],
            Step::Predict { from_ns, to_ns, .. } if from_ns == 25 * MS && to_ns == 100 * MS
        ));
        assert_eq!(q.pending(), 0);
    }

    #[test]
    fn stale_and_non_increasing_stamps_are_refused() {
        let mut q = InputQueue::new(config(OdometrySource::Twist, MotionModelKind::Velocity));
        q.push_odometry(odom(100, [0.0; 3], 0.0, 0.0)).unwrap();
        assert!(matches!(
            q.push_odometry(odom(100, [0.0; 3], 0.0, 0.0)),
            Err(QueueError::OdometryStampNotIncreasing { .. })
        ));
        assert!(matches!(
            q.push_odometry(odom(50, [0.0; 3], 0.0, 0.0)),
            Err(QueueError::OdometryStampNotIncreasing { .. })
        ));
        // Exactly at the filter's time: applied at once.
        assert_eq!(q.push_detections(det(100, 2), 0.0).unwrap().len(), 1);
        // Older than the last applied detection: refused.
        assert!(matches!(
            q.push_detections(det(99, 1), 0.0),
            Err(QueueError::DetectionStampBackwards { .. })
        ));
        // Late by more than max_latency_s behind the odometry: refused.
        q.push_odometry(odom(1200, [0.0; 3], 0.0, 0.0)).unwrap();
        assert!(matches!(
            q.push_detections(det(150, 3), 0.0),
            Err(QueueError::DetectionTooOld { .. })
        ));
    }

    #[test]
    fn late_detections_are_motion_compensated() {
        let mut q = InputQueue::new(config(OdometrySource::Twist, MotionModelKind::Velocity));
        q.push_odometry(odom(0, [0.0; 3], 0.0, 0.0)).unwrap();
        q.push_odometry(odom(100, [0.0; 3], 1.0, 0.0)).unwrap();
        let steps = q.push_detections(det(40, 1), 0.0).unwrap();
        let [Step::Update { batch, release }] = &steps[..] else {
            panic!("{steps:?}")
        };
        assert_eq!(*release, Release::Late);
        // 60 ms at 1 m/s straight ahead since the stamp: the sensor was 6 cm behind.
        let m = batch.sensor.mount;
        assert!((m.x_m + 0.06).abs() < 1e-12 && m.y_m.abs() < 1e-12 && m.yaw_rad.abs() < 1e-12);
        assert!(q.push_detections(det(30, 2), 0.0).is_err());
    }

    #[test]
    fn moved_mount_sees_from_the_same_place() {
        // Robot at p1, then p2 = p1 ∘ motion. The sensor at p1 ∘ mount must equal
        // p2 ∘ mount_before_motion(mount, motion).
        let compose = |a: [f64; 3], b: [f64; 3]| {
            let (s, c) = a[2].sin_cos();
            [
                a[0] + c * b[0] - s * b[1],
                a[1] + s * b[0] + c * b[1],
                wrap_angle(a[2] + b[2]),
            ]
        };
        let p1 = [1.0, -2.0, 0.7];
        let motion = [0.3, 0.1, -0.4];
        let mount = SensorMount {
            x_m: 0.2,
            y_m: -0.05,
            yaw_rad: 0.3,
        };
        let p2 = compose(p1, motion);
        let m2 = mount_before_motion(&mount, motion);
        let a = compose(p1, [mount.x_m, mount.y_m, mount.yaw_rad]);
        let b = compose(p2, [m2.x_m, m2.y_m, m2.yaw_rad]);
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-12, "{a:?} {b:?}");
        }
    }

    #[test]
    fn timeout_applies_at_the_current_estimate_without_losing_motion() {
        let mut cfg = config(OdometrySource::Twist, MotionModelKind::Velocity);
        cfg.max_wait_s = 0.5;
        let mut q = InputQueue::new(cfg);
        q.push_odometry(odom(0, [0.0; 3], 0.0, 0.0)).unwrap();
        q.push_detections(det(300, 1), 10.0).unwrap();
        q.push_detections(det(200, 2), 10.2).unwrap();
        assert_eq!(q.next_deadline(), Some(10.5));
        assert!(q.poll(10.4).is_empty());
        // The first one expires; the older-stamped second one goes with it, first.
        let steps = q.poll(10.5);
        assert_eq!(
            steps.iter().map(tag).collect::<Vec<_>>(),
            [Some(2), Some(1)]
        );
        assert!(steps.iter().all(|s| matches!(
            s,
            Step::Update {
                release: Release::Timeout,
                ..
            }
        )));
        assert_eq!(q.applied_ns(), Some(300 * MS));
        // Odometry at 100 ms (< the applied 300 ms) still brings its motion.
        let steps = q.push_odometry(odom(100, [0.0; 3], 1.0, 0.0)).unwrap();
        assert!(matches!(steps[..], [Step::Predict { from_ns: 0, .. }]));
        assert!(matches!(
            q.push_detections(det(250, 3), 11.0),
            Err(QueueError::DetectionStampBackwards { .. })
        ));
    }

    #[test]
    fn overflow_releases_the_oldest() {
        let mut cfg = config(OdometrySource::Twist, MotionModelKind::Velocity);
        cfg.max_pending = 2;
        let mut q = InputQueue::new(cfg);
        q.push_odometry(odom(0, [0.0; 3], 0.0, 0.0)).unwrap();
        assert!(q.push_detections(det(20, 2), 0.0).unwrap().is_empty());
        assert!(q.push_detections(det(10, 1), 0.0).unwrap().is_empty());
        let steps = q.push_detections(det(30, 3), 0.0).unwrap();
        assert_eq!(steps.len(), 1);
        assert_eq!(tag(&steps[0]), Some(1));
        assert!(matches!(
            steps[0],
            Step::Update {
                release: Release::Overflow,
                ..
            }
        ));
        assert_eq!(q.pending(), 2);
    }

    /// The same stamps, interleaved in any order that keeps each topic's own order, give the
    /// same filter calls.
    #[test]
    fn jittered_arrival_gives_the_same_calls() {
        enum Msg {
            Odom(OdometrySample),
            Det(DetectionBatch),
        }
        for (source, model) in [
            (OdometrySource::Twist, MotionModelKind::Velocity),
            (OdometrySource::Twist, MotionModelKind::Odometry),
            (OdometrySource::PoseDelta, MotionModelKind::Odometry),
            (OdometrySource::PoseDelta, MotionModelKind::Velocity),
        ] {
            let odoms: Vec<_> = (0..40)
                .map(|k| {
                    let t = f64::from(k as u32) * 0.1;
                    odom(k * 100, [t, 0.5 * t, 0.3 * t], 1.0 + 0.01 * t, 0.3)
                })
                .collect();
            // Detections at odometry stamps, between them, and several at one stamp.
            let dets: Vec<_> = [50, 100, 100, 330, 800, 1200, 1250, 2000, 3900]
                .iter()
                .enumerate()
                .map(|(i, &t)| det(t, i as u32))
                .collect();
            let run = |order: &[bool]| {
                let mut q = InputQueue::new(config(source, model));
                let (mut oi, mut di) = (0, 0);
                let mut steps = Vec::new();
                for &is_odom in order {
                    let msg = if is_odom {
                        oi += 1;
                        Msg::Odom(odoms[oi - 1])
                    } else {
                        di += 1;
                        Msg::Det(dets[di - 1].clone())
                    };
                    match msg {
                        Msg::Odom(o) => steps.extend(q.push_odometry(o).unwrap()),
                        Msg::Det(d) => steps.extend(q.push_detections(d, 0.0).unwrap()),
                    }
                }
                assert_eq!(q.pending(), 0);
                steps
            };
            // Reference: merged by stamp, odometry first on ties.
            let mut reference = Vec::new();
            {
                let (mut oi, mut di) = (0, 0);
                while oi < odoms.len() || di < dets.len() {
                    let odom_next = di == dets.len()
                        || (oi < odoms.len() && odoms[oi].stamp_ns <= dets[di].stamp_ns);
                    reference.push(odom_next);
                    if odom_next {
                        oi += 1
                    } else {
                        di += 1
                    }
                }
            }
            let expected = run(&reference);
            assert_eq!(expected.iter().filter(|s| tag(s).is_some()).count(), 9);
            let mut rng = rand::rngs::StdRng::seed_from_u64(5);
            for _ in 0..200 {
                // Random interleaving in which every detection still arrives before the
                // first odometry stamped after it (later ones are refused as stale).
                let mut order = Vec::new();
                let (mut oi, mut di) = (0, 0);
                while oi < odoms.len() || di < dets.len() {
                    let odom_allowed = oi < odoms.len()
                        && (di == dets.len() || odoms[oi].stamp_ns <= dets[di].stamp_ns);
                    let det_allowed = di < dets.len();
                    let take_odom = odom_allowed && (!det_allowed || rng.random_bool(0.5));
                    order.push(take_odom);
                    if take_odom {
                        oi += 1
                    } else {
                        di += 1
                    }
                }
                assert_eq!(run(&order), expected, "{source:?} {model:?}");
            }
        }
    }
}
