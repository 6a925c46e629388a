//! The ROS 2 shell of the simulator (feature `ros`): the simulator node and the evaluator
//! node, both thin adapters around the ROS-free core.
//!
//! * [`sim`] — [`run_sim_node`]: runs the [`crate::Simulator`] and publishes odometry,
//!   detections, ground truth, `/tf` and `/clock` in simulated time;
//! * [`eval`] — [`run_evaluator_node`]: subscribes to an estimator's `slam/pose` and
//!   `slam/state`, scores them with [`crate::evaluator`] against the truth (which it
//!   regenerates from the scenario and seed: the estimator never sees it), publishes
//!   `evaluation` and returns the rows and the summary;
//! * [`convert`] — the pure message builders (stamps `t_k = k·dt_ns`, dead reckoning);
//! * [`replay`] — [`run_replay_node`]: a recorded robot log ([`crate::dataset`]) published
//!   on the simulator node's topics, with its own stamps and the same flow control;
//! * [`params`] — the parameters of the `sim_node` binary (`config/sim_node.yaml`);
//! * [`scenario`] — scenario files by path or bundled name.
//!
//! # Topics
//!
//! Relative names resolve in the node's namespace and can be remapped (`-r odom:=…`).
//!
//! | topic | type | QoS | content |
//! |---|---|---|---|
//! | `odom` | `nav_msgs/Odometry` | reliable, volatile, keep last `qos_depth` | `odom` → `base_link`; pose = dead reckoning of the noisy odometry (3×3 covariance in the x, y, yaw slots); twist = measured `v` (linear.x) and `ω` (angular.z), covariance `σ_v²`, `σ_ω²`. One message per step, plus one at t = 0 (zero twist) |
//! | `landmark_detections` | `mrpt_msgs/ObservationRangeBearing` | reliable, volatile, keep last `qos_depth` | frame `base_link`, `sensor_pose_on_robot` = the scenario's sensor mount (identity by default), sensor range limits and noise σ from the scenario; `sensed_data` = {range, yaw = bearing, pitch 0, id or −1}. Published after the step's `odom`, same stamp |
//! | `ground_truth/pose` | `geometry_msgs/PoseStamped` | reliable, volatile, keep last `qos_depth` | true pose in `map` |
//! | `ground_truth/landmarks` | `visualization_msgs/MarkerArray` | reliable, transient local, keep last 1 | true landmarks: one `SPHERE_LIST` + one label each, in `map` |
//! | `/tf` | `tf2_msgs/TFMessage` | reliable, volatile, keep last 100 (tf2_ros) | `odom` → `base_link` (dead reckoning) |
//! | `/tf_static` | `tf2_msgs/TFMessage` | reliable, transient local (tf2_ros) | `base_link` → `frames.sensor`, only for a scenario whose sensor has a `mount`; published once before the run |
//! | `/clock` | `rosgraph_msgs/Clock` | best effort, volatile, keep last 1 (rclcpp `ClockQoS`) | simulated time, `t_k` before the step's messages |
//! | `slam/pose` (sub, flow control) | `geometry_msgs/PoseWithCovarianceStamped` | reliable, volatile, keep last `qos_depth` | stamps show how far the estimator got |
//!
//! The evaluator node (one per estimator namespace):
//!
//! | topic | type | QoS | content |
//! |---|---|---|---|
//! | `slam/pose` (sub) | `geometry_msgs/PoseWithCovarianceStamped` | reliable, volatile, keep last 1000 | the estimate's stamps |
//! | `slam/state` (sub) | `ekf_slam_msgs/SlamState` | reliable, volatile, keep last 1000 | pose, map and covariance evaluated at each step |
//! | `evaluation` | `ekf_slam_msgs/EvaluationState` | reliable, volatile, keep last 100 | per step: position/heading error, map RMS with n/N, pose NEES, wrong associations |
//!
//! # Time
//!
//! Every stamp is simulated time from integer nanoseconds, `t_k = k·dt_ns` with
//! `dt_ns = round(dt_s·1e9)`, so `(t_k − t_(k−1))/1e9 == dt_s` exactly (checked at start-up,
//! [`crate::step_clock::StepClock`]).

pub mod convert;
pub mod eval;
pub mod params;
pub mod replay;
pub mod scenario;
pub mod sim;

pub use eval::{
    run_evaluator_node, EvaluatorNodeError, EvaluatorOutcome, EvaluatorSetup, StateCadence,
};
pub use params::SimNodeParams;
pub use replay::{run_replay_node, ReplayInput, ReplaySetup};
pub use scenario::NodeScenario;
pub use sim::{run_sim_node, SimNodeError, SimNodeSetup, SimProgress, SimRunSummary};
