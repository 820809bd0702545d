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
    /// The bands `threads` threads get: one per thread, at most one per key (`new`, through
    /// `bands::partition`). Asked before every step of a tuned kernel, so it allocates nothing.
    pub(crate) fn bands_for(plan: &Plan, threads: usize) -> usize {
        bands::band_count(Self::keys(plan), threads)
    }

    /// What bands are cut by: a 3D slab's rows by their place in a layer, a 2D gel's by layer.
    fn keys(plan: &Plan) -> usize {
        if plan.max_layer_rows > 1 {
            plan.max_layer_rows
        } else {
            plan.layers.len()
        }
    }

    pub(crate) fn new(plan: &Plan, threads: usize) -> Schedule {
        let n = plan.rows.len();
        let k = rows_in_layer(plan);
        let layered = plan.max_layer_rows > 1;
        let key = |j: usize| if layered { k[j] } else { plan.rows[j].layer };
        let parts = bands::partition(Self::keys(plan), threads);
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
            band.slots = assign_slots(plan, &band.main, &sources, |j, slot| slot_of[j] = (b, slot));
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
/// A reader after the barrier (a deferred row, here or in another band) never reads during
/// the Main phase, so its source's count stays above zero and the slot is kept.
fn assign_slots(
    plan: &Plan,
    main: &[Action],
    sources: &[Vec<usize>],
    mut put: impl FnMut(usize, usize),
) -> usize {
    let n = plan.rows.len();
    let mut readers = vec![1usize; n]; // itself
    for (j, src) in sources.iter().enumerate() {
        for &s in src {
            if s != j {
                readers[s] += 1;
            }
        }
    }
    let (mut free, mut slots, mut slot) = (Vec::new(), 0, vec![usize::MAX; n]);
    let mut read = |r: usize, free: &mut Vec<usize>, slot: &[usize]| {
        for s in sources[r].iter().copied().chain((!sources[r].contains(&r)).then_some(r)) {
            readers[s] -= 1;
            if readers[s] == 0 && slot[s] != usize::MAX {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gel::fcc::build_fcc;
    use crate::gel::lattice::build;
    use crate::gel::{LatticeKind, Walls};

    fn plans() -> Vec<Plan> {
        let mut out = Vec::new();
        for walls in [Walls::Pinned, Walls::Periodic] {
            out.push(Plan::new(&build(LatticeKind::Triangular, 1.0, 13.0, 9.0, walls)).unwrap());
            out.push(Plan::new(&build(LatticeKind::Square, 1.0, 11.0, 6.0, walls)).unwrap());
            for wz in [Walls::Pinned, Walls::Periodic] {
                out.push(Plan::fcc(&build_fcc(1.0, 9.0, 3.0, 7.0, walls, wz).unwrap()).unwrap());
            }
        }
        out
    }

    /// The schedule's contract on 2D lattices and FCC slabs, walled and periodic, on 1 to 4
    /// bands: every row's bonds once and its update once; an update only after every source
    /// in its band has its bonds, after the barrier exactly when a source is in another band;
    /// a buffer slot handed to a new row only once every reader of its last row is done, and
    /// never while a later phase still reads it.
    #[test]
    fn every_update_follows_its_sources_and_no_live_buffer_is_reused() {
        for plan in plans() {
            for threads in 1..=4 {
                let s = Schedule::new(&plan, threads);
                let n = plan.rows.len();
                let sources = |j: usize| plan.rows[j].incoming[..plan.rows[j].n_in].iter().map(|i| i.row);
                let band = |j: usize| s.slot_of[j].0;
                let (mut bonds, mut updates) = (vec![0; n], vec![0; n]);
                let mut late = vec![false; n];
                for (b, bs) in s.bands.iter().enumerate() {
                    for &j in &bs.deferred {
                        assert_eq!(band(j), b);
                        assert!(sources(j).any(|r| band(r) != b), "row {j} waits for no other band");
                        updates[j] += 1;
                        late[j] = true;
                        sources(j).for_each(|r| late[r] = true);
                    }
                }
                for (b, bs) in s.bands.iter().enumerate() {
                    let mut done = vec![false; n]; // bonds computed so far in this band
                    let mut owner: Vec<Option<usize>> = vec![None; bs.slots];
                    let mut finalized = vec![false; n];
                    for a in &bs.main {
                        let (j, bonds_now, update_now) = match *a {
                            Action::Bonds(j) => (j, true, false),
                            Action::Fused(j) => (j, true, true),
                            Action::Finalize(j) => (j, false, true),
                        };
                        if bonds_now {
                            bonds[j] += 1;
                            done[j] = true;
                            let slot = s.slot_of[j].1;
                            if let Some(o) = owner[slot] {
                                // Every reader of o (o itself and the rows it bonds to) is done.
                                assert!(!late[o], "slot of row {o}, read after the barrier, reused");
                                let readers = (0..n).filter(|&r| r == o || sources(r).any(|x| x == o));
                                for r in readers {
                                    assert!(
                                        finalized[r],
                                        "row {j} takes row {o}'s slot before row {r} read it"
                                    );
                                }
                            }
                            owner[slot] = Some(j);
                        }
                        if update_now {
                            assert!(sources(j).all(|r| band(r) == b && done[r]), "row {j} updated too early");
                            updates[j] += 1;
                            finalized[j] = true;
                        }
                    }
                }
                assert!(bonds.iter().all(|&c| c == 1) && updates.iter().all(|&c| c == 1));
            }
        }
    }
}
