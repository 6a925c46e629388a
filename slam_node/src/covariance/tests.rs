use super::*;

fn spd(n: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed;
    let a = DMatrix::from_fn(n, n, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 33) as f64 / (1u64 << 31) as f64) - 0.5
    });
    &a * a.transpose() + DMatrix::identity(n, n) * 0.1
}

#[test]
fn push_grows_geometrically_and_keeps_values() {
    let p0 = spd(3, 1);
    let mut p = JointCovariance::new(&p0, 4);
    let mut caps = vec![p.capacity()];
    let mut full = p0.clone();
    for k in 0..20 {
        let n = p.dim();
        let cross = DMatrix::from_fn(2, n, |i, j| (i + j + k) as f64 * 0.01);
        let block = DMatrix::from_fn(2, 2, |i, j| if i == j { 1.0 + k as f64 } else { 0.1 });
        p.push(&cross, &block);
        let mut grown = DMatrix::zeros(n + 2, n + 2);
        grown.view_mut((0, 0), (n, n)).copy_from(&full);
        grown.view_mut((n, 0), (2, n)).copy_from(&cross);
        grown.view_mut((0, n), (n, 2)).copy_from(&cross.transpose());
        grown.view_mut((n, n), (2, 2)).copy_from(&block);
        full = grown;
        caps.push(p.capacity());
    }
    assert!((p.to_matrix() - full).abs().max() < 1e-15);
    caps.dedup();
    // 4 → 8 → 16 → 32 → 64: a handful of reallocations for 20 landmarks.
    assert!(caps.len() <= 5, "{caps:?}");
}

#[test]
fn remove_drops_rows_and_columns() {
    let p0 = spd(9, 2);
    let mut p = JointCovariance::new(&p0, 12);
    p.remove(3, 2);
    let keep: Vec<usize> = (0..9).filter(|i| !(3..5).contains(i)).collect();
    let expected = DMatrix::from_fn(7, 7, |i, j| p0[(keep[i], keep[j])]);
    assert!((p.to_matrix() - expected).abs().max() < 1e-15);
    p.remove(5, 2);
    let keep2: Vec<usize> = [0, 1, 2, 5, 6].to_vec();
    let expected = DMatrix::from_fn(5, 5, |i, j| p0[(keep2[i], keep2[j])]);
    assert!((p.to_matrix() - expected).abs().max() < 1e-15);
}

#[test]
fn deferred_prediction_equals_immediate_product() {
    let p0 = spd(11, 4);
    let mut p = JointCovariance::new(&p0, 11);
    let q = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.01, 0.02, 0.003));
    let mut dense = p0.clone();
    for (a, b) in [(0.3, -0.1), (-0.05, 0.2), (0.7, 0.4)] {
        let f = Matrix3::new(1.0, 0.0, a, 0.0, 1.0, b, 0.0, 0.0, 1.0);
        p.apply_robot_motion(&f, &q);
        let mut full_f = DMatrix::identity(11, 11);
        full_f.view_mut((0, 0), (3, 3)).copy_from(&f);
        let mut full_q = DMatrix::zeros(11, 11);
        full_q.view_mut((0, 0), (3, 3)).copy_from(&q);
        dense = &full_f * &dense * full_f.transpose() + full_q;
    }
    assert!((p.to_matrix() - &dense).abs().max() < 1e-12);
    let cols = [0, 4, 2, 1, 10];
    assert!(
        (p.gather_columns(&cols) - dense.select_columns(&cols))
            .abs()
            .max()
            < 1e-12
    );
    p.settle();
    assert!((p.to_matrix() - &dense).abs().max() < 1e-12);
}

#[test]
fn symmetric_product_matches_dense() {
    for n in [7, 300, 530] {
        let p0 = spd(n, 3);
        let b = DMatrix::from_fn(n, 4, |i, j| ((i * 7 + j * 3) % 11) as f64 * 0.01);
        let w = DMatrix::from_fn(4, 4, |i, j| if i == j { -0.5 } else { 0.05 });
        // A Cᵀ = B W Bᵀ, symmetric: A = B, Cᵀ = W Bᵀ.
        let c_t = &w * b.transpose();
        let dense = &p0 + &b * &c_t;
        for kernel in [Kernel::Reference, Kernel::Fast] {
            // Spare capacity: the fast kernel writes a strided leading block.
            let mut p = JointCovariance::new(&p0, n + 5);
            p.add_symmetric_product(&b, &c_t, &DenseKernel { kernel, threads: 0 });
            assert!((p.to_matrix() - &dense).abs().max() < 1e-12, "{kernel:?}");
        }
    }
}

#[test]
fn symmetrizing_entries_near_the_largest_float_does_not_overflow() {
    // Halving after adding overflowed to ∞ for a finite block (found by fuzzing).
    let mut p = JointCovariance::new(&DMatrix::identity(3, 3), 3);
    let big = f64::MAX * 0.9;
    p.push(
        &DMatrix::zeros(2, 3),
        &DMatrix::from_row_slice(2, 2, &[big, big, big, big]),
    );
    assert_eq!(p.get(3, 4), big);
    assert_eq!(p.get(3, 3), big);
}

#[test]
fn a_robot_motion_that_would_overflow_is_detected() {
    let p = JointCovariance::new(&DMatrix::identity(3, 3), 3);
    let q = Matrix3::zeros();
    let mut f = Matrix3::identity();
    assert!(p.robot_motion_is_finite(&f, &q));
    f[(0, 2)] = 1e200; // F P Fᵀ has 1e400 in it
    assert!(!p.robot_motion_is_finite(&f, &q));
}
