//! `sim_node`: the simulator as a ROS 2 node (and, with `evaluate: true`, its evaluator).
//!
//! ```text
//! sim_node [OPTIONS] [--ros-args -r from:=to -r __ns:=/x -p name:=value --params-file FILE ...]
//! ```
//! See `sim_node --help` and `config/sim_node.yaml`.

use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use ros_runtime::{self as runtime, ContextSettings, ParamOrigin, RosArgs, RosClock};
use sim_node::node::eval::{run_evaluator_node, summary_line, EvaluatorSetup};
use sim_node::node::params::SimNodeParams;
use sim_node::node::scenario;
use sim_node::node::sim::{run_sim_node, SimNodeSetup};
use tokio::sync::watch;

const ABOUT: &str = "Planar robot simulator as a ROS 2 node: publishes noisy odometry \
(nav_msgs/Odometry on `odom`), range-bearing detections (mrpt_msgs/ObservationRangeBearing on \
`landmark_detections`), the ground truth (`ground_truth/pose`, latched \
`ground_truth/landmarks`), `/tf` odom -> base_link and `/clock`, all in simulated time. With \
`evaluate: true` (default) it also runs the evaluator, which scores `slam/state` against the \
truth, publishes `evaluation` and prints the final line.";

const AFTER: &str = "\
Parameters (ROS 2 YAML `sim_node: ros__parameters:`, e.g. config/sim_node.yaml, or -p):
  scenario            path or bundled name (lab_yard, course_default, ...)   [lab_yard]
  seed                -1 = the scenario's seed                               [-1]
  speed               simulated s per wall s; 0 = as fast as possible        [1.0]
  publish_clock       publish /clock (rosgraph_msgs/Clock)                   [true]
  start_paused        hold after the time origin until ~/step or ~/resume    [false]
  frames.map/.odom/.base_link                                                [map/odom/base_link]
  qos_depth           history of the reliable sensor topics                  [1000]
  min_subscribers     wait for this many on odom and landmark_detections     [1]
  match_timeout_s     ... at most this long (0 = forever)                    [60.0]
  flow_control.pose_topics / .state_topics    estimator outputs to pace on   [[slam/pose] / [slam/state]]
  flow_control.window_steps / .timeout_s                                     [20 / 10.0]
  flow_control.wait_for_publishers  wait for the estimator outputs first    [false]
  linger_s, exit_when_done                                                   [1.0, false]
  evaluate, evaluator.namespaces                                             [true, [\"\"]]
The options above override the parameters of the same name.

Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE (LOCALHOST = loopback only).

Examples:
  sim_node --ros-args --params-file config/sim_node.yaml
  sim_node --scenario course_default --speed 4 --ros-args -r __ns:=/robot1
  sim_node --speed 0 --exit-when-done --ros-args -r odom:=wheel_odom";

#[derive(Parser, Debug)]
#[command(name = "sim_node", version, about = ABOUT, after_help = AFTER)]
struct Cli {
    /// Scenario file, or a bundled scenario name (parameter `scenario`).
    #[arg(long)]
    scenario: Option<String>,
    /// Simulator seed (parameter `seed`; default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Simulated seconds per wall-clock second; 0 = as fast as possible (parameter `speed`).
    #[arg(long)]
    speed: Option<f64>,
    /// Exit after the run instead of waiting for Ctrl-C (parameter `exit_when_done`).
    #[arg(long)]
    exit_when_done: bool,
    /// Do not run the evaluator (parameter `evaluate: false`).
    #[arg(long)]
    no_evaluate: bool,
    /// List the bundled scenarios and exit.
    #[arg(long)]
    list_scenarios: bool,
}

fn main() -> ExitCode {
    // Before anything else: clap sees only the arguments outside `--ros-args`.
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("sim_node: {e}");
            return ExitCode::from(2);
        }
    };
    let cli = match Cli::try_parse_from(
        std::iter::once("sim_node".to_owned()).chain(args.user_args.iter().cloned()),
    ) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    if cli.list_scenarios {
        for name in scenario::bundled_names() {
            println!("{name}");
        }
        return ExitCode::SUCCESS;
    }
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("sim_node: cannot start the async runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    match runtime.block_on(run(args, cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // The logger (stderr, ROS console format) is installed first thing in `run`.
            log::error!("{e}");
            ExitCode::FAILURE
        }
    }
}

