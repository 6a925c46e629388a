//! `ekf-slam bench`: the filter's cost against map size, on the same synthetic workload
//! as the criterion benches ([`slam_node::workload`]).
//!
//! For each map size n (landmarks):
//! * `predict_us` — one prediction ([`workload::odometry_step`]) on
//!   [`workload::filter_with_map`]`(n)`;
//! * `update_us` — one scan update with [`workload::reobservation_scan`]`(n, 10)` (10
//!   re-observations spread over the map) on another such filter;
//! * `reference_pass_us` — the memory-bandwidth reference: one rank-1 pass `P += a·bᵀ`
//!   over a matrix the size of P (`3 + 2n` square, [`workload::reference_pass`]).
//!
//! The scan-size axis ([`measure_scan_size`]), for each map size and number of landmarks
//! in view k (2k measurement rows m): one scan update re-observing k landmarks on each
//! linear-algebra kernel ([`Kernel::Reference`], [`Kernel::Fast`] on every core), its
//! FLOP count ([`correction_flops`]), and the roofline reference: the dense product
//! `C += A B` with `A` n × m, `B` m × n, `C` n × n, by the fastest kernel available
//! ([`reference_gemm`]), 2·n²·m flops.
//!
//! Each figure is the **median** over [`SAMPLES`] samples ([`SCAN_SIZE_SAMPLES`] on the
//! scan-size axis, whose largest updates take seconds); a sample times a batch of calls
//! long enough (≥ [`MIN_SAMPLE`]) for the clock, divided by the batch size. Warm-up calls
//! run first. The machine (CPU model from `/proc/cpuinfo`, cores) is recorded with the
//! results.

use std::hint::black_box;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use slam_node::dense::{reference_gemm, DenseKernel, Kernel};
use slam_node::filter::correction_flops;
use slam_node::workload;

/// Samples per figure.
pub const SAMPLES: usize = 21;
/// Samples per figure on the scan-size axis.
pub const SCAN_SIZE_SAMPLES: usize = 7;
/// Shortest duration of one sample.
pub const MIN_SAMPLE: Duration = Duration::from_millis(2);

/// The figures for one map size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchResult {
    /// Number of landmarks in the map.
    pub landmarks: usize,
    /// Median time of one prediction, µs.
    pub predict_us: f64,
    /// Median time of one scan update of 10 observations, µs.
    pub update_us: f64,
    /// Median time of one rank-1 pass over a matrix the size of P, µs.
    pub reference_pass_us: f64,
}

/// One shape of the scan-size axis: a map, the landmarks re-observed in one scan, and the
/// update's cost on each kernel beside the roofline GEMM of the same shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanSizeResult {
    /// Number of landmarks in the map.
    pub landmarks: usize,
    /// Landmarks re-observed by the scan.
    pub in_view: usize,
    /// State dimension n = 3 + 2·landmarks.
    pub state_dim: usize,
    /// Measurement rows m the update fused.
    pub rows: usize,
    /// Floating-point operations of the correction ([`correction_flops`]).
    pub flops: f64,
    /// Median time of one scan update on the reference kernel, µs.
    pub reference_us: f64,
    /// Median time of one scan update on the fast kernel (every core), µs.
    pub fast_us: f64,
    /// Median time of one scan update on the fast kernel on the calling thread only, µs.
    pub fast_one_thread_us: f64,
    /// Median time of the roofline GEMM (n × m)·(m × n), µs.
    pub gemm_us: f64,
}

impl ScanSizeResult {
    /// FLOP rate of `us` microseconds for this update, GFLOP/s.
    pub fn gflops(&self, us: f64) -> f64 {
        self.flops / us * 1e-3
    }

    /// The roofline GEMM's rate, GFLOP/s.
    pub fn gemm_gflops(&self) -> f64 {
        2.0 * (self.state_dim * self.state_dim * self.rows) as f64 / self.gemm_us * 1e-3
    }
}

