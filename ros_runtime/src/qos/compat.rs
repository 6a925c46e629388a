//! Requested-versus-offered QoS compatibility, and a watch that names each remote endpoint
//! whose QoS keeps it from matching one of ours.
//!
//! DDS matches a reader and a writer only when every request is met by the offer (the
//! "RxO" rules, DDS 1.4 §2.2.3). For the two policies these nodes set:
//! - reliability: a reliable reader needs a reliable writer; a best-effort reader takes both;
//! - durability: ordered volatile < transient local, a reader's request must not exceed the
//!   writer's offer.
//!
//! ros2-client 0.12.1 does not surface RustDDS's incompatible-QoS statuses, so the watch
//! reads the participant's discovery data instead: every discovered endpoint on a watched
//! topic is checked against the local QoS, and each incompatible one is reported once, with
//! what to change.

use std::collections::HashSet;

use ros2_client::dds::rustdds::policy;
use ros2_client::dds::rustdds::{DomainParticipant, GUID};
use ros2_client::qos::{Durability, Reliability};
use ros2_client::QosProfile;

/// The two policies that decide a match here, as booleans.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Offer {
    /// Reliable (otherwise best effort).
    pub reliable: bool,
    /// Transient local (otherwise volatile).
    pub transient_local: bool,
}

impl Offer {
    /// The policies of a local profile.
    pub fn of(qos: &QosProfile) -> Offer {
        Offer {
            reliable: matches!(qos.reliability, Reliability::Reliable { .. }),
            transient_local: qos.durability == Durability::TransientLocal,
        }
    }

    /// The policies of a discovered endpoint; an absent policy takes its DDS default,
    /// which differs for readers (best effort) and writers (reliable).
    fn discovered(
        reliability: Option<policy::Reliability>,
        durability: Option<policy::Durability>,
        writer: bool,
    ) -> Offer {
        Offer {
            reliable: match reliability {
                Some(policy::Reliability::Reliable { .. }) => true,
                Some(policy::Reliability::BestEffort) => false,
                None => writer,
            },
            // Transient and persistent offer at least transient local.
            transient_local: !matches!(durability, None | Some(policy::Durability::Volatile)),
        }
    }
}

fn reliability_word(reliable: bool) -> &'static str {
    if reliable {
        "reliable"
    } else {
        "best effort"
    }
}

fn durability_word(transient_local: bool) -> &'static str {
    if transient_local {
        "transient local"
    } else {
        "volatile"
    }
}

/// Why a reader requesting `requested` cannot match a writer offering `offered`, or `None`
/// when they match.
pub fn incompatibility(requested: Offer, offered: Offer) -> Option<String> {
    let mut why = Vec::new();
    if requested.reliable && !offered.reliable {
        why.push("the reader requests reliable and the writer offers best effort".to_owned());
    }
    if requested.transient_local && !offered.transient_local {
        why.push("the reader requests transient local and the writer offers volatile".to_owned());
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// Which side of the topic the local endpoint is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Subscription,
    Publication,
}

#[derive(Debug, Clone)]
struct Watched {
    topic: String,
    dds_name: String,
    side: Side,
    offer: Offer,
    hint: String,
}

/// A discovered remote endpoint, reduced to what the check needs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remote {
    /// The DDS topic name (`rt/odom` for the ROS topic `/odom`).
    pub dds_name: String,
    /// Its endpoint GUID, so that each is reported once.
    pub guid: GUID,
    /// Its QoS.
    pub offer: Offer,
}

/// The local endpoints to watch, and the remote ones already reported.
#[derive(Debug, Default)]
pub struct QosWatch {
    watched: Vec<Watched>,
    reported: HashSet<(usize, GUID)>,
}

/// The DDS name of an absolute ROS topic name (topics are prefixed `rt`).
fn dds_topic_name(topic: &str) -> String {
    format!("rt{topic}")
}

impl QosWatch {
    /// An empty watch.
    pub fn new() -> QosWatch {
        QosWatch::default()
    }

    /// Watches a local subscription to the absolute topic `topic`; `hint` says what the
    /// user can change on this side (a parameter), and is appended to the warning.
    pub fn subscription(&mut self, topic: &str, qos: &QosProfile, hint: &str) {
        self.watch(topic, qos, hint, Side::Subscription);
    }

    /// Watches a local publisher on the absolute topic `topic` (see [`Self::subscription`]).
    pub fn publication(&mut self, topic: &str, qos: &QosProfile, hint: &str) {
        self.watch(topic, qos, hint, Side::Publication);
    }

    fn watch(&mut self, topic: &str, qos: &QosProfile, hint: &str, side: Side) {
        self.watched.push(Watched {
            topic: topic.to_owned(),
            dds_name: dds_topic_name(topic),
            side,
            offer: Offer::of(qos),
            hint: hint.to_owned(),
        });
    }

    /// Checks the participant's discovered endpoints; returns one warning per incompatible
    /// remote endpoint not reported before.
    pub fn check(&mut self, participant: &DomainParticipant) -> Vec<String> {
        let writers: Vec<Remote> = participant
            .discovered_writers()
            .into_iter()
            .map(|w| {
                let q = w.publication_topic_data.qos();
                Remote {
                    dds_name: w.publication_topic_data.topic_name.clone(),
                    guid: w.publication_topic_data.key,
                    offer: Offer::discovered(q.reliability(), q.durability(), true),
                }
            })
            .collect();
        let readers: Vec<Remote> = participant
            .discovered_readers()
            .into_iter()
            .map(|r| {
                let t = &r.subscription_topic_data;
                let q = t.qos();
                Remote {
                    dds_name: t.topic_name().clone(),
                    guid: t.key(),
                    offer: Offer::discovered(q.reliability(), q.durability(), false),
                }
            })
            .collect();
        self.check_remotes(&writers, &readers)
    }

    /// [`Self::check`] on endpoint lists already read from discovery.
    pub fn check_remotes(&mut self, writers: &[Remote], readers: &[Remote]) -> Vec<String> {
        let mut out = Vec::new();
        for (i, w) in self.watched.iter().enumerate() {
            let remotes = match w.side {
                Side::Subscription => writers,
                Side::Publication => readers,
            };
            for r in remotes.iter().filter(|r| r.dds_name == w.dds_name) {
                let (requested, offered, remote_kind) = match w.side {
                    Side::Subscription => (w.offer, r.offer, "publisher"),
                    Side::Publication => (r.offer, w.offer, "subscription"),
                };
                let Some(why) = incompatibility(requested, offered) else {
                    continue;
                };
                if !self.reported.insert((i, r.guid)) {
                    continue;
                }
                let local_kind = match w.side {
                    Side::Subscription => "subscription",
                    Side::Publication => "publisher",
                };
                out.push(format!(
                    "{}: a {remote_kind} ({}, {}) cannot match this {local_kind} ({}, {}): \
                     {why}. {}",
                    w.topic,
                    reliability_word(r.offer.reliable),
                    durability_word(r.offer.transient_local),
                    reliability_word(w.offer.reliable),
                    durability_word(w.offer.transient_local),
                    w.hint
                ));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
