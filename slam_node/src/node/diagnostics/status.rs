//! The node's `/diagnostics` ([`DiagnosticArray`]): three statuses built from the node's
//! state over the window since the previous publication, without DDS.
//!
//! | status | level |
//! |---|---|
//! | `<node>: inputs` | WARN when no odometry arrived in the window after some had; OK otherwise |
//! | `<node>: drops` | WARN when any drop counter rose in the window (the reasons in the message) |
//! | `<node>: filter` | ERROR when the filter refused an input in the window (numerical failure); WARN when the windowed NIS test is overconfident or pessimistic; OK otherwise |
//!
//! `<node>` is the fully qualified node name without its leading slash (`slam_node`,
//! `robot1/slam_node`), as diagnostic_updater's ROS 2 port named its statuses; the
//! namespace keeps two slam_nodes apart. Hardware IDs are empty (software).
//!
//! Keys: `inputs` has the odometry and detections rates over the window (Hz), the stamp lag
//! of the newest accepted odometry and detections behind the node's clock (s), the pending
//! detections and `max_pending_detections`, the most there ever were, the most detection
//! messages that waited for an update at once and `max_detection_backlog` (the overload
//! rule), and the messages received; `drops` has every
//! [`DropReason`] with its count since start, `total` and `in window`; `filter` has the
//! landmarks, the update calls in the window and their mean and max wall time (ms), the
//! filter errors (since start and in the window), the NIS test's verdict, sum, bounds, dof
//! and scans, and the detections the filter rejected, by reason (`rejected <reason>`).

use std::collections::BTreeMap;
use std::time::Duration;

use msgs::builtin_interfaces::Time;
use msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use msgs::std_msgs::Header;

use super::{nis_test_line, Counters, DropReason};
use crate::filter::{NisTest, NisVerdict};

/// Wall time of the filter's update calls since the last [`UpdateTimes::take`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateTimes {
    /// Update calls timed.
    pub count: u64,
    /// Their total wall time.
    pub total: Duration,
    /// The longest one.
    pub max: Duration,
}

impl UpdateTimes {
    /// Counts one update call that took `elapsed`.
    pub fn record(&mut self, elapsed: Duration) {
        self.count += 1;
        self.total += elapsed;
        self.max = self.max.max(elapsed);
    }

    /// The times so far; starts a new window.
    pub fn take(&mut self) -> UpdateTimes {
        std::mem::take(self)
    }
}

/// What the statuses are built from, read from the node's core at publication time.
#[derive(Debug, Clone, Copy)]
pub struct NodeState<'a> {
    /// The node's clock now: the stamp of the array, and the reference of the stamp lags.
    pub now: Time,
    /// Input counters since start.
    pub counters: &'a Counters,
    /// Stamp (ns) of the newest odometry accepted.
    pub newest_odometry_ns: Option<i64>,
    /// Stamp (ns) of the newest detections message accepted.
    pub newest_detections_ns: Option<i64>,
    /// Detection messages waiting for odometry.
    pub pending_detections: usize,
    /// The `max_pending_detections` parameter.
    pub max_pending_detections: usize,
    /// The `max_detection_backlog` parameter.
    pub max_detection_backlog: usize,
    /// Mapping is paused (`~/pause`): detections are ignored.
    pub paused: bool,
    /// The lifecycle state's label of a managed node (`managed: true`), `None` otherwise.
    pub lifecycle: Option<&'static str>,
    /// Landmarks in the map.
    pub landmarks: usize,
    /// The filter's update calls in the window.
    pub update_times: UpdateTimes,
    /// The filter's windowed NIS test after the last applied scan.
    pub nis_test: Option<&'a NisTest>,
    /// Detections the filter rejected, by reason, since start.
    pub rejected_by_filter: &'a BTreeMap<&'static str, u64>,
}

/// The publication schedule and the window state: the counters at the previous publication
/// and when odometry last arrived. Times are the caller's monotonic seconds.
#[derive(Debug, Clone)]
pub struct StatusWindow {
    name: String,
    period_s: f64,
    started_s: f64,
    previous: Counters,
    odometry_seen: u64,
    odometry_at_s: Option<f64>,
}

