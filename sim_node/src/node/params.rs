//! The ROS 2 parameters of the `sim_node` binary (`config/sim_node.yaml`).
//!
//! Every field is a parameter of the same (dotted) name, settable in a params file under
//! `sim_node: ros__parameters:` or with `-p name:=value`. `use_sim_time` is not part of this
//! struct: the simulator *is* the clock source and always stamps in simulated time.

use serde::{Deserialize, Serialize};

use super::convert::Frames;

/// Frame names (`frames.map`, `frames.odom`, `frames.base_link`, `frames.sensor`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameParams {
    /// World frame of the truth.
    pub map: String,
    /// Odometry frame (parent of `/tf` odom → base_link).
    pub odom: String,
    /// Robot frame; also the frame of the detections of a sensor at the robot's origin.
    pub base_link: String,
    /// Frame of a mounted sensor (`sensor.mount` in the scenario): `base_link` → it is
    /// published on `/tf_static`.
    pub sensor: String,
}

impl Default for FrameParams {
    fn default() -> Self {
        let f = Frames::default();
        FrameParams {
            map: f.map,
            odom: f.odom,
            base_link: f.base_link,
            sensor: f.sensor,
        }
    }
}

impl FrameParams {
    /// As the converter's [`Frames`].
    pub fn to_frames(&self) -> Frames {
        Frames {
            map: self.map.clone(),
            odom: self.odom.clone(),
            base_link: self.base_link.clone(),
            sensor: self.sensor.clone(),
        }
    }
}

/// Flow control: never run more than `window_steps` ahead of the estimators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowControlParams {
    /// `geometry_msgs/PoseWithCovarianceStamped` topics (resolved like the node's own
    /// topics) whose stamps show how far each estimator has got. Before publishing step k
    /// the simulator waits until every one of them that has a publisher reports a stamp
    /// ≥ t_(k − window_steps). Empty: no such pacing (only the reliable history).
    pub pose_topics: Vec<String>,
    /// `ekf_slam_msgs/SlamState` topics: after a scan at t_j the simulator publishes
    /// nothing more until every one of them that has a publisher reports a stamp ≥ t_j
    /// (the scan was applied), so that the next odometry cannot overtake the scan.
    pub state_topics: Vec<String>,
    /// How many steps the simulator may run ahead (≥ 1). Keep `window_steps × 2 <
    /// qos_depth` so that even a stalled subscriber's history never overflows.
    pub window_steps: u64,
    /// How long to wait for a lagging estimator before warning and going on, s (0 = wait
    /// forever).
    pub timeout_s: f64,
    /// Before the first sample, wait (up to `match_timeout_s`) until every pose and state
    /// topic has a publisher. Without it, pacing starts only once they are discovered, and
    /// the first steps can overtake an estimator whose outputs were found late (a slow
    /// discovery, such as unicast to static peers).
    pub wait_for_publishers: bool,
}

impl Default for FlowControlParams {
    fn default() -> Self {
        FlowControlParams {
            pose_topics: vec!["slam/pose".into()],
            state_topics: vec!["slam/state".into()],
            window_steps: 20,
            timeout_s: 10.0,
            wait_for_publishers: false,
        }
    }
}

/// The in-process evaluator (`evaluate: true`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluatorParams {
    /// Namespaces of the estimators to evaluate, relative to the simulator's namespace
    /// (`""` = the same namespace). Each gets an evaluator node named `evaluator` there,
    /// subscribing `slam/pose` and `slam/state` and publishing `evaluation`.
    pub namespaces: Vec<String>,
    /// Score the scans from the estimator's `slam/associations` (slam_node publishes it):
    /// the offline runner's association scoring, tentative landmarks left out. An
    /// estimator without that topic is scored from `slam/state` as before.
    pub associations: bool,
}

impl Default for EvaluatorParams {
    fn default() -> Self {
        EvaluatorParams {
            namespaces: vec![String::new()],
            associations: true,
        }
    }
}

