//! A bounded transform buffer in plain Rust (no DDS, no clock): what `/tf_static` and
//! `/tf` said, and the pose of one frame in another through the tree.
//!
//! Like tf2's `BufferCore`, every frame has at most one parent; a transform names the pose
//! of the child in the parent. Static transforms (from `/tf_static`) hold at every time.
//! Dynamic ones (from `/tf`) keep a history per child frame, bounded both in time (samples
//! older than [`TfBuffer::cache_s`] before the edge's newest are dropped, 10 s as tf2's
//! default cache) and in count ([`TfBuffer::max_samples`]), so memory stays bounded whatever
//! the publishers send. A lookup composes the full 3-D transforms along the chain
//! `target → common ancestor → source` and interpolates each dynamic edge at the requested
//! time (linear in translation, slerp in rotation); it never extrapolates. A planar user
//! takes x, y and the yaw of the result ([`planar`]).

use std::collections::{HashMap, VecDeque};

use msgs::geometry_msgs::TransformStamped;
use msgs::tf2_msgs::TFMessage;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

#[cfg(test)]
mod tests;

/// A rigid 3-D transform: the pose of a child frame in its parent.
pub type Transform3 = Isometry3<f64>;

/// x, y and yaw (ZYX, about the parent's z) of a 3-D transform: its planar part. Roll and
/// pitch are dropped, so a tilted sensor's bearings are taken as if measured in the plane.
pub fn planar(t: &Transform3) -> [f64; 3] {
    let q = t.rotation.quaternion();
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    [t.translation.x, t.translation.y, yaw]
}

/// The transform of a `geometry_msgs/Pose`-like position and quaternion, or `None` when a
/// value is not finite or the quaternion is zero.
pub fn transform_from_parts(p: [f64; 3], q: [f64; 4]) -> Option<Transform3> {
    let [x, y, z, w] = q;
    let finite = p.iter().chain(q.iter()).all(|v| v.is_finite());
    if !finite || x * x + y * y + z * z + w * w <= 1e-12 {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    ))
}

/// Why a lookup found no transform.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfError {
    /// No transform names this frame (as parent or child).
    #[error("frame `{0}` is unknown (no transform names it)")]
    UnknownFrame(String),
    /// Both frames are known but in different trees.
    #[error("frames `{target}` and `{from}` are not connected")]
    NotConnected {
        /// Frame the result is expressed in.
        target: String,
        /// Frame whose pose is looked up.
        from: String,
    },
    /// A dynamic edge on the chain has no samples around the requested time.
    #[error(
        "transform `{parent}` → `{child}` is known from {oldest_ns} to {newest_ns} ns, \
         not at {at_ns} ns (no extrapolation)"
    )]
    Extrapolation {
        /// Parent of the edge.
        parent: String,
        /// Child of the edge.
        child: String,
        /// Requested time (ns).
        at_ns: i64,
        /// Oldest sample held (ns).
        oldest_ns: i64,
        /// Newest sample held (ns).
        newest_ns: i64,
    },
    /// The parent links loop (a publisher error); the lookup gave up.
    #[error("the parent links from `{0}` form a loop")]
    Loop(String),
}

/// Why a transform was not stored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfInsertError {
    /// Empty frame name, or a frame its own parent.
    #[error("transform `{parent}` → `{child}`: frames must be non-empty and differ")]
    BadFrames {
        /// Parent frame as given.
        parent: String,
        /// Child frame as given.
        child: String,
    },
    /// A non-finite value or a zero quaternion.
    #[error("transform `{parent}` → `{child}`: non-finite value or zero quaternion")]
    BadTransform {
        /// Parent frame.
        parent: String,
        /// Child frame.
        child: String,
    },
}

#[derive(Debug, Clone)]
enum Link {
    Static(Transform3),
    /// Sorted by stamp (ns), one sample per stamp.
    Dynamic(VecDeque<(i64, Transform3)>),
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    link: Link,
}

