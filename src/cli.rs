//! Arguments and implementations of the `ekf-slam` subcommands (binary only: errors
//! are `anyhow` with context; the library underneath uses typed errors).

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use ekf_slam::monte_carlo::{self, MonteCarlo};
use ekf_slam::output;
use ekf_slam::report::{self, RunReport};
use ekf_slam::runner::Method;
use ekf_slam::scenario::Scenario;

/// `ekf-slam run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file, or a bare name looked up in config/scenarios/ (e.g. `lab_yard`).
    /// With `--bag`: the scenario the bag was recorded from (its filter and truth); without
    /// one, the slam node's defaults run on the bag and the final estimate is printed.
    #[arg(required_unless_present = "bag")]
    pub scenario: Option<String>,
    /// Seed of the (first) run; default: the scenario's `seed`. Monte Carlo run i uses
    /// seed + i.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of Monte Carlo runs.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: u64,
    /// Output directory for CSV, SVG and JSON files [default: out/<scenario>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print only the JSON report object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Worker threads for the Monte Carlo [default: available cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Recorded odometry and detections (rosbag2 directory or `.mcap`) instead of the
    /// simulator.
    #[command(flatten)]
    pub bag: crate::bag_cmd::BagInputArgs,
    /// Write the run's estimator inputs (odometry, detections) and truth to this text file
    /// (format in `ekf_slam::runner::inputs`), for running another SLAM implementation on
    /// the same data. Simulated scenarios, one run.
    #[arg(long, value_name = "FILE", conflicts_with = "bag")]
    pub inputs: Option<PathBuf>,
    /// Write EKF-SLAM's final pose and map to this text file (format in
    /// `ekf_slam::runner::inputs`). Simulated scenarios, one run.
    #[arg(long, value_name = "FILE", conflicts_with = "bag")]
    pub estimate: Option<PathBuf>,
    /// Print EKF-SLAM's filter time (predictions and updates only) as one JSON object on
    /// stderr. Simulated scenarios, one run.
    #[arg(long, conflicts_with = "bag")]
    pub filter_time: bool,
}

/// `ekf-slam experiments`.
#[derive(Debug, Args)]
pub struct ExperimentsArgs {
    /// Directory of the report (`experiments.md`) and its figures (`figures/`).
    #[arg(long, default_value = "out/experiments")]
    pub out: PathBuf,
    /// Monte Carlo runs per configuration.
    #[arg(long, default_value_t = ekf_slam::reports::experiments::DEFAULT_RUNS, value_parser = clap::value_parser!(u64).range(2..))]
    pub runs: u64,
    /// Worker threads [default: available cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// `ekf-slam bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Map sizes (landmarks), comma separated.
    #[arg(long, value_delimiter = ',', default_value = "100,500,1000,2000")]
    pub landmarks: Vec<usize>,
    /// Map sizes (landmarks) of the scan-size axis, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "200,1000,2000")]
    pub scan_maps: Vec<usize>,
    /// Landmarks in view on the scan-size axis, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "10,50,150,400")]
    pub in_view: Vec<usize>,
    /// Leave out the scan-size axis.
    #[arg(long)]
    pub no_scan_sizes: bool,
    /// Print the results as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// A progress bar on stderr, drawn only when stderr is a terminal.
pub fn progress_bar(len: u64, message: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs ({elapsed})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(message.to_string());
    bar
}

fn threads(requested: Option<usize>, runs: usize) -> usize {
    requested
        .unwrap_or_else(|| monte_carlo::default_threads(runs))
        .max(1)
}

/// `ekf-slam run SCENARIO [--seed N] [--runs N] [--out DIR] [--json]`.
pub fn run(args: RunArgs) -> Result<()> {
    if args.bag.bag.is_some() || args.bag.trace.is_some() {
        return crate::bag_cmd::run(args);
    }
    let scenario_arg = args.scenario.as_deref().context("a scenario is needed")?;
    if let Some(path) = dataset_scenario_path(scenario_arg)? {
        return crate::cli_dataset::run(&path, args);
    }
    let scenario = Scenario::load_arg(scenario_arg)?;
    if args.inputs.is_some() || args.estimate.is_some() || args.filter_time {
        return run_instrumented(&scenario, args);
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    let runs = args.runs as usize;
    let bar = (runs > 1).then(|| progress_bar(runs as u64, &scenario.name));
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let mc = monte_carlo::run(&scenario, seed, runs, threads(args.threads, runs), &tick)
        .with_context(|| format!("running scenario `{}`", scenario.name))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    print_run(&mc, &out, args.json)
}

/// Writes a run's inputs file as the simulator goes; keeps the first write error.
struct InputsFile<'a> {
    scenario: &'a Scenario,
    writer: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl InputsFile<'_> {
    fn keep(&mut self, result: std::io::Result<()>) {
        if let Err(e) = result {
            self.error.get_or_insert(e);
        }
    }
}

impl ekf_slam::runner::InputSink for InputsFile<'_> {
    fn start(&mut self, initial_pose: [f64; 3], truth: &[sim_node::TrueLandmark]) {
        let r = ekf_slam::runner::inputs::write_header(
            &mut self.writer,
            self.scenario,
            initial_pose,
            truth,
        );
        self.keep(r);
    }
    fn step(&mut self, k: usize, step: &sim_node::SimStep) {
        let r = ekf_slam::runner::inputs::write_step(&mut self.writer, k, step);
        self.keep(r);
    }
}

