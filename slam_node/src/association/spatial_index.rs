//! A uniform grid hash on the landmark means, so that a detection is tested only against
//! the landmarks that could pass its gate.
//!
//! # The conservative radius
//!
//! Let `p = g(x̂_r, z)` be the detection projected into the world from the estimated pose,
//! and `L̂` a landmark mean. Both are seen from the same estimated sensor position, so going
//! round the arc of the nearer one and then radially,
//!
//! ```text
//! |p − L̂| ≤ |ν_r| + min(r_z, r_L)·|ν_β|,        ν = z − h(x̂) (bearing wrapped)
//! ```
//!
//! A gate `νᵀ S⁻¹ ν < γ` bounds each component (Cauchy–Schwarz): `|ν_i| ≤ √(γ S_ii)`. With
//! `S = H P Hᵀ + R` and the triangle inequality on standard deviations
//! (`std(a + b) ≤ std(a) + std(b)`), writing `σ_p = √λ_max(P_xy) + |m|·σ_θ` for the sensor
//! position (`m` the mount offset), `σ_L = √λ_max(P_LL)`:
//!
//! ```text
//! √S_rr ≤ σ_p + σ_L + σ_r
//! √S_ββ ≤ (σ_p + σ_L)/r_L + σ_θ + σ_β
//! ⇒ |p − L̂| ≤ ρ(z, L) = √γ · [ 2(σ_p + σ_L) + σ_r + r_z (σ_θ + σ_β) ]
//! ```
//!
//! so a landmark farther than `ρ` from `p` has `d² ≥ γ` and cannot matter. `γ` is the
//! largest gate in play ([`super::gating::Gates::reach`]), so the new-landmark test is
//! exact too. In EKF-SLAM a landmark's marginal `P_LL` never grows (prediction leaves it
//! alone, every update subtracts a PSD term), so the `σ_L` recorded when a landmark was
//! last (re)indexed stays an upper bound.
//!
//! # Incremental maintenance
//!
//! Each entry remembers the position it was filed under. `SpatialIndex::sync` walks the
//! map once per scan (O(n) comparisons of two floats, no Mahalanobis test, no hashing for
//! unmoved landmarks): new landmarks are filed, removed ones dropped, and a landmark that
//! has drifted more than `slack = cell/4` from its filed position is re-filed. Queries add
//! `slack` to the radius, so the index is always conservative.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::Vector2;

use crate::covariance::JointCovariance;
use crate::state::Slot;

/// Relative margin on a recorded σ_L (rounding of the covariance updates).
const SIGMA_MARGIN: f64 = 1.0 + 1e-6;

/// Cell coordinates.
type Cell = (i64, i64);

/// A multiply–rotate hash for small integer keys (cells, slot numbers). SipHash, the
/// standard default, resists adversarial keys, which grid coordinates are not, and costs
/// several times more per lookup; a query visits tens of cells.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntHasher(u64);

impl Hasher for IntHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        // h ← (rotl(h, 5) ⊕ x) · K, K odd with well-mixed bits (2⁶⁴/φ).
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }

    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }

    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }

    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
}

/// `HashMap` with [`IntHasher`].
pub type IntMap<K, V> = HashMap<K, V, BuildHasherDefault<IntHasher>>;

/// What the index knows about one landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    id: u32,
    /// Position the landmark is filed under.
    at: Vector2<f64>,
    cell: Cell,
    /// Upper bound on `√λ_max(P_LL)`.
    sigma_m: f64,
}

/// The grid. `entries[k]` describes map slot `k`; each cell holds copies of its entries,
/// so a query reads nothing but the cells it visits.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialIndex {
    cell_m: f64,
    slack_m: f64,
    cells: IntMap<Cell, Vec<Entry>>,
    entries: Vec<Entry>,
    max_sigma_m: f64,
    /// Landmarks re-filed because they drifted (diagnostics).
    refiled: u64,
    /// Full rebuilds because the map changed behind the index's back (diagnostics).
    rebuilds: u64,
}

/// Everything a query needs to bound the radius (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QueryBound {
    /// `√γ` of the widest gate.
    pub sqrt_gamma: f64,
    /// `σ_p = √λ_max(P_xy) + |m|·σ_θ` (m).
    pub sigma_position_m: f64,
    /// `σ_θ` (rad).
    pub sigma_heading_rad: f64,
    /// `σ_r` of the sensor (m).
    pub sigma_range_m: f64,
    /// `σ_β` of the sensor (rad).
    pub sigma_bearing_rad: f64,
}

impl QueryBound {
    /// `ρ` for a detection at measured range `range_m` and a landmark with `σ_L`.
    pub fn radius(&self, range_m: f64, sigma_landmark_m: f64) -> f64 {
        self.sqrt_gamma
            * (2.0 * (self.sigma_position_m + sigma_landmark_m)
                + self.sigma_range_m
                + range_m * (self.sigma_heading_rad + self.sigma_bearing_rad))
    }
}

/// `√λ_max` of a symmetric 2 × 2 matrix `[[a, b], [b, c]]`.
pub fn sqrt_max_eigenvalue(a: f64, b: f64, c: f64) -> f64 {
    // λ_max = (a + c)/2 + √(((a − c)/2)² + b²)
    let l = 0.5 * (a + c) + (0.25 * (a - c).powi(2) + b * b).sqrt();
    l.max(0.0).sqrt()
}

fn marginal_sigma(cov: &JointCovariance, offset: usize) -> f64 {
    SIGMA_MARGIN
        * sqrt_max_eigenvalue(
            cov.get(offset, offset),
            cov.get(offset, offset + 1),
            cov.get(offset + 1, offset + 1),
        )
}

