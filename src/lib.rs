//! `ekf_slam`: scenario loading, the offline runner, its Monte Carlo and reports, plots
//! and the benchmark command behind the `ekf-slam` binary.
//!
//! * [`scenario`] — scenario YAML (`simulation` + `filter` sections) with key-path errors;
//! * [`adapter`] — the one conversion of simulator outputs to filter inputs (shared with
//!   the ROS nodes) and of filter outputs to evaluator inputs;
//! * [`runner`] — one simulated run fed to EKF-SLAM and the odometry-only baseline (and
//!   the reports' runs: scored association runs, bearing-only runs);
//! * [`monte_carlo`] — runs over seeds `seed, seed + 1, …` on one worker pool, average
//!   NEES and its band, the reports' aggregates;
//! * [`report`] — the `--json` object, the comparison table, per-step CSV;
//! * [`output`] — writing files, the output and report errors, the files of `ekf-slam run`;
//! * [`plot`] — SVG figures (map with 95 % ellipses, errors with ±3σ, NEES with band);
//! * [`reports`] — the generators of `docs/experiments.md`, `docs/bearing_only.md` and
//!   `docs/association.md`;
//! * [`bench`](mod@bench) — timings of prediction, scan update and the reference pass.
//! * [`bag_dds`] — recording topics into rosbag2 bags and playing them, over DDS;
//! * [`dataset_run`] — a recorded run (UTIAS MR.CLAM) fed to EKF-SLAM and the baseline,
//!   scored against the landmark survey after alignment;
//! * [`calibrate`] — noise calibration on a dataset by maximum likelihood of the
//!   innovations;
//! * [`fuzz`] — `ekf-slam fuzz`: seeded hostile and mutated messages through the slam
//!   node's decoders, checks, stamp ordering and filter, no DDS;
//! * [`demo`] — `ekf-slam demo`: the ROS 2 nodes in one process over DDS;
//! * [`web`] — `ekf-slam view` and `demo --web`: the lab page live in a browser, fed over
//!   DDS;
//! * [`stress`] — `ekf-slam stress`: seeded random cases judged for panics, NaN, a
//!   covariance that is not PSD, and divergence.
//!
//! ```no_run
//! use ekf_slam::{monte_carlo, report::RunReport, scenario::Scenario};
//! let s = Scenario::load_arg("lab_yard").unwrap();
//! let mc = monte_carlo::run(&s, s.seed, 50, 2, &|| {}).unwrap();
//! println!("{}", RunReport::from_monte_carlo(&mc).to_json());
//! ```
#![warn(missing_docs)]

pub mod adapter;
pub mod bag_dds;
pub mod bench;
pub mod calibrate;
pub mod dataset_run;
pub mod demo;
pub mod fuzz;
pub mod monte_carlo;
pub mod output;
pub mod plot;
pub mod report;
pub mod reports;
pub mod runner;
pub mod scenario;
pub mod stress;
pub mod web;