/// The transform tree: see the module documentation.
#[derive(Debug, Clone)]
pub struct TfBuffer {
    /// Child frame → its parent and the transform(s).
    edges: HashMap<String, Edge>,
    /// Dynamic samples older than this before an edge's newest are dropped (s).
    pub cache_s: f64,
    /// At most this many samples per dynamic edge (the oldest go first).
    pub max_samples: usize,
}

impl Default for TfBuffer {
    fn default() -> Self {
        TfBuffer::new(10.0, 1000)
    }
}

/// Chains deeper than this are taken as a loop (tf2 gives up at 1000 as well).
const MAX_DEPTH: usize = 1000;

/// tf2 ignores one leading slash in frame names.
fn frame(name: &str) -> &str {
    name.strip_prefix('/').unwrap_or(name)
}

impl TfBuffer {
    /// An empty buffer keeping `cache_s` seconds and at most `max_samples` (≥ 1) samples
    /// per dynamic edge.
    pub fn new(cache_s: f64, max_samples: usize) -> TfBuffer {
        TfBuffer {
            edges: HashMap::new(),
            cache_s,
            max_samples: max_samples.max(1),
        }
    }

    /// Stores `parent → child` (the child's pose in the parent), static or at `stamp_ns`. A
    /// child that changes parent or kind (static ↔ dynamic) loses what it had.
    pub fn insert(
        &mut self,
        parent: &str,
        child: &str,
        stamp_ns: i64,
        transform: Transform3,
        is_static: bool,
    ) -> Result<(), TfInsertError> {
        let (parent, child) = (frame(parent), frame(child));
        if parent.is_empty() || child.is_empty() || parent == child {
            return Err(TfInsertError::BadFrames {
                parent: parent.into(),
                child: child.into(),
            });
        }
        let same = |e: &Edge| e.parent == parent && matches!(e.link, Link::Dynamic(_)) != is_static;
        if !self.edges.get(child).is_some_and(same) {
            let link = if is_static {
                Link::Static(transform)
            } else {
                Link::Dynamic(VecDeque::new())
            };
            self.edges.insert(
                child.into(),
                Edge {
                    parent: parent.into(),
                    link,
                },
            );
        }
        let edge = self.edges.get_mut(child).expect("inserted above");
        match &mut edge.link {
            Link::Static(t) => *t = transform,
            Link::Dynamic(h) => {
                let at = h.partition_point(|&(s, _)| s < stamp_ns);
                match h.get_mut(at) {
                    Some(slot) if slot.0 == stamp_ns => slot.1 = transform,
                    _ => h.insert(at, (stamp_ns, transform)),
                }
                let newest = h.back().expect("not empty").0;
                let cache_ns = (self.cache_s * 1e9) as i64;
                while h.len() > self.max_samples
                    || h.front().is_some_and(|&(s, _)| newest - s > cache_ns)
                {
                    h.pop_front();
                }
            }
        }
        Ok(())
    }

    /// Stores every transform of a `TFMessage` (from `/tf_static` when `is_static`); returns
    /// the ones refused.
    pub fn insert_msg(&mut self, msg: &TFMessage, is_static: bool) -> Vec<TfInsertError> {
        msg.transforms
            .iter()
            .filter_map(|t| self.insert_stamped(t, is_static).err())
            .collect()
    }

    fn insert_stamped(
        &mut self,
        t: &TransformStamped,
        is_static: bool,
    ) -> Result<(), TfInsertError> {
        let (v, q) = (&t.transform.translation, &t.transform.rotation);
        let parent = &t.header.frame_id;
        let child = &t.child_frame_id;
        let transform =
            transform_from_parts([v.x, v.y, v.z], [q.x, q.y, q.z, q.w]).ok_or_else(|| {
                TfInsertError::BadTransform {
                    parent: parent.clone(),
                    child: child.clone(),
                }
            })?;
        self.insert(
            parent,
            child,
            t.header.stamp.to_nanos(),
            transform,
            is_static,
        )
    }