impl StatusWindow {
    /// Statuses of the node `node_fqn` every `1 / rate_hz` s from `now_s`; `None` when
    /// `rate_hz` is 0 (off).
    pub fn new(node_fqn: &str, rate_hz: f64, now_s: f64) -> Option<StatusWindow> {
        (rate_hz > 0.0).then(|| StatusWindow {
            name: node_fqn.trim_start_matches('/').to_owned(),
            period_s: 1.0 / rate_hz,
            started_s: now_s,
            previous: Counters::default(),
            odometry_seen: 0,
            odometry_at_s: None,
        })
    }

    /// Notes when odometry arrived (called on every tick, so to within a tick).
    pub fn observe(&mut self, counters: &Counters, now_s: f64) {
        if counters.odometry_received != self.odometry_seen {
            self.odometry_seen = counters.odometry_received;
            self.odometry_at_s = Some(now_s);
        }
    }

    /// Is a publication due?
    pub fn due(&self, now_s: f64) -> bool {
        now_s - self.started_s >= self.period_s
    }

    /// The statuses of the window that ends at `now_s`; starts the next window.
    pub fn build(&mut self, state: &NodeState<'_>, now_s: f64) -> DiagnosticArray {
        self.observe(state.counters, now_s);
        let window_s = (now_s - self.started_s).max(1e-9);
        let status = vec![
            self.inputs(state, window_s, now_s),
            self.drops(state.counters, window_s),
            self.filter(state, window_s),
        ];
        self.started_s = now_s;
        self.previous = state.counters.clone();
        DiagnosticArray {
            header: Header::new(state.now, ""),
            status,
        }
    }

    fn status(
        &self,
        area: &str,
        level: u8,
        message: String,
        values: Vec<KeyValue>,
    ) -> DiagnosticStatus {
        DiagnosticStatus {
            level,
            name: format!("{}: {area}", self.name),
            message,
            hardware_id: String::new(),
            values,
        }
    }

    fn inputs(&self, s: &NodeState<'_>, window_s: f64, now_s: f64) -> DiagnosticStatus {
        let c = s.counters;
        let odometry = c.odometry_received - self.previous.odometry_received;
        let detections = c.detection_messages_received - self.previous.detection_messages_received;
        let (odometry_hz, detections_hz) =
            (odometry as f64 / window_s, detections as f64 / window_s);
        let lag = |stamp: Option<i64>| match stamp {
            Some(ns) => format!("{:.3}", (s.now.to_nanos() - ns) as f64 / 1e9),
            None => "none yet".to_owned(),
        };
        let mut values = vec![
            KeyValue::new("odometry rate (Hz)", format!("{odometry_hz:.2}")),
            KeyValue::new("detections rate (Hz)", format!("{detections_hz:.2}")),
            KeyValue::new("odometry stamp lag (s)", lag(s.newest_odometry_ns)),
            KeyValue::new("detections stamp lag (s)", lag(s.newest_detections_ns)),
            KeyValue::new("pending detections", s.pending_detections.to_string()),
            KeyValue::new(
                "max_pending_detections",
                s.max_pending_detections.to_string(),
            ),
            KeyValue::new("most pending detections", c.pending_high_water.to_string()),
            KeyValue::new(
                "most detection messages waiting for an update",
                c.backlog_high_water.to_string(),
            ),
            KeyValue::new("max_detection_backlog", s.max_detection_backlog.to_string()),
            KeyValue::new("odometry received", c.odometry_received.to_string()),
            KeyValue::new(
                "detection messages received",
                c.detection_messages_received.to_string(),
            ),
            KeyValue::new(
                "/tf_static messages received",
                c.static_transform_messages.to_string(),
            ),
            KeyValue::new("/tf messages received", c.transform_messages.to_string()),
            KeyValue::new("paused", s.paused.to_string()),
            KeyValue::new(
                "detection messages ignored while paused",
                c.ignored_while_paused.to_string(),
            ),
            KeyValue::new("time-jump resets", c.time_jump_resets.to_string()),
        ];
        if let Some(state) = s.lifecycle {
            values.push(KeyValue::new("lifecycle state", state));
            values.push(KeyValue::new(
                "input messages ignored while not active",
                c.ignored_while_inactive.to_string(),
            ));
        }
        let (level, message) = match self.odometry_at_s {
            Some(at) if odometry == 0 => (
                DiagnosticStatus::WARN,
                format!("no odometry for {:.1} s", now_s - at),
            ),
            None => (DiagnosticStatus::OK, "no odometry yet".to_owned()),
            Some(_) => (
                DiagnosticStatus::OK,
                format!("odometry {odometry_hz:.1} Hz, detections {detections_hz:.1} Hz"),
            ),
        };
        let message = if s.paused {
            format!("mapping paused, detections ignored until ~/resume; {message}")
        } else {
            message
        };
        let message = match s.lifecycle {
            Some(state) if state != "active" => format!(
                "lifecycle state {state}: inputs dropped ({} so far), nothing published \
                 until activated; {message}",
                c.ignored_while_inactive
            ),
            _ => message,
        };
        self.status("inputs", level, message, values)
    }

