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
//!
//! The motion of an interval is `motion`'s job; moving a late detection's sensor mount back
//! along the motion since its stamp is `late`'s.

mod late;
mod motion;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use self::late::MotionHistory;
use self::motion::interval_motion;
use super::convert::{DetectionBatch, OdometrySample};
use crate::config::MotionModelKind;
use crate::motion_model::MotionInput;

pub use self::late::mount_before_motion;
pub use self::motion::{dt_between, pose_delta};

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
    /// Pose deltas of the `odom_frame → base_frame` transform on `/tf`, for drivers that
    /// publish odometry only as TF; the `odom` topic is then ignored.
    Tf,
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
    history: MotionHistory,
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
            history: MotionHistory::default(),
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
                            input: interval_motion(&self.config, &o, &sample, cursor, t),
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
                        input: interval_motion(&self.config, &o, &sample, cursor, sample.stamp_ns),
                    });
                }
            }
        }
        self.mark_applied(sample.stamp_ns);
        self.last_odometry = Some(sample);
        self.history
            .record(&steps, sample.stamp_ns, self.config.max_latency_s);
        Ok(steps)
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
                let motion = self.history.motion_since(batch.stamp_ns);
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
mod tests;