impl SpatialIndex {
    /// An empty index with square cells of side `cell_m` (> 0).
    pub fn new(cell_m: f64) -> Self {
        assert!(cell_m.is_finite() && cell_m > 0.0, "cell size must be > 0");
        Self {
            cell_m,
            slack_m: 0.25 * cell_m,
            cells: IntMap::default(),
            entries: Vec::new(),
            max_sigma_m: 0.0,
            refiled: 0,
            rebuilds: 0,
        }
    }

    /// Side of a cell (m).
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Number of indexed landmarks.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Landmarks re-filed because they drifted (diagnostics).
    pub fn refiled(&self) -> u64 {
        self.refiled
    }

    /// Full rebuilds because the map changed without [`Self::remove_id`] (diagnostics).
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn cell_of(&self, p: &Vector2<f64>) -> Cell {
        (
            (p.x / self.cell_m).floor() as i64,
            (p.y / self.cell_m).floor() as i64,
        )
    }

    fn file(&mut self, e: Entry) {
        self.cells.entry(e.cell).or_default().push(e);
    }

    fn unfile(&mut self, e: &Entry) {
        if let Some(v) = self.cells.get_mut(&e.cell) {
            if let Some(k) = v.iter().position(|x| x.id == e.id) {
                v.swap_remove(k);
            }
            if v.is_empty() {
                self.cells.remove(&e.cell);
            }
        }
    }

    /// The map dropped landmark `id` (the filter calls this from `remove_landmark`): O(n)
    /// to find it, like the O(n²) removal from `P` that comes with it.
    pub fn remove_id(&mut self, id: u32) {
        if let Some(k) = self.entries.iter().position(|e| e.id == id) {
            let e = self.entries.remove(k);
            self.unfile(&e);
        }
    }

    /// Brings the index in line with the map (`slots`: point landmarks only): O(n) comparisons of two floats, plus O(1)
    /// grid work per added or drifted landmark. New landmarks are appended to the map;
    /// removals arrive through [`Self::remove_id`]. If the IDs disagree anyway (the map
    /// was changed some other way) the index is rebuilt, so it is never stale.
    pub(crate) fn sync(&mut self, slots: &[Slot], mean: &[f64], cov: &JointCovariance) {
        let aligned = self.entries.len() <= slots.len()
            && self.entries.iter().zip(slots).all(|(e, s)| e.id == s.id);
        if !aligned {
            self.cells.clear();
            self.entries.clear();
            self.rebuilds += 1;
        }
        let mut max_sigma: f64 = 0.0;
        for (k, slot) in slots.iter().enumerate().take(self.entries.len()) {
            let off = slot.offset;
            let pos = Vector2::new(mean[off], mean[off + 1]);
            let mut e = self.entries[k];
            if (pos - e.at).norm_squared() > self.slack_m * self.slack_m {
                self.unfile(&e);
                e.at = pos;
                e.cell = self.cell_of(&pos);
                e.sigma_m = marginal_sigma(cov, off);
                self.file(e);
                self.entries[k] = e;
                self.refiled += 1;
            }
            max_sigma = max_sigma.max(e.sigma_m);
        }
        for s in &slots[self.entries.len()..] {
            let pos = Vector2::new(mean[s.offset], mean[s.offset + 1]);
            let e = Entry {
                id: s.id,
                at: pos,
                cell: self.cell_of(&pos),
                sigma_m: marginal_sigma(cov, s.offset),
            };
            self.file(e);
            self.entries.push(e);
            max_sigma = max_sigma.max(e.sigma_m);
        }
        self.max_sigma_m = max_sigma;
        debug_assert_eq!(
            self.cells.values().map(Vec::len).sum::<usize>(),
            self.entries.len(),
            "every entry is filed exactly once"
        );
    }

    /// Map IDs of the landmarks that may lie within the gate of a detection projected to
    /// `p` at measured range `range_m` (see the module docs): a superset of the exact
    /// answer, appended to `out` in no particular order.
    pub fn query(&self, p: &Vector2<f64>, range_m: f64, bound: &QueryBound, out: &mut Vec<u32>) {
        if self.entries.is_empty() {
            return;
        }
        if !(p.x.is_finite() && p.y.is_finite() && range_m.is_finite()) {
            out.extend(self.entries.iter().map(|e| e.id));
            return;
        }
        let reach = bound.radius(range_m, self.max_sigma_m) + self.slack_m;
        let (cx0, cy0) = self.cell_of(&(p - Vector2::new(reach, reach)));
        let (cx1, cy1) = self.cell_of(&(p + Vector2::new(reach, reach)));
        // Far-off points saturate their cells at i64::MIN/MAX: the span is taken in i128
        // so that such a square is simply "more cells than are occupied".
        let span = |a: i64, b: i64| (i128::from(b) - i128::from(a) + 1).max(0) as u128;
        if span(cx0, cx1).saturating_mul(span(cy0, cy1)) > 2 * self.cells.len() as u128 {
            // The square covers more cells than are occupied: walk the occupied ones.
            for items in self.cells.values() {
                self.filter_cell(items, p, range_m, bound, out);
            }
            return;
        }
        for cx in cx0..=cx1 {
            for cy in cy0..=cy1 {
                if let Some(items) = self.cells.get(&(cx, cy)) {
                    self.filter_cell(items, p, range_m, bound, out);
                }
            }
        }
    }

    fn filter_cell(
        &self,
        items: &[Entry],
        p: &Vector2<f64>,
        range_m: f64,
        bound: &QueryBound,
        out: &mut Vec<u32>,
    ) {
        for e in items {
            let rho = bound.radius(range_m, e.sigma_m) + self.slack_m;
            if (e.at - p).norm_squared() <= rho * rho {
                out.push(e.id);
            }
        }
    }
}

#[cfg(test)]
mod tests;