    /// Dynamic samples held, over all edges (for tests and diagnostics).
    pub fn dynamic_samples(&self) -> usize {
        self.edges
            .values()
            .map(|e| match &e.link {
                Link::Static(_) => 0,
                Link::Dynamic(h) => h.len(),
            })
            .sum()
    }

    /// Whether a transform names `name`.
    pub fn knows(&self, name: &str) -> bool {
        let name = frame(name);
        self.edges.contains_key(name) || self.edges.values().any(|e| e.parent == name)
    }

    /// The transform of one edge at `at_ns`.
    fn edge_at(&self, child: &str, edge: &Edge, at_ns: i64) -> Result<Transform3, TfError> {
        let h = match &edge.link {
            Link::Static(t) => return Ok(*t),
            Link::Dynamic(h) => h,
        };
        let (oldest, newest) = match (h.front(), h.back()) {
            (Some(o), Some(n)) => (o, n),
            _ => unreachable!("a dynamic edge holds a sample from its first insert"),
        };
        if at_ns < oldest.0 || at_ns > newest.0 {
            return Err(TfError::Extrapolation {
                parent: edge.parent.clone(),
                child: child.into(),
                at_ns,
                oldest_ns: oldest.0,
                newest_ns: newest.0,
            });
        }
        let i = h.partition_point(|&(s, _)| s < at_ns);
        let (s1, t1) = h[i];
        if s1 == at_ns {
            return Ok(t1);
        }
        let (s0, t0) = h[i - 1];
        let r = (at_ns - s0) as f64 / (s1 - s0) as f64;
        Ok(Isometry3::from_parts(
            t0.translation.vector.lerp(&t1.translation.vector, r).into(),
            t0.rotation.slerp(&t1.rotation, r),
        ))
    }

    /// The pose of `source` in `target` at `at_ns` (tf2's `lookupTransform(target, source,
    /// time)`): maps coordinates in `source` to coordinates in `target`. Static edges hold
    /// at any time; every dynamic edge on the chain must have samples on both sides of
    /// `at_ns` (or one exactly at it).
    pub fn lookup(&self, target: &str, source: &str, at_ns: i64) -> Result<Transform3, TfError> {
        let (target, source) = (frame(target), frame(source));
        for f in [target, source] {
            if !self.knows(f) {
                return Err(TfError::UnknownFrame(f.into()));
            }
        }
        if target == source {
            return Ok(Transform3::identity());
        }
        // Only the edges below the common ancestor are evaluated, so a stale edge above it
        // (e.g. map → odom) does not fail a base → sensor lookup.
        let up_source = self.frames_to_root(source)?;
        let up_target = self.frames_to_root(target)?;
        let Some(common) = up_source.iter().find(|f| up_target.contains(f)) else {
            return Err(TfError::NotConnected {
                target: target.into(),
                from: source.into(),
            });
        };
        let t_common_source = self.pose_in_ancestor(source, common, at_ns)?;
        let t_common_target = self.pose_in_ancestor(target, common, at_ns)?;
        Ok(t_common_target.inverse() * t_common_source)
    }

    /// The frames from `name` up to its root, `name` first.
    fn frames_to_root<'a>(&'a self, name: &'a str) -> Result<Vec<&'a str>, TfError> {
        let mut out = vec![name];
        let mut at = name;
        while let Some(edge) = self.edges.get(at) {
            if out.len() > MAX_DEPTH {
                return Err(TfError::Loop(name.into()));
            }
            at = &edge.parent;
            out.push(at);
        }
        Ok(out)
    }

    /// The pose of `name` in its ancestor `ancestor` at `at_ns`.
    fn pose_in_ancestor(
        &self,
        name: &str,
        ancestor: &str,
        at_ns: i64,
    ) -> Result<Transform3, TfError> {
        let mut pose = Transform3::identity();
        let mut at = name;
        while at != ancestor {
            let edge = self
                .edges
                .get(at)
                .expect("an ancestor is reached through edges");
            pose = self.edge_at(at, edge, at_ns)? * pose;
            at = &edge.parent;
        }
        Ok(pose)
    }
}
