//! The rule that tells a restarted data source (time going backwards) from reordering.

/// The rule for "time went backwards": an input stamped more than `threshold_ns` before
/// the newest stamp taken so far, confirmed by the input after it being that far back as
/// well. Smaller steps back are ordinary reordering (a late detection, a message overtaken
/// on the network) and stay with the ordering queue; one stray old message is held and
/// then dropped as out of order, so it cannot wipe the map. robot_localization resets its
/// filter the same way when its clock jumps back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TimeJumpRule {
    /// 0 = never a jump.
    pub threshold_ns: i64,
    /// The newest stamp taken (ns) since the start or the last jump.
    pub newest_ns: Option<i64>,
    /// The stamp of the held input that may start a new run.
    pub candidate_ns: Option<i64>,
}

/// What to do with an input, by [`TimeJumpRule::observe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TimeStep {
    /// Take it.
    Take,
    /// Hold it: it may be the first input of a new run.
    Hold,
    /// The held input was a stray: take it as it is (it is out of order), then this one.
    Release,
    /// Time jumped back this far (ns) at the held input: start over, take the held input,
    /// then this one.
    Jump(i64),
}

impl TimeJumpRule {
    pub fn new(threshold_s: f64) -> TimeJumpRule {
        TimeJumpRule {
            threshold_ns: (threshold_s * 1e9).round() as i64,
            newest_ns: None,
            candidate_ns: None,
        }
    }

    /// Takes the stamp of the next input.
    pub fn observe(&mut self, stamp_ns: i64) -> TimeStep {
        let back = self.newest_ns.map_or(0, |n| n.saturating_sub(stamp_ns));
        if self.threshold_ns > 0 && back > self.threshold_ns {
            return match self.candidate_ns.take() {
                None => {
                    self.candidate_ns = Some(stamp_ns);
                    TimeStep::Hold
                }
                Some(first) => {
                    let jump = self.newest_ns.unwrap_or(first).saturating_sub(first);
                    self.newest_ns = Some(first.max(stamp_ns));
                    TimeStep::Jump(jump)
                }
            };
        }
        self.newest_ns = self.newest_ns.max(Some(stamp_ns));
        match self.candidate_ns.take() {
            Some(_) => TimeStep::Release,
            None => TimeStep::Take,
        }
    }
}
