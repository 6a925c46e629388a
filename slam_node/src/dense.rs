//! The dense linear algebra of a scan update, behind one switch: the `reference` kernel
//! (nalgebra's generic loops and matrixmultiply, single-threaded) or the `fast` one (faer:
//! SIMD chosen at run time, blocked Cholesky and triangular solves, products split over
//! a thread pool).
//!
//! Both compute the same quantities in a different order of summation, so they agree to
//! rounding. The reference kernel stays selectable to reproduce older results and to
//! measure the fast one against it (`ekf-slam bench`).

use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::{Cholesky, DMatrix};
use serde::{Deserialize, Serialize};

/// Which implementation runs the dense products, the Cholesky factor and the triangular
/// solves of a scan update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// nalgebra and matrixmultiply, single-threaded, dense `H` (the original code path).
    /// The default while the shipped reports are the ones it made: they reproduce bit for
    /// bit only on this kernel.
    #[default]
    Reference,
    /// faer, over `threads` workers, with the sparsity of `H` exploited.
    Fast,
}

/// A kernel and the parallelism it may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DenseKernel {
    /// The implementation.
    pub kernel: Kernel,
    /// Workers of the fast kernel; 0 means every available core.
    pub threads: u32,
}

/// Below this many floating-point operations an operation runs on the calling thread:
/// handing work to the pool costs a few microseconds, as much as ~10⁵ flops.
const PARALLEL_MIN_FLOPS: f64 = 4e6;

/// An update of P by fewer columns than this runs on the calling thread: at 2·k flops per
/// 16 bytes of P read and written it is bound by memory bandwidth, and a second thread
/// only contended for it (measured slower at k = 20 than one thread, `docs/benchmarks.md`).
const PARALLEL_MIN_UPDATE_RANK: usize = 64;

impl DenseKernel {
    /// The single-threaded reference kernel.
    pub const REFERENCE: Self = Self {
        kernel: Kernel::Reference,
        threads: 1,
    };

    /// faer's parallelism for an operation of `flops` floating-point operations.
    fn par(&self, flops: f64) -> Par {
        if self.threads == 1 || flops < PARALLEL_MIN_FLOPS {
            Par::Seq
        } else {
            // 0 asks for the size of the process-wide pool (the available cores).
            Par::rayon(self.threads as usize)
        }
    }
}

fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

/// `P[..n, ..n] += A Cᵀ` on the upper triangle only (`i ≤ j`), where `P` is the leading
/// block of the column-major buffer `buffer` whose columns are `stride` apart.
/// `A` is `n × k`, `Cᵀ` is `k × n`: n(n+1)·k flops.
pub(crate) fn fast_upper_product(
    kernel: &DenseKernel,
    buffer: &mut [f64],
    stride: usize,
    a: &DMatrix<f64>,
    c_t: &DMatrix<f64>,
) {
    let n = a.nrows();
    let dst = MatMut::from_column_major_slice_with_stride_mut(buffer, n, n, stride);
    let flops = (n * (n + 1) * a.ncols()) as f64;
    let par = if a.ncols() < PARALLEL_MIN_UPDATE_RANK {
        Par::Seq
    } else {
        kernel.par(flops)
    };
    tri_matmul(
        dst,
        BlockStructure::TriangularUpper,
        Accum::Add,
        view(a),
        BlockStructure::Rectangular,
        view(c_t),
        BlockStructure::Rectangular,
        1.0,
        par,
    );
}