async fn run(args: RosArgs, cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    runtime::logging::init_logging(args.log_level);
    let mut signals = runtime::ShutdownSignal::install()?;
    let identity = args.node_identity("sim_node", "/")?;
    let mut params = runtime::load_params(
        &SimNodeParams::default(),
        &args,
        &identity.fully_qualified_name(),
    )?;
    let cli_origin = || ParamOrigin::Other("the command-line options".into());
    if let Some(s) = &cli.scenario {
        params.set("scenario", s.clone().into(), cli_origin())?;
    }
    if let Some(s) = cli.seed {
        let seed = i64::try_from(s).map_err(|_| format!("--seed {s} is too large"))?;
        params.set("seed", seed.into(), cli_origin())?;
    }
    if let Some(s) = cli.speed {
        params.set("speed", s.into(), cli_origin())?;
    }
    if cli.exit_when_done {
        params.set("exit_when_done", true.into(), cli_origin())?;
    }
    if cli.no_evaluate {
        params.set("evaluate", false.into(), cli_origin())?;
    }
    let clock = RosClock::from_params(&mut params)?;
    if clock.uses_sim_time() {
        log::info!("use_sim_time is true: the simulator is the /clock source; stamps are simulated time either way");
    }
    let config: SimNodeParams = params.deserialize()?;
    config.validate()?;
    let scenario = scenario::load(&config.scenario)?;
    let seed = config.effective_seed(scenario.seed);

    let settings = ContextSettings::from_env()?;
    // One participant per node, as separate processes would have.
    let sim_context = runtime::make_context(&settings)?;
    let (done_tx, done_rx) = watch::channel(false);
    let (stop_tx, stop_rx) = watch::channel(false);
    let wait_true = |mut rx: watch::Receiver<bool>| async move {
        let _ = rx.wait_for(|v| *v).await;
    };

    let mut evaluators = Vec::new();
    if config.evaluate {
        for ns in &config.evaluator.namespaces {
            let namespace = match (identity.namespace.as_str(), ns.trim_matches('/')) {
                (base, "") => base.to_owned(),
                ("/", rel) => format!("/{rel}"),
                (base, rel) => format!("{base}/{rel}"),
            };
            let eval_id = runtime::NodeIdentity::new("evaluator", &namespace)?;
            let context = runtime::make_context(&settings)?;
            let mut setup = EvaluatorSetup::new(
                eval_id,
                scenario.clone(),
                seed,
                if ns.is_empty() { "slam" } else { ns },
            );
            setup.args = args.clone();
            setup.log_level = args.log_level;
            setup.log_summary = false; // printed below, on stdout
            setup.drain_timeout = Duration::from_secs_f64(config.flow_control.timeout_s.max(1.0));
            setup.associations = config.evaluator.associations;
            let done = wait_true(done_rx.clone());
            let stop = wait_true(stop_rx.clone());
            evaluators.push(tokio::spawn(async move {
                let r = run_evaluator_node(&context, setup, done, stop).await;
                drop(context);
                // The final line as soon as the evaluation is complete (the node itself
                // keeps running until SIGINT unless exit_when_done).
                if let Ok(outcome) = &r {
                    println!("{}", summary_line(outcome));
                }
                r
            }));
        }
    }

    let mut setup = SimNodeSetup::new(identity, config.clone(), scenario);
    setup.args = args.clone();
    setup.log_level = args.log_level;
    setup.wait_for_flow_publishers = config.flow_control.wait_for_publishers;
    setup.options = params.declare_on(ros2_client::NodeOptions::new().enable_rosout(true));
    // Tell the evaluators when the run is over, through a progress watch.
    let (progress_tx, mut progress_rx) = watch::channel(Default::default());
    setup.progress = Some(progress_tx);
    let done_task = tokio::spawn(async move {
        let _ = progress_rx
            .wait_for(|p: &sim_node::node::SimProgress| p.done)
            .await;
        let _ = done_tx.send(true);
    });
    let stop = async {
        let reason = signals.wait().await;
        log::info!("{reason:?}: shutting down");
        let _ = stop_tx.send(true);
    };
    let result = run_sim_node(&sim_context, setup, stop).await;
    done_task.abort();
    for e in evaluators {
        match e.await {
            Ok(Ok(_)) => {}
            Ok(Err(err)) => log::error!("evaluator: {err}"),
            Err(err) => log::error!("evaluator task: {err}"),
        }
    }
    drop(sim_context);
    let summary = result?;
    log::info!(
        "sim_node: {} steps, {} scans, {} detections{}",
        summary.steps,
        summary.scans,
        summary.detections,
        if summary.interrupted {
            " (interrupted)"
        } else {
            ""
        }
    );
    Ok(())
}
