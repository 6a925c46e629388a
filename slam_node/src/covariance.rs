//! Storage for the joint covariance `P`, which dominates the filter's memory and time.
//!
//! - Only the upper triangle (`i ≤ j`) is stored and maintained, so `P` is symmetric by
//!   construction and an update writes half the matrix, with no transposed copy.
//! - `P` lives in the top-left `dim × dim` block of a column-major buffer whose side
//!   (`capacity`) grows geometrically, so adding a landmark does not copy `P` each time.
//! - Prediction is deferred for the robot–map cross-covariances. Every motion Jacobian has
//!   the form `F = [[1, 0, a], [0, 1, b], [0, 0, 1]]`, and products of such matrices keep
//!   it (`a` and `b` add up), so the true cross block is `P_rm = F_acc P_rm(stored)` with
//!   `F_acc` held as two numbers. A prediction is then O(1); the O(n) product is applied
//!   when something next writes `P`, and readers apply it on the fly.

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, Matrix3, OMatrix};

use crate::dense::{self, DenseKernel, Kernel};

/// Column block width of the triangular update: big enough for matrixmultiply to reach its
/// peak, small enough that the lower part computed inside diagonal blocks stays negligible.
const UPDATE_BLOCK: usize = 256;

/// Whether a variance computed as a sum of `terms` products is resolved: clearly above the
/// rounding error of that sum, about `terms · ε · magnitude`, where `magnitude` is the sum
/// of the terms' absolute values. Every update of `P` is PSD in exact arithmetic; when the
/// result is many orders of magnitude smaller than the terms it came from (a variance of
/// 1e-4 out of terms of 1e20, after hostile input), its sign is left to rounding and the
/// stored value could be negative. Writers of `P` check this first and refuse (or skip) a
/// step that fails it. With physical noise levels it is never approached: it needs
/// cancellation of about 13 orders of magnitude.
pub fn variance_resolved(value: f64, magnitude: f64, terms: usize) -> bool {
    value >= 2.0 * (terms as f64 + 2.0) * f64::EPSILON * magnitude
}

/// Whether every diagonal entry of `m = a p aᵀ + q` (the small blocks of a prediction or of
/// a feature placement) is [`variance_resolved`] against `|a| |p| |a|ᵀ + |q|`.
pub fn congruence_resolved<R: Dim, C: Dim>(
    a: &OMatrix<f64, R, C>,
    p: &OMatrix<f64, C, C>,
    q: &OMatrix<f64, R, R>,
) -> bool
where
    DefaultAllocator: Allocator<R, C> + Allocator<C, C> + Allocator<R, R> + Allocator<C, R>,
{
    let m = a * p * a.transpose() + q;
    let mag = a.abs() * p.abs() * a.abs().transpose() + q.abs();
    let terms = p.len() + 1;
    (0..m.nrows()).all(|k| variance_resolved(m[(k, k)], mag[(k, k)], terms))
}

/// The joint covariance with spare capacity.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCovariance {
    /// Column-major; only entries `(i, j)` with `i ≤ j < dim` are meaningful.
    data: DMatrix<f64>,
    dim: usize,
    /// `(a, b)` of the accumulated motion Jacobian not yet applied to the cross block.
    pending_shear: (f64, f64),
}

/// The mean of two entries, as `0.5 a + 0.5 b`: equal to `0.5 (a + b)` to the bit for normal
/// entries (halving
/// is exact), without the overflow of `a + b` for entries near `f64::MAX`, which put ∞
/// into `P` from a finite landmark block.
fn mid(a: f64, b: f64) -> f64 {
    0.5 * a + 0.5 * b
}

impl JointCovariance {
    /// A covariance equal to the symmetric `initial`, with room for `capacity` dimensions.
    pub fn new(initial: &DMatrix<f64>, capacity: usize) -> Self {
        let dim = initial.nrows();
        assert_eq!(dim, initial.ncols(), "covariance must be square");
        let cap = capacity.max(dim).max(1);
        let mut data = DMatrix::zeros(cap, cap);
        for j in 0..dim {
            for i in 0..=j {
                data[(i, j)] = mid(initial[(i, j)], initial[(j, i)]);
            }
        }
        Self {
            data,
            dim,
            pending_shear: (0.0, 0.0),
        }
    }

    /// Current dimension `n` of the state.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Side of the allocated buffer.
    pub fn capacity(&self) -> usize {
        self.data.nrows()
    }