/// The lower Cholesky factor `L` of the symmetric `s = L Lᵀ` (zeros above the diagonal),
/// or `None` when `s` is not positive definite. m³/3 flops.
pub(crate) fn cholesky_lower(kernel: &DenseKernel, s: DMatrix<f64>) -> Option<DMatrix<f64>> {
    match kernel.kernel {
        Kernel::Reference => Cholesky::new(s).map(|c| c.l()),
        Kernel::Fast => {
            use faer::dyn_stack::{MemBuffer, MemStack};
            use faer::linalg::cholesky::llt::factor::{
                cholesky_in_place, cholesky_in_place_scratch,
            };
            let m = s.nrows();
            let par = kernel.par((m * m * m) as f64 / 3.0);
            let mut l = s;
            let mut mem =
                MemBuffer::new(cholesky_in_place_scratch::<f64>(m, par, Default::default()));
            cholesky_in_place(
                view_mut(&mut l),
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .ok()?;
            l.fill_upper_triangle(0.0, 1);
            Some(l)
        }
    }
}

/// `L⁻¹ X` for the lower-triangular `L` (m × m) and `X` (m × k): m²·k flops. `None` when
/// `L` has a zero on its diagonal.
pub(crate) fn solve_lower(
    kernel: &DenseKernel,
    l: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    match kernel.kernel {
        Kernel::Reference => l.solve_lower_triangular(x),
        Kernel::Fast => {
            if l.diagonal().iter().any(|&d| d == 0.0) {
                return None;
            }
            let mut out = x.clone();
            let flops = (l.nrows() * l.nrows() * x.ncols()) as f64;
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                view(l),
                view_mut(&mut out),
                kernel.par(flops),
            );
            Some(out)
        }
    }
}

/// `L X − Y` for the lower-triangular `L` (m × m) and `X`, `Y` (m × k): m²·k flops.
pub(crate) fn lower_product_minus(
    kernel: &DenseKernel,
    l: &DMatrix<f64>,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> DMatrix<f64> {
    match kernel.kernel {
        Kernel::Reference => l * x - y,
        Kernel::Fast => {
            let mut out = -y;
            let flops = (l.nrows() * l.nrows() * x.ncols()) as f64;
            tri_matmul(
                view_mut(&mut out),
                BlockStructure::Rectangular,
                Accum::Add,
                view(l),
                BlockStructure::TriangularLower,
                view(x),
                BlockStructure::Rectangular,
                1.0,
                kernel.par(flops),
            );
            out
        }
    }
}

/// `X Hᵀ` for `X` (k × c) and the measurement Jacobian `H` (m × c). The reference kernel
/// multiplies densely (2·k·c·m flops); the fast one adds only the non-zero entries of each
/// row of `H` (robot columns and the observed feature's: 2·k·nnz flops).
pub(crate) fn times_h_transpose(
    kernel: &DenseKernel,
    x: &DMatrix<f64>,
    h: &DMatrix<f64>,
) -> DMatrix<f64> {
    match kernel.kernel {
        Kernel::Reference => x * h.transpose(),
        Kernel::Fast => {
            let mut out = DMatrix::zeros(x.nrows(), h.nrows());
            for r in 0..h.nrows() {
                let mut col = out.column_mut(r);
                for c in 0..h.ncols() {
                    let v = h[(r, c)];
                    if v != 0.0 {
                        col.axpy(v, &x.column(c), 1.0);
                    }
                }
            }
            out
        }
    }
}

/// `H X` for the measurement Jacobian `H` (m × c) and `X` (c × k): dense in the reference
/// kernel (2·m·c·k flops), over the non-zero entries of `H` in the fast one (2·nnz·k).
pub(crate) fn h_times(kernel: &DenseKernel, h: &DMatrix<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    match kernel.kernel {
        Kernel::Reference => h * x,
        Kernel::Fast => {
            let nonzeros: Vec<Vec<(usize, f64)>> = h
                .row_iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .filter(|&(_, &v)| v != 0.0)
                        .map(|(c, &v)| (c, v))
                        .collect()
                })
                .collect();
            DMatrix::from_fn(h.nrows(), x.ncols(), |r, k| {
                nonzeros[r].iter().map(|&(c, v)| v * x[(c, k)]).sum()
            })
        }
    }
}

/// The roofline reference of a scan update: the full dense product `C += A B` with `A`
/// (n × k) and `B` (k × n) by the fastest kernel available here (faer over every core),
/// 2·n²·k flops. `c` is `n × n`.
pub fn reference_gemm(c: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    faer::linalg::matmul::matmul(
        view_mut(c),
        Accum::Add,
        view(a),
        view(b),
        1.0,
        Par::rayon(0),
    );
}

#[cfg(test)]
mod tests;
