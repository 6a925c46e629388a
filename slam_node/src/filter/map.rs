//! Changes of the map's size that are not first sightings: removing a landmark, and the
//! tentative-landmark bookkeeping of [`crate::map_management`] applied after each scan.

use super::{EkfSlam, LandmarkView, ObservationOutcome};
use nalgebra::{DMatrix, Vector2};

use super::FilterError;
use crate::map_file::MapFile;
use crate::map_management::{MapEvents, MapManager, Sighting};
use crate::state::{FeatureKind, Slot};

impl EkfSlam {
    /// The point landmarks as a map file in `frame`: their IDs and means in state order and
    /// their joint covariance block, with the robot pose for information. (Bearing-only
    /// hypotheses not yet landmarks are left out.)
    pub fn map_file(&self, frame: &str) -> MapFile {
        let idx = self.point_state_indices();
        let lm = &idx[3..];
        let block = self.cov.gather_block(lm);
        let ids = self
            .slots
            .iter()
            .filter(|s| s.kind.is_point())
            .map(|s| s.id)
            .collect();
        let mean = lm.iter().map(|&i| self.mean[i]).collect();
        // Row-major: nalgebra stores by column, and the block is symmetric anyway, but
        // the file's order is spelled out.
        let cov = (0..lm.len())
            .flat_map(|i| (0..lm.len()).map(move |j| (i, j)))
            .map(|(i, j)| block[(i, j)])
            .collect();
        MapFile::new(frame, Some(self.pose()), ids, mean, cov)
    }

    /// Replaces the map with `map` (checked first; the filter is unchanged on error),
    /// keeping the robot's pose and its covariance: the robot–landmark cross-covariances
    /// become zero (what the robot knew of the old map says nothing about this one).
    /// Every loaded landmark is confirmed; new ones are numbered after the largest ID.
    /// Returns the number of landmarks loaded.
    pub fn load_map(&mut self, map: &MapFile) -> Result<usize, FilterError> {
        map.validate().map_err(FilterError::InvalidInput)?;
        let mut f = EkfSlam::new(&self.config, self.pose())?;
        f.cov.reset_robot(&self.pose_covariance());
        f.prior_position = self.prior_position;
        let n2 = 2 * map.len();
        f.cov.push(
            &DMatrix::zeros(n2, 3),
            &DMatrix::from_fn(n2, n2, |i, j| map.covariance(i, j)),
        );
        for (k, &id) in map.landmark_ids.iter().enumerate() {
            let offset = f.mean.len();
            f.mean
                .extend_from_slice(&map.landmark_mean[2 * k..2 * k + 2]);
            f.first_estimates.insert(
                id,
                Vector2::new(map.landmark_mean[2 * k], map.landmark_mean[2 * k + 1]),
            );
            f.by_id.insert(id, f.slots.len());
            f.slots.push(Slot {
                id,
                offset,
                observations: 1,
                kind: FeatureKind::Point,
            });
        }
        f.next_id = map.landmark_ids.iter().max().map_or(0, |m| m + 1);
        f.inspector = self.inspector.take();
        f.map_fixed = self.map_fixed;
        *self = f;
        Ok(map.len())
    }

    /// Removes a landmark and its rows/columns of `P` (O(n²) moves, no refactorisation).
    /// Returns whether it existed. Marginalising a Gaussian is exactly dropping its rows
    /// and columns, so the remaining belief is unchanged.
    /// A landmark still being initialized (bearing-only) loses all its hypotheses.
    pub fn remove_landmark(&mut self, id: u32) -> bool {
        let Some(k) = self.by_id.remove(&id) else {
            return self.remove_pending(id);
        };
        self.remove_slot(k);
        self.association.forget(id);
        self.map_manager.forget(id);
        true
    }

    /// Removes slot `k` and its rows/columns; re-indexes the later points.
    pub(crate) fn remove_slot(&mut self, k: usize) -> Slot {
        let slot = self.slots.remove(k);
        if slot.kind.is_point() {
            self.first_estimates.remove(&slot.id);
        }
        let dim = slot.kind.dim();
        self.cov.remove(slot.offset, dim);
        self.mean.drain(slot.offset..slot.offset + dim);
        for s in &mut self.slots[k..] {
            s.offset -= dim;
        }
        for (i, s) in self.slots.iter().enumerate().skip(k) {
            if s.kind.is_point() {
                self.by_id.insert(s.id, i);
            }
        }
        slot
    }

    /// Map management after a scan: books the outcomes and removes the tentative
    /// landmarks whose window expired.
    pub(super) fn manage_map(&mut self, outcomes: &[ObservationOutcome]) {
        let sightings = outcomes.iter().filter_map(|o| match *o {
            ObservationOutcome::Initialized { landmark_id } => Some(Sighting::Created(landmark_id)),
            ObservationOutcome::Updated { landmark_id }
            | ObservationOutcome::Ignored { landmark_id } => Some(Sighting::Seen(landmark_id)),
            ObservationOutcome::Rejected { .. } => None,
        });
        for id in self.map_manager.after_scan(sightings) {
            self.remove_landmark(id);
        }
    }

    /// The tentative-landmark bookkeeping.
    pub fn map_manager(&self) -> &MapManager {
        &self.map_manager
    }

    /// What map management did in the last scan (tentative, confirmed, removed IDs).
    pub fn map_events(&self) -> &MapEvents {
        self.map_manager.events()
    }

    /// Whether landmark `id` is mapped and still tentative.
    pub fn is_tentative(&self, id: u32) -> bool {
        self.map_manager.is_tentative(id)
    }

    /// The confirmed landmarks, in state order.
    pub fn confirmed_landmarks(&self) -> impl Iterator<Item = LandmarkView> + '_ {
        self.landmarks().filter(|l| !self.is_tentative(l.id))
    }

    /// Number of confirmed landmarks.
    pub fn confirmed_count(&self) -> usize {
        self.landmark_count() - self.map_manager.tentative_count()
    }
}

#[cfg(test)]
mod tests;