/// The machine the figures were taken on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Machine {
    /// CPU model (`model name` of `/proc/cpuinfo`), or `unknown`.
    pub cpu: String,
    /// Logical cores available to this process.
    pub cores: usize,
}

/// The JSON object of `ekf-slam bench --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchReport {
    /// One entry per map size, in the order asked for.
    pub results: Vec<BenchResult>,
    /// The scan-size axis: one entry per (map size, landmarks in view) with
    /// `in_view ≤ landmarks`, maps in the outer order.
    pub scan_sizes: Vec<ScanSizeResult>,
    /// Where they were measured.
    pub machine: Machine,
}

/// The CPU model and core count of this machine.
pub fn machine() -> Machine {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    Machine {
        cpu,
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// Median time of one call of `f`, µs (see the module documentation).
pub fn median_us(f: impl FnMut()) -> f64 {
    median_us_of(f, SAMPLES, 3)
}

/// Median over `samples` samples after `warm_up` calls, µs.
fn median_us_of(mut f: impl FnMut(), samples: usize, warm_up: usize) -> f64 {
    for _ in 0..warm_up {
        f();
    }
    // Batch size: double until one batch takes at least MIN_SAMPLE.
    let mut batch = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        if t.elapsed() >= MIN_SAMPLE || batch >= 1 << 24 {
            break;
        }
        batch *= 2;
    }
    let mut samples: Vec<f64> = (0..samples)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / batch as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Measures one map size.
pub fn measure(landmarks: usize) -> BenchResult {
    let mut f = workload::filter_with_map(landmarks);
    let u = workload::odometry_step();
    let predict_us = median_us(|| {
        f.predict(black_box(&u)).expect("valid input");
    });

    let mut f = workload::filter_with_map(landmarks);
    let scan = workload::reobservation_scan(landmarks, 10);
    let update_us = median_us(|| {
        black_box(f.update(black_box(&scan)).expect("valid scan"));
    });

    let (mut p, a, b) = workload::reference_operands(3 + 2 * landmarks);
    let reference_pass_us = median_us(|| {
        workload::reference_pass(black_box(&mut p), &a, &b);
    });
    BenchResult {
        landmarks,
        predict_us,
        update_us,
        reference_pass_us,
    }
}

/// One scan update of `in_view` re-observations at a map of `landmarks` on `kernel`:
/// (median µs, measurement rows fused).
fn time_update(landmarks: usize, in_view: usize, kernel: DenseKernel) -> (f64, usize) {
    let mut f = workload::filter_with_map_using(landmarks, kernel);
    let scan = workload::reobservation_scan(landmarks, in_view);
    let rows = f.update(&scan).expect("valid scan").nis_dof;
    let us = median_us_of(
        || {
            black_box(f.update(black_box(&scan)).expect("valid scan"));
        },
        SCAN_SIZE_SAMPLES,
        1,
    );
    (us, rows)
}

/// Measures one shape of the scan-size axis (`in_view ≤ landmarks`).
pub fn measure_scan_size(landmarks: usize, in_view: usize) -> ScanSizeResult {
    assert!(
        in_view <= landmarks,
        "cannot re-observe more landmarks than mapped"
    );
    let (reference_us, rows) = time_update(landmarks, in_view, DenseKernel::REFERENCE);
    let fast = DenseKernel {
        kernel: Kernel::Fast,
        threads: 0,
    };
    let (fast_us, fast_rows) = time_update(landmarks, in_view, fast);
    assert_eq!(rows, fast_rows, "both kernels fuse the same rows");
    let one_thread = DenseKernel { threads: 1, ..fast };
    let (fast_one_thread_us, _) = time_update(landmarks, in_view, one_thread);
    let state_dim = 3 + 2 * landmarks;
    let (mut c, a, b) = workload::gemm_operands(state_dim, rows);
    let gemm_us = median_us_of(
        || reference_gemm(black_box(&mut c), &a, &b),
        SCAN_SIZE_SAMPLES,
        1,
    );
    ScanSizeResult {
        landmarks,
        in_view,
        state_dim,
        rows,
        flops: correction_flops(state_dim, rows),
        reference_us,
        fast_us,
        fast_one_thread_us,
        gemm_us,
    }
}

/// What one `ekf-slam bench` run measures.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BenchPlan {
    /// Map sizes of the 10-observation figures.
    pub sizes: Vec<usize>,
    /// Map sizes of the scan-size axis.
    pub scan_maps: Vec<usize>,
    /// Landmarks in view on the scan-size axis (shapes with more than the map are skipped).
    pub in_view: Vec<usize>,
}

/// Progress of a run: a map size done, or a shape of the scan-size axis done.
pub enum Progress<'a> {
    /// One map size of the 10-observation figures.
    MapSize(&'a BenchResult),
    /// One shape of the scan-size axis.
    ScanSize(&'a ScanSizeResult),
}

/// Measures the plan; `progress` is called after each figure set.
pub fn run(plan: &BenchPlan, progress: &dyn Fn(Progress)) -> BenchReport {
    let results = plan
        .sizes
        .iter()
        .map(|&n| {
            let r = measure(n);
            progress(Progress::MapSize(&r));
            r
        })
        .collect();
    let mut scan_sizes = Vec::new();
    for &n in &plan.scan_maps {
        for &k in plan.in_view.iter().filter(|&&k| k <= n) {
            let r = measure_scan_size(n, k);
            progress(Progress::ScanSize(&r));
            scan_sizes.push(r);
        }
    }
    BenchReport {
        results,
        scan_sizes,
        machine: machine(),
    }
}

/// The results as an aligned text table with the derived ratios.
pub fn text_table(report: &BenchReport) -> String {
    let mut out = format!(
        "machine: {} ({} cores)\n{:>9}  {:>12}  {:>12}  {:>16}  {:>12}  {:>11}\n",
        report.machine.cpu,
        report.machine.cores,
        "landmarks",
        "predict µs",
        "update µs",
        "reference µs",
        "update/ref",
        "×update"
    );
    let mut prev: Option<&BenchResult> = None;
    for r in &report.results {
        let growth = prev.map_or_else(
            || "–".to_string(),
            |p| format!("{:.2}", r.update_us / p.update_us),
        );
        out.push_str(&format!(
            "{:>9}  {:>12.3}  {:>12.1}  {:>16.1}  {:>12.2}  {:>11}\n",
            r.landmarks,
            r.predict_us,
            r.update_us,
            r.reference_pass_us,
            r.update_us / r.reference_pass_us,
            growth
        ));
        prev = Some(r);
    }
    if !report.scan_sizes.is_empty() {
        out.push_str(&format!(
            "\nscan-size axis (fast kernel on {} cores; GEMM = roofline (n×m)·(m×n))\n\
             {:>9}  {:>7}  {:>5}  {:>4}  {:>7}  {:>12}  {:>10}  {:>10}  {:>7}  {:>9}  {:>9}  {:>9}  {:>8}\n",
            report.machine.cores,
            "landmarks",
            "in view",
            "n",
            "m",
            "GFLOP",
            "reference ms",
            "fast ms",
            "fast 1t ms",
            "speed-up",
            "ref GF/s",
            "fast GF/s",
            "GEMM GF/s",
            "% GEMM"
        ));
        for r in &report.scan_sizes {
            out.push_str(&format!(
                "{:>9}  {:>7}  {:>5}  {:>4}  {:>7.3}  {:>12.3}  {:>10.3}  {:>10.3}  {:>7.2}  {:>9.2}  {:>9.2}  {:>9.2}  {:>8.1}\n",
                r.landmarks,
                r.in_view,
                r.state_dim,
                r.rows,
                r.flops * 1e-9,
                r.reference_us * 1e-3,
                r.fast_us * 1e-3,
                r.fast_one_thread_us * 1e-3,
                r.reference_us / r.fast_us,
                r.gflops(r.reference_us),
                r.gflops(r.fast_us),
                r.gemm_gflops(),
                100.0 * r.gflops(r.fast_us) / r.gemm_gflops()
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests;
