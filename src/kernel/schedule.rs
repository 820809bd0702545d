//! The order in which each band sweeps its rows, which updates wait, and where each row's bond
//! buffers live: worked out once per band split from the plan's links, so that the sweep
//! (`sweep.rs`) only walks a list.
//!
//! A row's *sources* are the rows that own bonds to it (its incoming links): they read its
//! positions and hold part of its force. A row may be updated once every source has computed
//! its bonds, so each row is either
//! - `Fused`: its bonds, then at once its gather and update (every source comes earlier);
//! - `Bonds` now and `Finalize` right after its last source (a z-periodic layer's first row,
//!   whose source across the seam is the layer's last row); or
//! - `Bonds` now and `Finalize` after the barrier (`deferred`), when a source is in another
//!   band (that band's Main phase reads its positions).
//!
//! Order: rows by wave k + 2 L (k the row in its layer, L the layer), layer within a wave.
//! Every source of row (L, k) lies in an earlier wave: (L, k - 1) and the rows of layer L - 1
//! at k - 1 ..= k + 1. In 2D (one row a layer) this is row order. In 3D the rows a bead's
//! bonds touch were swept a few waves ago (a few rows per layer), not a whole layer ago, so
//! they are still in cache.
//!
//! Bands: ranges of layers in 2D, ranges of k (across every layer) in 3D.
//!
//! Buffers: a row's buffer is written by its bonds and read by the gathers of its targets and
//! itself; it is freed after the last of them, and reused in order, so a band holds a few
//! waves of rows. Buffers read after the barrier stay until the step ends.

use super::bands;
use super::plan::Plan;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Action {
    Bonds(usize),
    Fused(usize),
    Finalize(usize),
}

#[derive(Debug, Clone, Default)]
pub(crate) struct BandSchedule {
    /// The Main phase, in order.
    pub main: Vec<Action>,
    /// Rows finalized after the barrier.
    pub deferred: Vec<usize>,
    /// Buffer slots the band needs.
    pub slots: usize,
}

#[derive(Debug, Clone)]
pub(crate) struct Schedule {
    pub bands: Vec<BandSchedule>,
    /// Per row: its band and buffer slot.
    pub slot_of: Vec<(usize, usize)>,
}

/// Each row's row in its layer.
fn rows_in_layer(plan: &Plan) -> Vec<usize> {
    let mut k = vec![0; plan.rows.len()];
    for &(lo, hi) in &plan.layers {
        for (i, k) in k[lo..hi].iter_mut().enumerate() {
            *k = i;
        }
    }
    k
}

impl Schedule {
    pub(crate) fn new(plan: &Plan, threads: usize) -> Schedule {
        let n = plan.rows.len();
        let k = rows_in_layer(plan);
        let layered = plan.max_layer_rows > 1;
        let key = |j: usize| if layered { k[j] } else { plan.rows[j].layer };
        let keys = if layered { plan.max_layer_rows } else { plan.layers.len() };
        let parts = bands::partition(keys, threads);
        let band_of: Vec<usize> = (0..n).map(|j| parts.partition_point(|&(_, hi)| hi <= key(j))).collect();
        let sources: Vec<Vec<usize>> = plan
            .rows
            .iter()
            .map(|r| {
                let mut s: Vec<usize> = r.incoming[..r.n_in].iter().map(|i| i.row).collect();
                s.sort_unstable();
                s.dedup();
                s
            })
            .collect();
        let mut bands = vec![BandSchedule::default(); parts.len()];
        let mut slot_of = vec![(0, 0); n];
        let deferred: Vec<bool> =
            (0..n).map(|j| sources[j].iter().any(|&s| band_of[s] != band_of[j])).collect();
        for (b, band) in bands.iter_mut().enumerate() {
            let mut order: Vec<usize> = (0..n).filter(|&j| band_of[j] == b).collect();
            order.sort_by_key(|&j| (k[j] + 2 * plan.rows[j].layer, plan.rows[j].layer));
            band.main = main_phase(&order, &sources, &deferred);
            band.deferred = order.iter().copied().filter(|&j| deferred[j]).collect();
            band.slots =
                assign_slots(plan, &band.main, &sources, &deferred, |j, slot| slot_of[j] = (b, slot));
        }
        Schedule { bands, slot_of }
    }
}

/// The Main phase's actions for rows swept in `order`.
fn main_phase(order: &[usize], sources: &[Vec<usize>], deferred: &[bool]) -> Vec<Action> {
    let mut at = vec![usize::MAX; sources.len()];
    for (p, &j) in order.iter().enumerate() {
        at[j] = p;
    }
    // Rows whose update waits for a later row of the band, by that row's position.
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); order.len()];
    let mut fused = vec![false; sources.len()];
    for (p, &j) in order.iter().enumerate() {
        if deferred[j] {
            continue;
        }
        let last = sources[j].iter().map(|&s| at[s]).max().unwrap_or(0);
        if last <= p {
            fused[j] = true;
        } else {
            after[last].push(j);
        }
    }
    let mut main = Vec::with_capacity(order.len() + 8);
    for (p, &j) in order.iter().enumerate() {
        main.push(if fused[j] { Action::Fused(j) } else { Action::Bonds(j) });
        main.extend(after[p].iter().map(|&r| Action::Finalize(r)));
    }
    main
}

/// Gives each row of the band a buffer slot for as long as it is read; returns the slots
/// needed. Readers of row s: s itself and the rows it bonds to (its sources' lists name it).
fn assign_slots(
    plan: &Plan,
    main: &[Action],
    sources: &[Vec<usize>],
    deferred: &[bool],
    mut put: impl FnMut(usize, usize),
) -> usize {
    let n = plan.rows.len();
    let mut readers = vec![1usize; n]; // itself
    let mut late = vec![false; n]; // read after the barrier: kept to the end
    for j in 0..n {
        for &s in &sources[j] {
            if s != j {
                readers[s] += 1;
            }
            late[s] |= deferred[j];
        }
        late[j] |= deferred[j];
    }
    let (mut free, mut slots, mut slot) = (Vec::new(), 0, vec![usize::MAX; n]);
    let mut read = |r: usize, free: &mut Vec<usize>, slot: &[usize]| {
        for s in sources[r].iter().copied().chain((!sources[r].contains(&r)).then_some(r)) {
            readers[s] -= 1;
            if readers[s] == 0 && !late[s] && slot[s] != usize::MAX {
                free.push(slot[s]);
            }
        }
    };
    for a in main {
        match *a {
            Action::Bonds(j) | Action::Fused(j) => {
                let s = free.pop().unwrap_or_else(|| {
                    slots += 1;
                    slots - 1
                });
                slot[j] = s;
                put(j, s);
                if let Action::Fused(j) = *a {
                    read(j, &mut free, &slot);
                }
            }
            Action::Finalize(j) => read(j, &mut free, &slot),
        }
    }
    slots
}
