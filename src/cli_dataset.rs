//! `ekf-slam run DATASET_SCENARIO` and `ekf-slam calibrate DATASET_SCENARIO`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use ekf_slam::calibrate::{self, CalibrationOptions};
use ekf_slam::dataset_run::report::DatasetReport;
use ekf_slam::dataset_run::{self, DatasetInput, DatasetScenario};
use ekf_slam::output::{create_dir, OutputDir};
use ekf_slam::plot::dataset_map::dataset_map_svg;

use crate::cli::RunArgs;

/// Runs a dataset scenario: table (or JSON) on stdout, `report.json` and `map.svg` in the
/// output directory.
pub fn run(path: &Path, args: RunArgs) -> Result<()> {
    anyhow::ensure!(
        args.runs == 1 && args.seed.is_none(),
        "--runs and --seed do not apply to a recorded run"
    );
    let scenario = DatasetScenario::load(path)?;
    let run = dataset_run::run(&scenario)
        .with_context(|| format!("running dataset scenario `{}`", scenario.name))?;
    let report = DatasetReport::new(&run);
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    create_dir(&out)?;
    let mut files = OutputDir::new(&out);
    files.write("report.json", &(report.to_json() + "\n"))?;
    let title = format!("{}: aligned map", scenario.name);
    files.write("map.svg", &dataset_map_svg(&run, &title)?)?;
    let written = files.into_written();
    if args.json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.text_table());
        println!("wrote {} files to {}", written.len(), out.display());
    }
    Ok(())
}

/// `ekf-slam calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Dataset scenario file (its filter section gives the starting values).
    pub scenario: PathBuf,
    /// Calibration window, s [default: the scenario's `calibration_end_s`, else 600].
    #[arg(long)]
    pub window_s: Option<f64>,
    /// Innovation gate probability during the fit (each rejection costs ½ χ²₂(p))
    /// [default: the scenario's `innovation_gate_probability`, else 0.999].
    #[arg(long)]
    pub gate: Option<f64>,
    /// Filter passes at most (Nelder–Mead over five parameters converges in 130–210 on
    /// the MR.CLAM robots).
    #[arg(long, default_value_t = 400)]
    pub max_evals: usize,
    /// Write the calibrated scenario (the input with the fitted filter noise) here.
    #[arg(long)]
    pub write: Option<PathBuf>,
}

/// Fits the noise, prints the filter keys and the held-out consistency.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let scenario = DatasetScenario::load(&args.scenario)?;
    let input = DatasetInput::load(&scenario.dataset)?;
    let window_s = args
        .window_s
        .or(scenario.dataset.calibration_end_s)
        .unwrap_or(600.0);
    // The fit gates as the scenario's filter does, so the fitted noise is the one that
    // filter needs.
    let gate = args
        .gate
        .or(scenario.filter.innovation_gate_probability)
        .unwrap_or(0.999);
    let started = std::time::Instant::now();
    let cal = calibrate::calibrate(
        &input,
        &scenario.filter,
        &CalibrationOptions {
            window_s,
            gate_probability: gate,
            max_evals: args.max_evals,
        },
    )?;
    println!(
        "{}: calibrated on (0, {window_s}] s in {} filter passes ({:.1} s); cost {:.1} -> {:.1}",
        scenario.name,
        cal.evals,
        started.elapsed().as_secs_f64(),
        cal.cost_start,
        cal.cost_fitted
    );
    let yaml = calibrate::filter_yaml(&cal.fitted, gate);
    println!("filter:\n{yaml}");
    let mut calibrated = scenario.clone();
    calibrated.filter = cal.fitted.apply(&scenario.filter);
    calibrated.filter.innovation_gate_probability = Some(gate);
    calibrated.dataset.calibration_end_s = Some(window_s);
    let run = dataset_run::run_on(&calibrated, input)?;
    let report = DatasetReport::new(&run);
    let slam = &report.methods[0];
    println!(
        "whole run with the fitted noise: map RMS {} m; NIS/dof {} (in band {}); held out (t > {window_s} s): NIS/dof {} (in band {})",
        ekf_slam::report::fmt_opt(slam.map_rms_m, 3),
        ekf_slam::report::fmt_opt(slam.nis_mean, 2),
        ekf_slam::report::fmt_opt(slam.nis_in_band_fraction, 3),
        ekf_slam::report::fmt_opt(slam.nis_held_out_mean, 2),
        ekf_slam::report::fmt_opt(slam.nis_held_out_in_band_fraction, 3),
    );
    if let Some(path) = args.write {
        let text = serde_yaml_ng::to_string(&calibrated)?;
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// `ekf-slam export-bag`.
#[derive(Debug, Args)]
pub struct ExportBagArgs {
    /// Dataset scenario (a file, or a name in config/datasets/).
    pub scenario: String,
    /// The bag directory to create (must not exist, or be empty).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Writes the scenario's log as the replay node publishes it and prints what is in the bag.
pub fn export_bag(args: ExportBagArgs) -> Result<()> {
    let path = ekf_slam::demo::dataset::dataset_scenario_path(&args.scenario)?
        .with_context(|| format!("`{}` is not a dataset scenario", args.scenario))?;
    let summary = ekf_slam::demo::export::export_bag_file(&path, &args.out)
        .with_context(|| format!("exporting {} to {}", path.display(), args.out.display()))?;
    let m = &summary.metadata;
    println!(
        "wrote {} ({} messages)",
        summary.dir.display(),
        m.message_count
    );
    for t in &m.topics {
        println!("  {} ({}): {}", t.name, t.type_name, t.message_count);
    }
    Ok(())
}
