use super::*;

const FAST: DenseKernel = DenseKernel {
    kernel: Kernel::Fast,
    threads: 2,
};

/// A deterministic pseudo-random matrix with entries in [−1, 1).
fn matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    DMatrix::from_fn(rows, cols, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

fn max_abs_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max()
}

#[test]
fn cholesky_solves_and_products_agree_with_the_reference() {
    // Big enough that the fast kernel blocks and runs in parallel.
    let m = 300;
    let a = matrix(m, m, 1);
    let s = &a * a.transpose() + DMatrix::identity(m, m) * m as f64;
    let l_ref = cholesky_lower(&DenseKernel::REFERENCE, s.clone()).unwrap();
    let l_fast = cholesky_lower(&FAST, s.clone()).unwrap();
    assert!(max_abs_diff(&l_ref, &l_fast) <= 1e-12 * l_ref.amax());
    assert!(max_abs_diff(&(&l_fast * l_fast.transpose()), &s) <= 1e-11 * s.amax());
    for i in 0..m {
        for j in i + 1..m {
            assert_eq!(l_fast[(i, j)], 0.0, "upper part is zeroed");
        }
    }

    let x = matrix(m, 700, 2);
    let solved_ref = solve_lower(&DenseKernel::REFERENCE, &l_ref, &x).unwrap();
    let solved_fast = solve_lower(&FAST, &l_fast, &x).unwrap();
    assert!(max_abs_diff(&solved_ref, &solved_fast) <= 1e-12 * solved_ref.amax());

    let y = matrix(m, 700, 3);
    let d_ref = lower_product_minus(&DenseKernel::REFERENCE, &l_ref, &x, &y);
    let d_fast = lower_product_minus(&FAST, &l_fast, &x, &y);
    assert!(max_abs_diff(&d_ref, &d_fast) <= 1e-12 * d_ref.amax());
}

#[test]
fn a_matrix_that_is_not_positive_definite_has_no_factor() {
    let s = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(cholesky_lower(&DenseKernel::REFERENCE, s.clone()).is_none());
    assert!(cholesky_lower(&FAST, s).is_none());
    let singular = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 0.0]);
    assert!(solve_lower(&FAST, &singular, &DMatrix::identity(2, 2)).is_none());
}

#[test]
fn sparse_product_with_h_transpose_matches_the_dense_one() {
    let x = matrix(500, 9, 4);
    let mut h = matrix(6, 9, 5);
    // Each row of H sees the robot (columns 0..3) and one landmark's two columns.
    for r in 0..6 {
        for c in 3..9 {
            if (c - 3) / 2 != r / 2 {
                h[(r, c)] = 0.0;
            }
        }
    }
    let dense = times_h_transpose(&DenseKernel::REFERENCE, &x, &h);
    let sparse = times_h_transpose(&FAST, &x, &h);
    assert!(max_abs_diff(&dense, &sparse) <= 1e-14 * dense.amax());
    let xt = x.transpose();
    let dense = h_times(&DenseKernel::REFERENCE, &h, &xt);
    let sparse = h_times(&FAST, &h, &xt);
    assert!(max_abs_diff(&dense, &sparse) <= 1e-14 * dense.amax());
}

#[test]
fn the_upper_product_writes_the_upper_triangle_of_the_leading_block_only() {
    let (n, k, stride) = (260, 20, 300);
    let a = matrix(n, k, 6);
    let c_t = matrix(k, n, 7);
    let mut buffer = vec![0.5; stride * stride];
    fast_upper_product(&FAST, &mut buffer, stride, &a, &c_t);
    let full = &a * &c_t;
    for j in 0..stride {
        for i in 0..stride {
            let v = buffer[i + j * stride];
            if i <= j && j < n {
                assert!((v - 0.5 - full[(i, j)]).abs() <= 1e-13, "({i}, {j})");
            } else {
                assert_eq!(v, 0.5, "({i}, {j}) outside the upper triangle is untouched");
            }
        }
    }
}

#[test]
fn the_roofline_gemm_is_a_plain_product() {
    let a = matrix(40, 8, 8);
    let b = matrix(8, 40, 9);
    let mut c = DMatrix::from_element(40, 40, 1.0);
    reference_gemm(&mut c, &a, &b);
    let expected = DMatrix::from_element(40, 40, 1.0) + &a * &b;
    assert!(max_abs_diff(&c, &expected) <= 1e-13);
}
