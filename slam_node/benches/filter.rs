//! Filter cost against map size: one prediction, one scan update of 10 re-observations,
//! and the memory-bandwidth reference pass over a matrix the size of P.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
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

criterion_group!(benches, predict, update, reference);
criterion_main!(benches);