/// `ekf-slam run SCENARIO [--inputs FILE] [--estimate FILE] [--filter-time]`: one
/// simulated run, its inputs and final estimate written and/or its filter timed, then
/// the usual files and table.
fn run_instrumented(scenario: &Scenario, args: RunArgs) -> Result<()> {
    use std::io::Write;
    anyhow::ensure!(
        args.runs == 1,
        "--inputs, --estimate and --filter-time are about one run: --runs does not apply"
    );
    let seed = args.seed.unwrap_or(scenario.seed);
    let mut file = match &args.inputs {
        Some(path) => Some(InputsFile {
            scenario,
            writer: std::io::BufWriter::new(
                std::fs::File::create(path)
                    .with_context(|| format!("creating {}", path.display()))?,
            ),
            error: None,
        }),
        None => None,
    };
    let sink = file
        .as_mut()
        .map(|f| f as &mut dyn ekf_slam::runner::InputSink);
    let (run, filter_time) = ekf_slam::runner::run_timed(scenario, seed, sink)
        .with_context(|| format!("running scenario `{}`", scenario.name))?;
    if let Some(mut f) = file {
        if let Some(e) = f.error {
            return Err(e).context("writing the inputs file");
        }
        f.writer.flush().context("writing the inputs file")?;
    }
    if let Some(path) = &args.estimate {
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?,
        );
        ekf_slam::runner::inputs::write_estimate(&mut w, run.method(Method::EkfSlam))
            .and_then(|()| w.flush())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if args.filter_time {
        let steps = run.method(Method::EkfSlam).steps.len();
        let s = filter_time.as_secs_f64();
        eprintln!(
            "{}",
            serde_json::json!({
                "filter_time_s": s,
                "steps": steps,
                "filter_us_per_step": 1e6 * s / steps.max(1) as f64,
            })
        );
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    print_run(&monte_carlo::of_single_run(run), &out, args.json)
}

/// Writes the files of a run and prints its table (or its `--json` object).
pub fn print_run(mc: &MonteCarlo, out: &std::path::Path, json: bool) -> Result<()> {
    let files = output::write_run_files(out, mc)
        .with_context(|| format!("writing the output files to {}", out.display()))?;
    let report = RunReport::from_monte_carlo(mc);
    if json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report::text_table(std::slice::from_ref(&report)));
        print_consistency(mc);
        println!("wrote {} files to {}", files.len(), out.display());
    }
    Ok(())
}

