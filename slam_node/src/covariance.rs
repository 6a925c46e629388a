//! Storage for the joint covariance `P`, which dominates the filter's memory and time.
//!
//! `P` lives in the top-left `dim × dim` block of a column-major buffer whose side
//! (`capacity`) grows geometrically, so adding a landmark does not copy `P` each time.
//! Updates write the upper triangle and mirror it, so `P` is symmetric to the bit.

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};

/// Column block width of the triangular update: big enough for matrixmultiply to reach its
/// peak, small enough that the wasted lower part of each diagonal block stays negligible.
const UPDATE_BLOCK: usize = 256;
/// Tile side of the blocked mirror (a 32×32 f64 tile is 8 KiB: two fit in L1).
const MIRROR_TILE: usize = 32;

/// The joint covariance with spare capacity.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCovariance {
    data: DMatrix<f64>,
    dim: usize,
}

impl JointCovariance {
    /// A covariance of `initial.nrows()` dimensions, with room for `capacity` before growing.
    pub fn new(initial: &DMatrix<f64>, capacity: usize) -> Self {
        let dim = initial.nrows();
        assert_eq!(dim, initial.ncols(), "covariance must be square");
        let cap = capacity.max(dim).max(1);
        let mut data = DMatrix::zeros(cap, cap);
        data.view_mut((0, 0), (dim, dim)).copy_from(initial);
        Self { data, dim }
    }

    /// Current dimension `n` of the state.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Side of the allocated buffer.
    pub fn capacity(&self) -> usize {
        self.data.nrows()
    }

    /// The active `n × n` matrix.
    pub fn view(&self) -> DMatrixView<'_, f64> {
        self.data.view((0, 0), (self.dim, self.dim))
    }

    /// Mutable access to the active matrix. Callers must keep it symmetric.
    pub fn view_mut(&mut self) -> DMatrixViewMut<'_, f64> {
        self.data.view_mut((0, 0), (self.dim, self.dim))
    }

    /// Element `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        debug_assert!(i < self.dim && j < self.dim);
        self.data[(i, j)]
    }

    /// Copies the active matrix out (tests, messages).
    pub fn to_matrix(&self) -> DMatrix<f64> {
        self.view().into_owned()
    }

    /// Columns `cols` of `P`, as an `n × cols.len()` matrix (each column is contiguous).
    pub fn gather_columns(&self, cols: &[usize]) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.dim, cols.len());
        for (k, &c) in cols.iter().enumerate() {
            out.column_mut(k)
                .copy_from(&self.data.view((0, c), (self.dim, 1)));
        }
        out
    }

    /// The sub-matrix `P[idx, idx]`.
    pub fn gather_block(&self, idx: &[usize]) -> DMatrix<f64> {
        DMatrix::from_fn(idx.len(), idx.len(), |a, b| self.data[(idx[a], idx[b])])
    }

    fn ensure_capacity(&mut self, needed: usize) {
        let cap = self.capacity();
        if needed <= cap {
            return;
        }
        let new_cap = needed.max(cap * 2);
        let mut data = DMatrix::zeros(new_cap, new_cap);
        data.view_mut((0, 0), (self.dim, self.dim))
            .copy_from(&self.view());
        self.data = data;
    }

    /// Appends `k` state dimensions: `cross` is `k × n` (their covariance with the existing
    /// state) and `block` is their own `k × k` covariance.
    pub fn push(&mut self, cross: &DMatrix<f64>, block: &DMatrix<f64>) {
        let (n, k) = (self.dim, block.nrows());
        assert_eq!(cross.shape(), (k, n), "cross-covariance shape");
        assert_eq!(block.shape(), (k, k), "block shape");
        self.ensure_capacity(n + k);
        self.data.view_mut((n, 0), (k, n)).copy_from(cross);
        self.data
            .view_mut((0, n), (n, k))
            .copy_from(&cross.transpose());
        let sym = (block + block.transpose()) * 0.5;
        self.data.view_mut((n, n), (k, k)).copy_from(&sym);
        self.dim = n + k;
    }

    /// Removes the `k` dimensions starting at `offset`, shifting later rows and columns
    /// in place: O(n²) moves, no reallocation.
    pub fn remove(&mut self, offset: usize, k: usize) {
        assert!(offset + k <= self.dim, "removal out of range");
        let new_dim = self.dim - k;
        let src = |i: usize| if i < offset { i } else { i + k };
        // Destinations never run ahead of their sources in either index, so ascending order
        // reads every source before it is overwritten.
        for j in offset..new_dim {
            for i in 0..new_dim {
                self.data[(i, j)] = self.data[(src(i), src(j))];
            }
        }
        for j in 0..offset {
            for i in offset..new_dim {
                self.data[(i, j)] = self.data[(i + k, j)];
            }
        }
        self.dim = new_dim;
    }

    /// `P += A Cᵀ` for an update whose result is symmetric by construction (`A Cᵀ` is
    /// symmetric up to rounding). Only the upper triangle is computed, one gemm per column
    /// block, then mirrored: half the flops of a full product and an exactly symmetric `P`.
    pub fn add_symmetric_product(&mut self, a: &DMatrix<f64>, c_t: &DMatrix<f64>) {
        let n = self.dim;
        assert_eq!(a.nrows(), n, "A must have n rows");
        assert_eq!(c_t.ncols(), n, "Cᵀ must have n columns");
        assert_eq!(a.ncols(), c_t.nrows(), "inner dimensions");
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
        self.mirror_upper();
    }

    /// Copies the upper triangle onto the lower one, tile by tile.
    pub fn mirror_upper(&mut self) {
        let n = self.dim;
        let t = MIRROR_TILE;
        let mut jb = 0;
        while jb < n {
            let je = (jb + t).min(n);
            let mut ib = jb;
            while ib < n {
                let ie = (ib + t).min(n);
                for j in jb..je {
                    for i in ib.max(j + 1)..ie {
                        self.data[(i, j)] = self.data[(j, i)];
                    }
                }
                ib = ie;
            }
            jb = je;
        }
    }

    /// Largest `|P_ij − P_ji|`; zero when the storage invariants hold.
    pub fn asymmetry(&self) -> f64 {
        let v = self.view();
        let mut worst: f64 = 0.0;
        for j in 0..self.dim {
            for i in 0..j {
                worst = worst.max((v[(i, j)] - v[(j, i)]).abs());
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests {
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
        assert_eq!(p.to_matrix(), full);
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
        assert_eq!(p.to_matrix(), expected);
        p.remove(5, 2);
        let keep2: Vec<usize> = [0, 1, 2, 5, 6].to_vec();
        let expected = DMatrix::from_fn(5, 5, |i, j| p0[(keep2[i], keep2[j])]);
        assert_eq!(p.to_matrix(), expected);
    }

    #[test]
    fn symmetric_product_matches_dense_and_is_exactly_symmetric() {
        for n in [7, 300, 530] {
            let p0 = spd(n, 3);
            let b = DMatrix::from_fn(n, 4, |i, j| ((i * 7 + j * 3) % 11) as f64 * 0.01);
            let w = DMatrix::from_fn(4, 4, |i, j| if i == j { -0.5 } else { 0.05 });
            // A Cᵀ = B W Bᵀ, symmetric: A = B, Cᵀ = W Bᵀ.
            let c_t = &w * b.transpose();
            let mut p = JointCovariance::new(&p0, n);
            p.add_symmetric_product(&b, &c_t);
            let dense = &p0 + &b * &c_t;
            assert!((p.to_matrix() - dense).abs().max() < 1e-12);
            assert_eq!(p.asymmetry(), 0.0);
        }
    }
}
