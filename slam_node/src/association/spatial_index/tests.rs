use nalgebra::{DMatrix, Vector2};

use super::{QueryBound, SpatialIndex};
use crate::covariance::JointCovariance;
use crate::state::{FeatureKind, Slot};

fn one_landmark_index() -> SpatialIndex {
    let cov = JointCovariance::new(&DMatrix::identity(5, 5), 5);
    let mean = [0.0, 0.0, 0.0, 1.0, 2.0];
    let slots = [Slot {
        id: 7,
        offset: 3,
        observations: 1,
        kind: FeatureKind::Point,
    }];
    let mut index = SpatialIndex::new(1.0);
    index.sync(&slots, &mean, &cov);
    index
}

fn bound() -> QueryBound {
    QueryBound {
        sqrt_gamma: 3.0,
        sigma_position_m: 0.1,
        sigma_heading_rad: 0.01,
        sigma_range_m: 0.1,
        sigma_bearing_rad: 0.01,
    }
}

#[test]
fn a_query_square_spanning_every_cell_walks_the_occupied_ones() {
    // A finite but huge range makes the square's corners saturate at i64::MIN and
    // i64::MAX cells; the span between them once overflowed.
    let index = one_landmark_index();
    let mut out = Vec::new();
    index.query(&Vector2::new(0.0, 0.0), 1e300, &bound(), &mut out);
    assert_eq!(out, vec![7]);
}

#[test]
fn a_query_far_away_finds_nothing_without_overflow() {
    let index = one_landmark_index();
    let mut out = Vec::new();
    index.query(&Vector2::new(-1e300, 1e300), 1.0, &bound(), &mut out);
    assert!(out.is_empty());
}
