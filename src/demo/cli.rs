//! The `ekf-slam demo` command line: checks the arguments, runs the demo (or its view's
//! loop, [`super::web`]), prints the progress and the report and writes the run's files.

use std::io::{IsTerminal, Write as _};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use ros_runtime::{self as runtime, LogLevel};
use sim_node::node::eval::EvalProgress;

use super::{
    dataset, demo_domain, fleet, run_demo, web, DemoArgs, DemoConfig, DemoOutcome, DemoProgress,
};

/// One progress line.
pub fn progress_line(p: &DemoProgress) -> String {
    let est = |e: &EvalProgress| match e.last_row {
        Some(r) => format!(
            "{:.3} m {:+.2}° {}/{}",
            r.position_error_m, r.heading_error_deg, r.landmarks_initialized, r.landmarks_total
        ),
        None => "–".to_owned(),
    };
    format!(
        "t = {:6.2} s  step {:>4}/{:<4}  detections {:>5} | EKF-SLAM {} | odometry only {}",
        p.sim.time_s,
        p.sim.step,
        p.sim.total_steps,
        p.sim.detections,
        est(&p.slam),
        est(&p.baseline)
    )
}

/// `ekf-slam demo [SCENARIO] [--json] [--speed X] ...` (blocking: builds its own runtime).
pub fn main(args: DemoArgs) -> anyhow::Result<()> {
    use anyhow::Context as _;
    runtime::logging::init_logging(Some(if args.verbose {
        LogLevel::Info
    } else {
        LogLevel::Warn
    }));
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        anyhow::bail!(
            "--speed must be ≥ 0 (0 = as fast as possible), got {}",
            args.speed
        );
    }
    let domain = demo_domain(args.domain)?;
    if args.web
        && (!args.more.is_empty() || dataset::dataset_scenario_path(&args.scenario)?.is_some())
    {
        anyhow::bail!(
            "--web views a simulated scenario (it drives the simulator's pause/step gate); \
             for a dataset replay run `ekf-slam view` next to the demo"
        );
    }
    if !args.more.is_empty() {
        let mut paths = Vec::new();
        for a in std::iter::once(&args.scenario).chain(&args.more) {
            paths.push(dataset::dataset_scenario_path(a)?.ok_or_else(|| {
                anyhow::anyhow!("{a}: not a dataset scenario (several robots replay recorded runs)")
            })?);
        }
        return fleet::main(&paths, &args, domain);
    }
    if let Some(path) = dataset::dataset_scenario_path(&args.scenario)? {
        return dataset::main(&path, &args, domain);
    }
    let mut cfg = DemoConfig::new(&args.scenario, domain)?;
    if let Some(seed) = args.seed {
        cfg.seed = seed;
    }
    cfg.speed = args.speed;
    cfg.record = args.record.clone();
    cfg.rosout = true;
    cfg.log_level = if args.verbose {
        LogLevel::Info
    } else {
        LogLevel::Warn
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    if !args.quiet {
        eprintln!(
            "ekf-slam demo: {} (seed {}) over DDS, domain {domain} (loopback only), speed {}: \
             /sim_node, /slam_node, /baseline/slam_node, /evaluator, /baseline/evaluator",
            cfg.scenario.name,
            cfg.seed,
            if cfg.speed == 0.0 {
                "as fast as possible".to_owned()
            } else {
                format!("×{}", cfg.speed)
            }
        );
    }
    if args.web {
        return web::main(cfg, &args, &runtime);
    }
    let on_progress = progress_printer(args.quiet);
    let outcome = runtime.block_on(async {
        let signals = crate::web::signal_counter()?;
        let stop = crate::web::signal_after(signals, 0);
        anyhow::Ok(run_demo(&cfg, on_progress, stop).await?)
    });
    end_progress(args.quiet);
    finish(&args, &cfg, &outcome?)
}

/// The output directory of a run: `--out`, else out/demo/SCENARIO.
pub(super) fn out_dir(args: &DemoArgs, cfg: &DemoConfig) -> PathBuf {
    args.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/demo").join(&cfg.scenario.name))
}

/// Progress lines on stderr: one line rewritten in place on a terminal, else about ten
/// lines per run.
pub(super) fn progress_printer(quiet: bool) -> impl Fn(&DemoProgress) {
    let tty = std::io::stderr().is_terminal();
    let last_printed = std::sync::Mutex::new((u64::MAX, Instant::now()));
    move |p: &DemoProgress| {
        if quiet || p.sim.total_steps == 0 {
            return;
        }
        let mut last = last_printed.lock().expect("lock");
        let step = p.slam.finalized.min(p.baseline.finalized);
        if tty {
            if last.1.elapsed() >= Duration::from_millis(200) || step == p.sim.total_steps {
                eprint!("\r{}", progress_line(p));
                let _ = std::io::stderr().flush();
                last.1 = Instant::now();
            }
        } else {
            let every = (p.sim.total_steps / 10).max(1);
            if step / every != last.0 / every || last.0 == u64::MAX {
                if step > 0 && (last.0 == u64::MAX || step / every != last.0 / every) {
                    eprintln!("{}", progress_line(p));
                }
                last.0 = step;
            }
        }
    }
}

/// Ends the progress line a terminal shows.
pub(super) fn end_progress(quiet: bool) {
    if std::io::stderr().is_terminal() && !quiet {
        eprintln!();
    }
}

/// Writes a finished run's files and prints its report.
pub(super) fn finish(
    args: &DemoArgs,
    cfg: &DemoConfig,
    outcome: &DemoOutcome,
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let out = out_dir(args, cfg);
    let files = crate::output::write_run_files(&out, &outcome.monte_carlo)
        .with_context(|| format!("writing the output files to {}", out.display()))?;
    if args.json {
        println!("{}", outcome.report.to_json());
    } else {
        print!(
            "{}",
            crate::report::text_table(std::slice::from_ref(&outcome.report))
        );
        println!(
            "over DDS: {} steps, {} scans, {} detections in {:.2} s; wrote {} files to {}",
            outcome.sim.steps,
            outcome.sim.scans,
            outcome.sim.detections,
            outcome.wall_time_s,
            files.len(),
            out.display()
        );
        if let Some(bag) = &outcome.bag {
            println!(
                "recorded {} messages on {} topics into {}",
                bag.metadata.message_count,
                bag.metadata.topics.len(),
                bag.dir.display()
            );
        }
    }
    let _ = std::io::stdout().flush();
    if !outcome.exact() {
        eprintln!(
            "warning: not every estimate arrived exactly (evaluators: {:?} / {:?}; slam nodes \
             dropped {} / {} inputs): the numbers may differ from `ekf-slam run`",
            outcome.evaluations[0].anomalies,
            outcome.evaluations[1].anomalies,
            outcome.slam_nodes[0].counters.dropped_total(),
            outcome.slam_nodes[1].counters.dropped_total()
        );
    }
    Ok(())
}