/// The path of a dataset scenario (a YAML file with a top-level `dataset` key), if the
/// argument names one.
fn dataset_scenario_path(arg: &str) -> Result<Option<PathBuf>> {
    let Some(path) = ekf_slam::dataset_run::scenario::resolve(arg) else {
        return Ok(None);
    };
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Ok(ekf_slam::dataset_run::scenario::is_dataset_scenario(&text).then_some(path))
}

fn print_consistency(mc: &MonteCarlo) {
    let (lo, hi) = mc.nees_band;
    println!(
        "\n{} ({}): average pose NEES per step vs 95 % band [{lo:.3}, {hi:.3}]",
        mc.scenario,
        output::runs_label(mc)
    );
    for m in Method::ALL {
        let s = mc.method(m);
        println!(
            "  {:<14} mean {:>8}  in band {:>6} of {} steps  wrong associations {:.1}  \
             nonlinear_geometry rejections {:.1}",
            m.label(),
            report::fmt_opt(s.nees_mean, 3),
            s.nees_in_band_fraction
                .map_or_else(|| "–".to_string(), |f| format!("{:.1} %", 100.0 * f)),
            s.nees_steps,
            s.mean(|f| f.wrong_associations as f64),
            s.mean(|f| f.nonlinear_geometry_rejections as f64),
        );
    }
}

/// Progress of the experiments: one bar over all configurations × runs.
struct ExperimentsBar(ProgressBar);

impl ekf_slam::reports::experiments::Progress for ExperimentsBar {
    fn start(&self, label: &str) {
        self.0.set_message(label.to_string());
    }
    fn run_done(&self) {
        self.0.inc(1);
    }
}

/// `git describe --always --dirty` of the current directory, or `unknown`.
fn revision() -> String {
    std::process::Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=12"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// `ekf-slam experiments [--out DIR] [--runs N]`.
pub fn experiments(args: ExperimentsArgs) -> Result<()> {
    let runs = args.runs as usize;
    let command = std::iter::once("ekf-slam".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let settings = ekf_slam::reports::experiments::Settings {
        runs,
        threads: threads(args.threads, runs),
        command,
        revision: revision(),
    };
    let total = (ekf_slam::reports::experiments::configuration_count() * runs) as u64;
    let bar = ExperimentsBar(progress_bar(total, "experiments"));
    bar.0.set_style(
        ProgressStyle::with_template("{msg:40} [{bar:30}] {pos}/{len} runs ({elapsed})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let path = ekf_slam::reports::experiments::run(&settings, &args.out, &bar)
        .with_context(|| format!("running the experiments into {}", args.out.display()))?;
    bar.0.finish_and_clear();
    println!(
        "wrote {} ({} runs per configuration, {:.1} s)",
        path.display(),
        runs,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `ekf-slam bench [--landmarks 100,500,1000,2000] [--scan-maps 200,1000,2000]
/// [--in-view 10,50,150,400] [--no-scan-sizes] [--json]`.
pub fn bench(args: BenchArgs) -> Result<()> {
    anyhow::ensure!(
        !args.landmarks.is_empty() && args.landmarks.iter().all(|&n| n > 0),
        "--landmarks needs one or more positive map sizes"
    );
    anyhow::ensure!(
        args.scan_maps.iter().chain(&args.in_view).all(|&n| n > 0),
        "--scan-maps and --in-view need positive sizes"
    );
    let plan = ekf_slam::bench::BenchPlan {
        sizes: args.landmarks,
        scan_maps: if args.no_scan_sizes {
            Vec::new()
        } else {
            args.scan_maps
        },
        in_view: args.in_view,
    };
    let show = !args.json && std::io::stderr().is_terminal();
    let report = ekf_slam::bench::run(&plan, &|p| {
        if show {
            match p {
                ekf_slam::bench::Progress::MapSize(r) => {
                    eprintln!("measured {} landmarks", r.landmarks)
                }
                ekf_slam::bench::Progress::ScanSize(r) => {
                    eprintln!("measured {} in view of {}", r.in_view, r.landmarks)
                }
            }
        }
    });
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", ekf_slam::bench::text_table(&report));
    }
    Ok(())
}