    /// Element `(i, j)` of the true `P` (deferred prediction included).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        debug_assert!(i < self.dim && j < self.dim);
        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
        let raw = self.data[(lo, hi)];
        if hi < 3 || lo > 1 {
            return raw;
        }
        let (a, b) = self.pending_shear;
        let shear = if lo == 0 { a } else { b };
        raw + shear * self.data[(2, hi)]
    }

    /// Copies the true `P` out as a full symmetric matrix (messages, tests): O(n²).
    pub fn to_matrix(&self) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.dim, self.dim);
        for j in 0..self.dim {
            for i in 0..=j {
                let v = self.get(i, j);
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
        out
    }

    /// Columns `cols` of `P`, as an `n × cols.len()` matrix: O(n) per column.
    pub fn gather_columns(&self, cols: &[usize]) -> DMatrix<f64> {
        let n = self.dim;
        let mut out = DMatrix::zeros(n, cols.len());
        for (k, &c) in cols.iter().enumerate() {
            // Rows 0..=c are stored contiguously in column c; rows below come from row c.
            out.view_mut((0, k), (c + 1, 1))
                .copy_from(&self.data.view((0, c), (c + 1, 1)));
            for i in c + 1..n {
                out[(i, k)] = self.data[(c, i)];
            }
            // Entries touched by the deferred prediction.
            let (a, b) = self.pending_shear;
            if c >= 3 {
                out[(0, k)] += a * self.data[(2, c)];
                out[(1, k)] += b * self.data[(2, c)];
            } else if c < 2 {
                let shear = if c == 0 { a } else { b };
                for i in 3..n {
                    out[(i, k)] += shear * self.data[(2, i)];
                }
            }
        }
        out
    }

    /// The sub-matrix `P[idx, idx]`.
    pub fn gather_block(&self, idx: &[usize]) -> DMatrix<f64> {
        DMatrix::from_fn(idx.len(), idx.len(), |a, b| self.get(idx[a], idx[b]))
    }

    /// Robot block of a prediction: `P_rr ← F P_rr Fᵀ + Q`, and `P_rm ← F P_rm` deferred.
    /// `f` must have the shear form of a planar motion Jacobian (checked in debug builds).
    pub fn apply_robot_motion(&mut self, f: &Matrix3<f64>, q: &Matrix3<f64>) {
        self.apply_robot_motion_unchecked(f, q);
    }

    /// Whether [`Self::apply_robot_motion`] with `f`, `q` keeps the robot block and the
    /// deferred shear finite: a finite but enormous step (a pose jump of 1e300 m) would
    /// otherwise put ∞ into `P`, and the NaN that follows into every update after it), with
    /// every new robot variance [`congruence_resolved`] (not left to rounding).
    pub fn robot_motion_is_finite(&self, f: &Matrix3<f64>, q: &Matrix3<f64>) -> bool {
        let prr = Matrix3::from_fn(|i, j| self.get(i, j));
        let new = f * prr * f.transpose() + q;
        new.iter().all(|v| v.is_finite())
            && congruence_resolved(f, &prr, q)
            && (self.pending_shear.0 + f[(0, 2)]).is_finite()
            && (self.pending_shear.1 + f[(1, 2)]).is_finite()
    }

    fn apply_robot_motion_unchecked(&mut self, f: &Matrix3<f64>, q: &Matrix3<f64>) {
        debug_assert!(
            f[(0, 0)] == 1.0 && f[(1, 1)] == 1.0 && f[(2, 2)] == 1.0,
            "motion Jacobian must have a unit diagonal"
        );
        debug_assert!(
            f[(0, 1)] == 0.0 && f[(1, 0)] == 0.0 && f[(2, 0)] == 0.0 && f[(2, 1)] == 0.0,
            "motion Jacobian must be a shear in the heading column"
        );
        let prr = Matrix3::from_fn(|i, j| self.get(i, j));
        let new = f * prr * f.transpose() + q;
        for j in 0..3 {
            for i in 0..=j {
                self.data[(i, j)] = mid(new[(i, j)], new[(j, i)]);
            }
        }
        self.pending_shear.0 += f[(0, 2)];
        self.pending_shear.1 += f[(1, 2)];
    }

    /// Applies the deferred prediction to the stored cross block: O(n).
    pub fn settle(&mut self) {
        let (a, b) = self.pending_shear;
        if a == 0.0 && b == 0.0 {
            return;
        }
        for j in 3..self.dim {
            let r2 = self.data[(2, j)];
            self.data[(0, j)] += a * r2;
            self.data[(1, j)] += b * r2;
        }
        self.pending_shear = (0.0, 0.0);
    }

    /// Replaces the robot block with the symmetric `p` and zeroes the robot–map
    /// cross-covariances (a pose given from outside is independent of the map). O(n).
    pub fn reset_robot(&mut self, p: &Matrix3<f64>) {
        self.pending_shear = (0.0, 0.0);
        for j in 0..3 {
            for i in 0..=j {
                self.data[(i, j)] = mid(p[(i, j)], p[(j, i)]);
            }
        }
        for j in 3..self.dim {
            for i in 0..3 {
                self.data[(i, j)] = 0.0;
            }
        }
    }

    fn ensure_capacity(&mut self, needed: usize) {
        let cap = self.capacity();
        if needed <= cap {
            return;
        }
        let new_cap = needed.max(cap * 2);
        let mut data = DMatrix::zeros(new_cap, new_cap);
        data.view_mut((0, 0), (self.dim, self.dim))
            .copy_from(&self.data.view((0, 0), (self.dim, self.dim)));
        self.data = data;
    }

    /// Appends `k` state dimensions: `cross` is `k × n` (their covariance with the existing
    /// state) and `block` is their own `k × k` covariance. O(n·k) unless the buffer grows.
    pub fn push(&mut self, cross: &DMatrix<f64>, block: &DMatrix<f64>) {
        let (n, k) = (self.dim, block.nrows());
        assert_eq!(cross.shape(), (k, n), "cross-covariance shape");
        assert_eq!(block.shape(), (k, k), "block shape");
        self.settle();
        self.ensure_capacity(n + k);
        for t in 0..k {
            for i in 0..n {
                self.data[(i, n + t)] = cross[(t, i)];
            }
            for s in 0..=t {
                self.data[(n + s, n + t)] = mid(block[(s, t)], block[(t, s)]);
            }
        }
        self.dim = n + k;
    }

    /// Removes the `k` dimensions starting at `offset`, shifting later rows and columns
    /// in place: O(n²) moves, no reallocation.
    pub fn remove(&mut self, offset: usize, k: usize) {
        assert!(offset + k <= self.dim, "removal out of range");
        self.settle();
        let new_dim = self.dim - k;
        let src = |i: usize| if i < offset { i } else { i + k };
        // Destinations never run ahead of their sources in either index, so ascending order
        // reads every source before it is overwritten; i ≤ j keeps src(i) ≤ src(j).
        for j in offset..new_dim {
            for i in 0..=j {
                self.data[(i, j)] = self.data[(src(i), src(j))];
            }
        }
        self.dim = new_dim;
    }

    /// `P += A Cᵀ` for an update whose result is symmetric (`A Cᵀ` symmetric). Only the
    /// upper triangle is computed: n(n+1)·k flops for `A` of k columns. The reference
    /// kernel runs one gemm per column block, the fast one a triangular product.
    pub fn add_symmetric_product(
        &mut self,
        a: &DMatrix<f64>,
        c_t: &DMatrix<f64>,
        kernel: &DenseKernel,
    ) {
        let n = self.dim;
        assert_eq!(a.nrows(), n, "A must have n rows");
        assert_eq!(c_t.ncols(), n, "Cᵀ must have n columns");
        assert_eq!(a.ncols(), c_t.nrows(), "inner dimensions");
        self.settle();
        if kernel.kernel == Kernel::Fast {
            let stride = self.capacity();
            dense::fast_upper_product(kernel, self.data.as_mut_slice(), stride, a, c_t);
            return;
        }
        let mut j0 = 0;
        while j0 < n {
            let w = UPDATE_BLOCK.min(n - j0);
            let rows = j0 + w;
            let mut target = self.data.view_mut((0, j0), (rows, w));
            target.gemm(
                1.0,
                &a.view((0, 0), (rows, a.ncols())),
                &c_t.view((0, j0), (c_t.nrows(), w)),
                1.0,
            );
            j0 += w;
        }
    }

    /// Largest diagonal entry (scale for rounding thresholds).
    pub fn max_diagonal(&self) -> f64 {
        (0..self.dim).map(|i| self.get(i, i)).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests;
