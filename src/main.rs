//! `ekf-slam`: offline EKF-SLAM runner, experiments and benchmarks.
//!
//! Thin dispatch: each subcommand's arguments and implementation live in `cli`.

mod bag_cmd;
mod cli;
mod cli_dataset;
mod fuzz_cmd;
mod stress_cmd;

use clap::{Parser, Subcommand};

/// EKF-SLAM for ROS 2: offline runner, the course's experiments, benchmarks.
#[derive(Debug, Parser)]
#[command(name = "ekf-slam", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run EKF-SLAM and the odometry-only baseline on a scenario (simulated, or a
    /// recorded dataset when the file has a `dataset:` section).
    Run(cli::RunArgs),
    /// Fit the filter noise to a recorded dataset (maximum likelihood of the innovations
    /// on a calibration window) and print the filter keys.
    Calibrate(cli_dataset::CalibrateArgs),
    /// Run the consistency, environment, association and filter-noise experiments and
    /// write the markdown report.
    Experiments(cli::ExperimentsArgs),
    /// Time one prediction, one scan update and the reference pass against map size.
    Bench(cli::BenchArgs),
    /// Bearing-only SLAM: three undelayed initializations over Monte Carlo;
    /// writes docs/bearing_only.md and its figures.
    BearingOnly(ekf_slam::reports::bearing_only::BearingOnlyArgs),
    /// Run the simulator, EKF-SLAM and the baseline as ROS 2 nodes over DDS (loopback).
    Demo(ekf_slam::demo::DemoArgs),
    /// Serve the lab page on 127.0.0.1, live from a running slam_node (and sim_node,
    /// whose pause/step gate the page then drives) over DDS.
    View(ekf_slam::web::ViewArgs),
    /// Publish a rosbag2 bag's topics over DDS (loopback), like `ros2 bag play`.
    Play(bag_cmd::PlayArgs),
    /// Write a dataset scenario's robot log as a rosbag2 bag (MCAP): the messages the
    /// dataset replay node publishes (`/clock`, `/odom`, `/landmark_detections`, `/tf`).
    ExportBag(cli_dataset::ExportBagArgs),
    /// Robust association: nearest neighbour against JCBB, the M_DIST_TH sweep
    /// and the wrong-ID gate; writes docs/association.md and its figures.
    Association(ekf_slam::reports::association::AssociationArgs),
    /// Randomized stress suite: seeded random worlds, paths, noise and sensors, judged
    /// for panics, NaN, a covariance that is not PSD, and divergence.
    Stress(stress_cmd::StressArgs),
    /// Fuzz the slam node's inputs without DDS: hostile messages and mutated CDR bytes
    /// through its decoders, checks, stamp ordering and filter; counts rejections by
    /// reason, panics and NaN.
    Fuzz(fuzz_cmd::FuzzArgs),
    /// EKF variants (plain, iterated, first-estimates, invariant) on every scenario and
    /// the stress suite, and the unknown-ID defaults; writes docs/estimators.md.
    Estimators(ekf_slam::reports::estimators::EstimatorsArgs),
    /// The stress suite at size on the shipped defaults: failure rates per category,
    /// failure classes and the worst cases; writes docs/robustness.md and its figures.
    Robustness(ekf_slam::reports::robustness::RobustnessArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Run(args) => cli::run(args),
        Command::Calibrate(args) => cli_dataset::calibrate(args),
        Command::Experiments(args) => cli::experiments(args),
        Command::Bench(args) => cli::bench(args),
        Command::Demo(args) => ekf_slam::demo::main(args),
        Command::View(args) => ekf_slam::web::main(args),
        Command::Play(args) => bag_cmd::play(args),
        Command::ExportBag(args) => cli_dataset::export_bag(args),
        Command::Stress(args) => stress_cmd::stress(args),
        Command::Fuzz(args) => fuzz_cmd::fuzz(args),
        Command::Association(args) => {
            for p in ekf_slam::reports::association::generate(&args)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Estimators(args) => {
            for p in ekf_slam::reports::estimators::generate(&args)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Robustness(args) => {
            let bar = cli::progress_bar(args.cases, "robustness");
            let written = ekf_slam::reports::robustness::generate(&args, &|| bar.inc(1))?;
            bar.finish_and_clear();
            for p in written {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::BearingOnly(args) => {
            for p in ekf_slam::reports::bearing_only::generate(&args)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}