/// All parameters of the simulator node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimNodeParams {
    /// Scenario file path, or the name of a bundled scenario (`lab_yard`, `course_default`,
    /// …).
    pub scenario: String,
    /// Simulator seed; −1 = the scenario's own `seed`.
    pub seed: i64,
    /// Simulated seconds per wall-clock second: 1.0 = real time (for RViz); larger = faster;
    /// 0 = as fast as the flow control allows.
    pub speed: f64,
    /// Publish `/clock` (`rosgraph_msgs/Clock`, simulated time) for `use_sim_time` nodes.
    pub publish_clock: bool,
    /// Start paused, as if `~/pause` had been called before the first step: the time
    /// origin (step 0) goes out, then nothing until `~/step` or `~/resume`. A viewer that
    /// walks through a run from its start needs this, since a call made after the start
    /// would race the first steps. A dataset replay has no step gate and ignores it.
    pub start_paused: bool,
    /// Frame names.
    pub frames: FrameParams,
    /// History depth of the reliable `odom`, `landmark_detections` and
    /// `ground_truth/pose` publishers.
    pub qos_depth: u64,
    /// Wait for at least this many subscribers on both `odom` and `landmark_detections`
    /// before the first sample (0 = start at once; samples nobody has matched yet are lost).
    pub min_subscribers: u64,
    /// How long to wait for them, s (0 = forever).
    pub match_timeout_s: f64,
    /// Flow control.
    pub flow_control: FlowControlParams,
    /// Seconds to wait after the last step before exiting, for late subscribers and
    /// retransmissions (ignored unless `exit_when_done`).
    pub linger_s: f64,
    /// Exit after the run (and `linger_s`); otherwise keep the node (and the latched
    /// ground truth) up until SIGINT/SIGTERM.
    pub exit_when_done: bool,
    /// Run the evaluator node(s) in this process.
    pub evaluate: bool,
    /// Evaluator settings.
    pub evaluator: EvaluatorParams,
}

impl Default for SimNodeParams {
    fn default() -> Self {
        SimNodeParams {
            scenario: "lab_yard".into(),
            seed: -1,
            speed: 1.0,
            publish_clock: true,
            start_paused: false,
            frames: FrameParams::default(),
            qos_depth: 1000,
            min_subscribers: 1,
            match_timeout_s: 60.0,
            flow_control: FlowControlParams::default(),
            linger_s: 1.0,
            exit_when_done: false,
            evaluate: true,
            evaluator: EvaluatorParams::default(),
        }
    }
}

impl SimNodeParams {
    /// Checks the values; the message names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        if self.scenario.trim().is_empty() {
            return Err("`scenario` must name a scenario file or a bundled scenario".into());
        }
        if self.seed < -1 {
            return Err(format!(
                "`seed` must be ≥ 0, or −1 for the scenario's seed, got {}",
                self.seed
            ));
        }
        if !(self.speed.is_finite() && self.speed >= 0.0) {
            return Err(format!(
                "`speed` must be ≥ 0 (0 = as fast as possible), got {}",
                self.speed
            ));
        }
        for (key, v) in [
            ("match_timeout_s", self.match_timeout_s),
            ("flow_control.timeout_s", self.flow_control.timeout_s),
            ("linger_s", self.linger_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("`{key}` must be ≥ 0 s, got {v}"));
            }
        }
        if self.qos_depth == 0 || self.qos_depth > 100_000 {
            return Err(format!(
                "`qos_depth` must be in 1..=100000, got {}",
                self.qos_depth
            ));
        }
        if self.flow_control.window_steps == 0 {
            return Err("`flow_control.window_steps` must be ≥ 1".into());
        }
        for (key, name) in [
            ("frames.map", &self.frames.map),
            ("frames.odom", &self.frames.odom),
            ("frames.base_link", &self.frames.base_link),
            ("frames.sensor", &self.frames.sensor),
        ] {
            if name.is_empty() || name.starts_with('/') || name.contains(char::is_whitespace) {
                return Err(format!(
                    "`{key}` must be a non-empty frame name without a leading `/` or \
                     spaces, got {name:?}"
                ));
            }
        }
        Ok(())
    }

    /// The seed to use for a scenario whose own seed is `scenario_seed`.
    pub fn effective_seed(&self, scenario_seed: u64) -> u64 {
        u64::try_from(self.seed).unwrap_or(scenario_seed)
    }
}

#[cfg(test)]
mod tests;
