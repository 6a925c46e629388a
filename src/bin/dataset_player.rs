//! `dataset_player`: a dataset scenario's recorded robot log replayed as a ROS 2 node
//! (`sim_node::node::replay`), for a slam node or any other consumer of its topics.
//!
//! ```text
//! dataset_player DATASET_SCENARIO [--speed X] [--lockstep] [--exit-when-done]
//!                [--ros-args -r __ns:=/robot2 -p name:=value --params-file FILE ...]
//! ```
//! See `dataset_player --help`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use ekf_slam::dataset_run::{DatasetInput, DatasetScenario};
use ekf_slam::demo::dataset::replay_input;
use ros_runtime::{self as runtime, ContextSettings, ParamOrigin, RosArgs};
use sim_node::node::params::SimNodeParams;
use sim_node::node::replay::{run_replay_node, ReplaySetup};

const ABOUT: &str = "Replays the robot log of a dataset scenario (config/datasets/*.yaml) as \
a ROS 2 node, with the log's own stamps: nav_msgs/Odometry on `odom`, \
mrpt_msgs/ObservationRangeBearing on `landmark_detections` (the scenario's window and \
image-edge gate; the filter's noise as the messages' σ), odom -> base_link on `/tf` and \
`/clock`. Topics are relative: `-r __ns:=/robot2` puts them in /robot2.";

const AFTER: &str = "\
Pacing:
  default     wall clock: log time runs at --speed (1 = real time) whatever listens
  --lockstep  also wait for the estimator's outputs (flow_control.pose_topics / .state_topics,
              default slam/pose and slam/state in the namespace) before the first sample and
              pace on them: every scan is applied before the next step, so the estimate is
              that of `ekf-slam run` on the same file. With --speed 0: as fast as it goes.

Parameters (ROS 2 YAML `dataset_player: ros__parameters:`, or -p), those of sim_node that
apply to a replay (see config/sim_node.yaml): speed, publish_clock, frames.*, qos_depth,
min_subscribers, match_timeout_s, flow_control.*, linger_s, exit_when_done.
The options above override the parameters of the same name.

Several robots on one domain: one player per robot, each in its namespace, and at most one
/clock (`-p publish_clock:=false` on the others; their slam nodes stamp with the odometry
either way). With `-r /tf:=tf` each robot's transforms stay in its namespace (README, \"Five
robots at once\").

Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE (LOCALHOST = loopback only).

Examples:
  dataset_player mrclam1_robot2 --print-slam-params > robot2_slam.yaml
  slam_node --ros-args -r __ns:=/robot2 -r /tf:=tf --params-file robot2_slam.yaml
  dataset_player config/datasets/mrclam1_robot2.yaml --ros-args -r __ns:=/robot2 -r /tf:=tf
  dataset_player mrclam1_robot3 --speed 0 --lockstep --exit-when-done \\
      --ros-args -r __ns:=/robot3 -r /tf:=tf -p publish_clock:=false";

#[derive(Parser, Debug)]
#[command(name = "dataset_player", version, about = ABOUT, after_help = AFTER)]
struct Cli {
    /// Dataset scenario file, or a bare name in config/datasets/.
    scenario: String,
    /// Log seconds per wall-clock second; 0 = as fast as possible (parameter `speed`).
    #[arg(long)]
    speed: Option<f64>,
    /// Pace on the estimator's outputs (see below).
    #[arg(long)]
    lockstep: bool,
    /// Exit after the log instead of waiting for Ctrl-C (parameter `exit_when_done`).
    #[arg(long)]
    exit_when_done: bool,
    /// Print the parameters file of the slam_node `ekf-slam demo` runs on this scenario
    /// (`slam_node --ros-args --params-file FILE`) and exit.
    #[arg(long)]
    print_slam_params: bool,
}

fn main() -> ExitCode {
    // Before anything else: clap sees only the arguments outside `--ros-args`.
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("dataset_player: {e}");
            return ExitCode::from(2);
        }
    };
    let cli = match Cli::try_parse_from(
        std::iter::once("dataset_player".to_owned()).chain(args.user_args.iter().cloned()),
    ) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    runtime::logging::init_logging(args.log_level);
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("dataset_player: cannot start the async runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    match runtime.block_on(run(args, cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            log::error!("{e}");
            ExitCode::FAILURE
        }
    }
}

async fn run(args: RosArgs, cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    let mut signals = runtime::ShutdownSignal::install()?;
    let path = ekf_slam::dataset_run::scenario::resolve(&cli.scenario)
        .unwrap_or_else(|| PathBuf::from(&cli.scenario));
    let scenario = DatasetScenario::load(&path)?;
    if cli.print_slam_params {
        print!("{}", ekf_slam::demo::dataset::slam_params_yaml(&scenario)?);
        return Ok(());
    }
    let input =
        DatasetInput::load(&scenario.dataset).map_err(|e| format!("{}: {e}", path.display()))?;
    let identity = args.node_identity("dataset_player", "/")?;
    let mut params = runtime::load_params(
        &SimNodeParams::default(),
        &args,
        &identity.fully_qualified_name(),
    )?;
    let cli_origin = || ParamOrigin::Other("the command-line options".into());
    if let Some(s) = cli.speed {
        params.set("speed", s.into(), cli_origin())?;
    }
    if cli.exit_when_done {
        params.set("exit_when_done", true.into(), cli_origin())?;
    }
    let mut config: SimNodeParams = params.deserialize()?;
    config.validate()?;
    if !cli.lockstep {
        // Wall-clock pacing only: a consumer that publishes no slam outputs must not
        // slow the log down.
        config.flow_control.pose_topics.clear();
        config.flow_control.state_topics.clear();
        if config.speed == 0.0 {
            log::warn!(
                "--speed 0 without --lockstep publishes as fast as the sockets go: a slow \
                 subscriber may lose samples beyond qos_depth"
            );
        }
    }
    log::info!(
        "{}: robot {} of {} ({} steps), {}",
        identity.fully_qualified_name(),
        input.log.robot,
        scenario.dataset.dir.display(),
        sim_node::dataset::DatasetSource::new(&input.log, input.window)?.count(),
        if cli.lockstep {
            "lockstep on the estimator's outputs".to_owned()
        } else if config.speed > 0.0 {
            format!("×{} wall clock", config.speed)
        } else {
            "as fast as possible".to_owned()
        }
    );
    let setup = ReplaySetup {
        args: args.clone(),
        identity,
        options: params.declare_on(ros2_client::NodeOptions::new().enable_rosout(true)),
        params: config,
        input: replay_input(&scenario, &input),
        log_level: args.log_level,
        wait_for_flow_publishers: cli.lockstep,
        progress: None,
    };
    let context = runtime::make_context(&ContextSettings::from_env()?)?;
    let summary = run_replay_node(&context, setup, async move {
        let reason = signals.wait().await;
        log::info!("received {reason:?}, shutting down");
    })
    .await?;
    drop(context); // peers see the participant leave
    println!(
        "dataset_player: {} steps, {} scans, {} detections in {:.2} s; {} flow-control waits, \
         {} timeouts{}",
        summary.steps,
        summary.scans,
        summary.detections,
        summary.wall_time_s,
        summary.flow_control_waits,
        summary.flow_control_timeouts,
        if summary.interrupted {
            " (interrupted)"
        } else {
            ""
        }
    );
    Ok(())
}
