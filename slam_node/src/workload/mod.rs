//! Synthetic workloads for benchmarks: a filter holding a map of a given size, a scan of
//! re-observations, and the memory-bandwidth reference pass. Shared by the criterion
//! benches and `ekf-slam bench` so both measure the same thing; [`association`] holds the
//! association benchmark's map and scan.
//!
//! Not part of the filter's API: built only with the `bench-fixtures` feature (and for
//! this crate's unit tests).

pub mod association;

use nalgebra::{DMatrix, DVector};

use crate::config::{
    AssociationMode, FilterConfig, MotionModelKind, MotionNoiseStd, ObservationNoiseStd, PoseStd,
};
use crate::dense::DenseKernel;
use crate::filter::{EkfSlam, Observation};
use crate::motion_model::MotionInput;

/// The configuration used by the benchmarks (odometry model; every optional key at its
/// default but the initial pose σ).
pub fn bench_config(association: AssociationMode) -> FilterConfig {
    FilterConfig {
        initial_pose_std: PoseStd {
            x_m: 0.01,
            y_m: 0.01,
            theta_rad: 0.01,
        },
        association,
        ..FilterConfig::new(
            MotionModelKind::Odometry,
            MotionNoiseStd {
                v_mps: 0.1,
                omega_radps: 0.05,
            },
            ObservationNoiseStd {
                range_m: 0.1,
                bearing_rad: 0.02,
            },
        )
    }
}

/// Where landmark `k` of a synthetic map sits, as seen from the origin: a spiral, so that
/// every landmark has a distinct range/bearing.
pub fn synthetic_observation(k: usize) -> Observation {
    let range_m = 2.0 + 0.01 * k as f64;
    let bearing_rad = ((k as f64) * 2.399_963).sin() * 3.1;
    Observation {
        range_m,
        bearing_rad,
        id: Some(k as u32),
    }
}

/// A filter with `landmarks` mapped landmarks whose pose has moved once, so the robot
/// is correlated with the whole map as after a real run.
pub fn filter_with_map(landmarks: usize) -> EkfSlam {
    filter_with_map_using(
        landmarks,
        bench_config(AssociationMode::Known).dense_kernel(),
    )
}

/// [`filter_with_map`] whose updates run on `kernel`.
pub fn filter_with_map_using(landmarks: usize, kernel: DenseKernel) -> EkfSlam {
    let config = FilterConfig {
        kernel: kernel.kernel,
        kernel_threads: kernel.threads,
        ..bench_config(AssociationMode::Known)
    };
    let mut f = EkfSlam::new(&config, [0.0, 0.0, 0.0]).expect("bench config is valid");
    let scan: Vec<Observation> = (0..landmarks).map(synthetic_observation).collect();
    f.update(&scan).expect("initialisation succeeds");
    f.predict(&odometry_step()).expect("valid input");
    f
}

/// One prediction input.
pub fn odometry_step() -> MotionInput {
    MotionInput::Odometry {
        ds_m: 0.01,
        dtheta_rad: 0.001,
        dt_s: 0.1,
    }
}

/// A scan re-observing `count` landmarks spread over the map.
pub fn reobservation_scan(landmarks: usize, count: usize) -> Vec<Observation> {
    (0..count.min(landmarks))
        .map(|j| synthetic_observation(j * landmarks / count.min(landmarks)))
        .collect()
}

/// Operands of the reference pass: an `n × n` matrix and two vectors.
pub fn reference_operands(n: usize) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    (
        DMatrix::from_element(n, n, 1.0),
        DVector::from_fn(n, |i, _| 1e-9 * i as f64),
        DVector::from_fn(n, |i, _| 1e-9 * (n - i) as f64),
    )
}

/// The memory-bandwidth reference: one rank-1 pass `P += a bᵀ` over a matrix the size
/// of `P`. Any update that touches all of `P` costs at least this.
pub fn reference_pass(p: &mut DMatrix<f64>, a: &DVector<f64>, b: &DVector<f64>) {
    p.ger(1.0, a, b, 1.0);
}

/// Operands of the roofline reference of a scan update: `C` (n × n), `A` (n × k) and
/// `B` (k × n), for [`crate::dense::reference_gemm`].
pub fn gemm_operands(n: usize, k: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    (
        DMatrix::zeros(n, n),
        DMatrix::from_fn(n, k, |i, j| 1e-9 * ((i + 3 * j) % 17) as f64),
        DMatrix::from_fn(k, n, |i, j| 1e-9 * ((5 * i + j) % 13) as f64),
    )
}
