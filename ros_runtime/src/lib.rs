//! ROS 2 runtime plumbing shared by the nodes, on ros2-client 0.12.1 (RustDDS); the
//! messages it carries are the wire types of the `ekf_slam_msgs` crate (lib `msgs`).
//!
//! | module | what |
//! |---|---|
//! | [`context`] | DDS participant from `ROS_DOMAIN_ID` / `ROS_AUTOMATIC_DISCOVERY_RANGE` ([`make_context`]); `ROS_STATIC_PEERS` by an SPDP relay ([`context::static_peers`]) |
//! | [`ros_args`] | `--ros-args` parsing ([`RosArgs`]) and remapping |
//! | [`names`] | name validation/expansion (`odom` in `/x` → `/x/odom`, `~/s` → `/x/node/s`) |
//! | [`params`] | parameter files + `-p` merged over defaults, typed deserialization ([`Params`]) |
//! | [`qos`] | QoS presets matching rclcpp/rclpy/tf2_ros; [`qos::compat`]: requested-vs-offered checks that name each remote endpoint a QoS mismatch keeps from matching |
//! | [`pubsub`] | resolved-name publishers/subscriptions, waiting for matches |
//! | [`clock`] | `/clock` (`rosgraph_msgs/Clock`) and `use_sim_time` ([`RosClock`]) |
//! | [`shutdown`] | SIGINT/SIGTERM and orderly teardown |
//! | [`logging`] | stderr logger, `/rosout`, [`RateLimitedLog`] |
//! | [`dds_test_support`] | for tests and benchmarks only: the network-namespace guard, loopback participants, waits |
//!
//! See `ros_runtime/README.md` for the design notes. A node puts them together like
//! this (tokio multi-thread runtime, spinner spawned right after the node is created — see
//! ros2-client issue #58):
//!
//! ```no_run
//! use std::time::Duration;
//! use futures::StreamExt;
//! use msgs::{geometry_msgs::PoseStamped, nav_msgs::Odometry, std_msgs::Header};
//! use ros_runtime::{self as runtime, clock, pubsub, qos, shutdown, ContextSettings, RosArgs, RosClock};
//!
//! #[derive(serde::Serialize, serde::Deserialize, Default)]
//! #[serde(deny_unknown_fields)]
//! struct Config { frame_id: String }
//!
//! #[tokio::main(flavor = "multi_thread", worker_threads = 2)]
//! async fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     let args = RosArgs::from_env()?;                      // --ros-args -r/-p/--params-file
//!     runtime::logging::init_logging(args.log_level);
//!     let mut signals = runtime::ShutdownSignal::install()?; // SIGINT/SIGTERM from now on
//!     let id = args.node_identity("slam_node", "/")?;       // after __node/__ns remaps
//!     let mut params = runtime::load_params(&Config::default(), &args, &id.fully_qualified_name())?;
//!     let options = params.declare_on(Default::default());  // `ros2 param get` mirror
//!     let clock = RosClock::from_params(&mut params)?;      // takes `use_sim_time`
//!     let config: Config = params.deserialize()?;           // errors name key + file
//!
//!     let context = runtime::make_context(&ContextSettings::from_env()?)?;
//!     let mut node = runtime::context::create_node(&context, &id, options)?;
//!     let spinner = tokio::spawn(node.spinner()?.spin());   // spawn it at once
//!     let clock_task = clock::spawn_clock_follower(&mut node, &clock)?;
//!     let (odom, _) = pubsub::create_subscription::<Odometry>(
//!         &mut node, &args, "odom", &qos::sensor_reliable(100))?;
//!     let (pose, _) = pubsub::create_publisher::<PoseStamped>(
//!         &mut node, &args, "~/pose", &qos::latched())?;
//!
//!     let work = async {
//!         let stream = odom.async_stream();
//!         futures::pin_mut!(stream);
//!         while let Some(Ok((msg, _info))) = stream.next().await {
//!             let header = Header::new(clock.now(), config.frame_id.clone());
//!             let _ = pose.publish(PoseStamped { header, pose: msg.pose.pose });
//!         }
//!     };
//!     tokio::select! { _ = signals.wait() => {}, _ = work => {} }
//!
//!     if let Some(task) = clock_task { task.abort(); }
//!     drop((odom, pose));
//!     shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
//!     drop(context); // peers now see the participant leave
//!     Ok(())
//! }
//! ```
//!
//! Nothing in this crate opens a socket except [`make_context`] and what is built on the
//! context it returns.

pub mod clock;
pub mod context;
pub mod dds_test_support;
mod error;
pub mod logging;
pub mod names;
pub mod params;
pub mod pubsub;
pub mod qos;
pub mod ros_args;
pub mod shutdown;

pub use clock::{ClockPublisher, RosClock};
pub use context::{make_context, ContextSettings, DiscoveryRange};
pub use error::RuntimeError;
pub use logging::{RateLimitedLog, Rosout};
pub use names::NodeIdentity;
pub use params::{load_params, ParamError, ParamOrigin, Params};
pub use ros_args::{LogLevel, RosArgs, RosArgsError};
pub use shutdown::{ShutdownReason, ShutdownSignal};
