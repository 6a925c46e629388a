//! Filter cost against map size: one prediction, one scan update of 10 re-observations,
//! and the memory-bandwidth reference pass over a matrix the size of P; and the scan-size
//! axis: one update re-observing k landmarks on each linear-algebra kernel, beside the
//! roofline GEMM of the same shape (n × 2k)·(2k × n).

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use slam_node::dense::{reference_gemm, DenseKernel, Kernel};
use slam_node::filter::correction_flops;
use slam_node::workload;

const SIZES: [usize; 4] = [100, 500, 1000, 2000];

fn predict(c: &mut Criterion) {
    let mut g = c.benchmark_group("predict");
    for n in SIZES {
        let mut f = workload::filter_with_map(n);
        let u = workload::odometry_step();
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| f.predict(&u).unwrap())
        });
    }
    g.finish();
}

fn update(c: &mut Criterion) {
    let mut g = c.benchmark_group("update_10_observations");
    g.sample_size(20);
    for n in SIZES {
        let mut f = workload::filter_with_map(n);
        let scan = workload::reobservation_scan(n, 10);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| f.update(&scan).unwrap())
        });
    }
    g.finish();
}

fn reference(c: &mut Criterion) {
    let mut g = c.benchmark_group("reference_rank1_pass");
    g.sample_size(20);
    for n in SIZES {
        let (mut p, a, bv) = workload::reference_operands(3 + 2 * n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| workload::reference_pass(&mut p, &a, &bv))
        });
    }
    g.finish();
}

/// Maps and landmarks in view of the scan-size axis (shapes with more in view than mapped
/// are left out).
const SCAN_MAPS: [usize; 3] = [200, 1000, 2000];
const IN_VIEW: [usize; 4] = [10, 50, 150, 400];

fn scan_size(c: &mut Criterion) {
    let kernels = [
        ("reference", DenseKernel::REFERENCE),
        (
            "fast",
            DenseKernel {
                kernel: Kernel::Fast,
                threads: 0,
            },
        ),
    ];
    let mut g = c.benchmark_group("update_scan_size");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for n in SCAN_MAPS {
        for k in IN_VIEW.into_iter().filter(|&k| k <= n) {
            let dim = 3 + 2 * n;
            // Throughput in the correction's flops (criterion prints elements/s).
            g.throughput(Throughput::Elements(correction_flops(dim, 2 * k) as u64));
            for (name, kernel) in kernels {
                let mut f = workload::filter_with_map_using(n, kernel);
                let scan = workload::reobservation_scan(n, k);
                g.bench_with_input(BenchmarkId::new(name, format!("{n}x{k}")), &n, |b, _| {
                    b.iter(|| f.update(&scan).unwrap())
                });
            }
            g.throughput(Throughput::Elements(2 * (dim * dim * 2 * k) as u64));
            let (mut cm, a, bm) = workload::gemm_operands(dim, 2 * k);
            g.bench_with_input(BenchmarkId::new("gemm", format!("{n}x{k}")), &n, |b, _| {
                b.iter(|| reference_gemm(&mut cm, &a, &bm))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, predict, update, reference, scan_size);
criterion_main!(benches);