    fn drops(&self, c: &Counters, window_s: f64) -> DiagnosticStatus {
        let mut values: Vec<KeyValue> = DropReason::ALL
            .iter()
            .map(|&r| KeyValue::new(r.as_str(), c.dropped(r).to_string()))
            .collect();
        let rose: Vec<(DropReason, u64)> = DropReason::ALL
            .iter()
            .map(|&r| (r, c.dropped(r) - self.previous.dropped(r)))
            .filter(|&(_, n)| n > 0)
            .collect();
        let in_window: u64 = rose.iter().map(|&(_, n)| n).sum();
        values.push(KeyValue::new("total", c.dropped_total().to_string()));
        values.push(KeyValue::new("in window", in_window.to_string()));
        let (level, message) = if rose.is_empty() {
            (
                DiagnosticStatus::OK,
                format!(
                    "nothing dropped in the last {window_s:.1} s ({} in total)",
                    c.dropped_total()
                ),
            )
        } else {
            let reasons: Vec<String> = rose.iter().map(|(r, n)| format!("{r}={n}")).collect();
            (
                DiagnosticStatus::WARN,
                format!(
                    "dropped in the last {window_s:.1} s: {}",
                    reasons.join(", ")
                ),
            )
        };
        self.status("drops", level, message, values)
    }

    fn filter(&self, s: &NodeState<'_>, window_s: f64) -> DiagnosticStatus {
        let t = s.update_times;
        let ms = |d: Duration| format!("{:.3}", d.as_secs_f64() * 1e3);
        let mean = if t.count > 0 {
            Duration::from_secs_f64(t.total.as_secs_f64() / t.count as f64)
        } else {
            Duration::ZERO
        };
        let refused = s.counters.dropped(DropReason::FilterError);
        let refused_in_window = refused - self.previous.dropped(DropReason::FilterError);
        let mut values = vec![
            KeyValue::new("landmarks", s.landmarks.to_string()),
            KeyValue::new("updates in window", t.count.to_string()),
            KeyValue::new("update time mean (ms)", ms(mean)),
            KeyValue::new("update time max (ms)", ms(t.max)),
            KeyValue::new("filter errors", refused.to_string()),
            KeyValue::new("filter errors in window", refused_in_window.to_string()),
            KeyValue::new(
                "NIS window",
                s.nis_test
                    .map_or("nothing fused yet", |n| n.verdict.as_str()),
            ),
        ];
        if let Some(n) = s.nis_test {
            values.extend([
                KeyValue::new("NIS sum", format!("{:.2}", n.nis_sum)),
                KeyValue::new("NIS lower bound", format!("{:.2}", n.lower)),
                KeyValue::new("NIS upper bound", format!("{:.2}", n.upper)),
                KeyValue::new("NIS dof", n.dof.to_string()),
                KeyValue::new("NIS scans", n.scans.to_string()),
            ]);
        }
        for (reason, n) in s.rejected_by_filter {
            values.push(KeyValue::new(format!("rejected {reason}"), n.to_string()));
        }
        let nis = nis_test_line(s.nis_test);
        let (level, message) = if refused_in_window > 0 {
            (
                DiagnosticStatus::ERROR,
                format!(
                    "the filter refused {refused_in_window} inputs in the last {window_s:.1} s \
                     (numerical failure; its state is unchanged); {nis}"
                ),
            )
        } else {
            let level = match s.nis_test.map(|n| n.verdict) {
                Some(NisVerdict::Overconfident | NisVerdict::Pessimistic) => DiagnosticStatus::WARN,
                Some(NisVerdict::Consistent) | None => DiagnosticStatus::OK,
            };
            (level, nis)
        };
        self.status("filter", level, message, values)
    }
}

#[cfg(test)]
mod tests;
