//! Cluster history of a many-cylinder run: the event list (when each pair, triplet, ... forms),
//! the time each cluster size first appears, and the space-time data of Fig. 3.
//!
//! Fig. 3's "index i eliminates the space between cylinders in contact": with cylinders
//! numbered i = 0, 1, ... from the left, the squeezed coordinate `s_i = x_i - sum_{j<i} (R_j +
//! R_{j+1})` subtracts the diameters to a cylinder's left, so cylinders in contact share one s.

use serde::Serialize;
use std::collections::BTreeSet;

use super::run_data::CylinderFrame;

/// A cluster that formed.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClusterEvent {
    /// The output time at which it is first seen.
    pub t: f64,
    /// Members (cylinder ids) of the cluster that formed.
    pub members: Vec<usize>,
    /// Number of members.
    pub size: usize,
}

/// The cluster history of a many-cylinder run.
#[derive(Debug, Clone, Serialize)]
pub struct ClusterHistory {
    /// Every cluster that formed, in time order (clusters present at the first output time included).
    pub events: Vec<ClusterEvent>,
    /// (size, first time a cluster of at least that size existed), for sizes 2..=n.
    pub first_time_of_size: Vec<(usize, Option<f64>)>,
    /// Number of clusters at the last output time.
    pub final_clusters: usize,
    /// The sizes of the final clusters, largest first.
    pub final_sizes: Vec<usize>,
    /// Pairs formed before any triplet (vacuously true when no triplet formed).
    pub pairs_before_triplets: bool,
    /// Fig. 3: `(t, [s_i])` with i in order of x.
    pub spacetime: Vec<(f64, Vec<f64>)>,
}

/// The partition of cylinders into clusters from the `cluster` column of one frame.
fn partition(f: &CylinderFrame) -> BTreeSet<Vec<usize>> {
    partition_of(f.rows.iter().map(|r| (r.id, r.cluster)))
}

/// The partition of bodies into clusters from (id, cluster label) pairs.
pub(crate) fn partition_of(labelled: impl Iterator<Item = (usize, usize)> + Clone) -> BTreeSet<Vec<usize>> {
    let labels = labelled.clone().map(|(_, c)| c).max().map_or(0, |m| m + 1);
    (0..labels)
        .map(|l| labelled.clone().filter(|&(_, c)| c == l).map(|(id, _)| id).collect::<Vec<_>>())
        .filter(|m| !m.is_empty())
        .collect()
}

/// Every cluster of two or more that formed, from the partitions at each output time in order
/// (those present at the first output time included).
pub(crate) fn events_of(partitions: &[(f64, BTreeSet<Vec<usize>>)]) -> Vec<ClusterEvent> {
    let mut events = Vec::new();
    let mut previous: BTreeSet<Vec<usize>> = BTreeSet::new();
    for (t, now) in partitions {
        for members in now.difference(&previous).filter(|m| m.len() > 1) {
            events.push(ClusterEvent { t: *t, members: members.clone(), size: members.len() });
        }
        previous = now.clone();
    }
    events
}

/// (size, first time a cluster of at least that size existed), for sizes 2..=n.
pub(crate) fn first_times(events: &[ClusterEvent], n: usize) -> Vec<(usize, Option<f64>)> {
    (2..=n).map(|s| (s, events.iter().find(|e| e.size >= s).map(|e| e.t))).collect()
}

/// The history of a run from its output times (their `cluster` columns) and the cylinders' radii.
pub fn cluster_history(frames: &[CylinderFrame], radius: &[f64]) -> ClusterHistory {
    let n = radius.len();
    let partitions: Vec<(f64, BTreeSet<Vec<usize>>)> = frames.iter().map(|f| (f.t, partition(f))).collect();
    let events = events_of(&partitions);
    let first_time_of_size = first_times(&events, n);
    let first = |s: usize| first_time_of_size.iter().find(|(k, _)| *k == s).and_then(|(_, t)| *t);
    let pairs_before_triplets = match (first(2), first(3)) {
        (_, None) => true,
        (Some(p), Some(t)) => p < t,
        (None, Some(_)) => false,
    };
    let spacetime = frames
        .iter()
        .map(|f| {
            let mut order: Vec<usize> = (0..f.rows.len()).collect();
            order.sort_by(|&a, &b| f.rows[a].x.total_cmp(&f.rows[b].x));
            let mut shift = 0.0;
            let s: Vec<f64> = order
                .iter()
                .enumerate()
                .map(|(i, &c)| {
                    if i > 0 {
                        shift += radius[order[i - 1]] + radius[c];
                    }
                    f.rows[c].x - shift
                })
                .collect();
            (f.t, s)
        })
        .collect();
    ClusterHistory {
        events,
        first_time_of_size,
        final_clusters: frames.last().map_or(0, |f| partition(f).len()),
        final_sizes: {
            let mut sizes: Vec<usize> =
                frames.last().map_or_else(Vec::new, |f| partition(f).iter().map(Vec::len).collect());
            sizes.sort_unstable_by(|a, b| b.cmp(a));
            sizes
        },
        pairs_before_triplets,
        spacetime,
    }
}
