//! Cluster histories of the bundled many-cylinder scenarios (five, complete, arrested):
//! pairs before triplets, one final cluster, arrest.

#[path = "analysis_common.rs"]
mod common;

use cheerios::analysis::run_data::RunData;
use cheerios::analysis::{analyze, ReferenceSource};

/// five.toml (the paper's Fig. 3 gel): two pairs form before the first triplet, and the
/// run ends in one cluster (outcome complete).
#[test]
fn five_cylinders_pair_then_form_triplets_then_one_cluster() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario("five.toml"), dir.path(), &[]);
    let a = analyze(dir.path(), ReferenceSource::Simulate).unwrap();
    let h = a.clusters.as_ref().unwrap();
    assert!(h.pairs_before_triplets, "{:?}", h.events);
    let first_triplet = h.events.iter().find(|e| e.size >= 3).map(|e| e.t).expect("a triplet forms");
    let pairs_before = h.events.iter().filter(|e| e.size == 2 && e.t < first_triplet).count();
    assert!(pairs_before >= 2, "{:?}", h.events);
    assert_eq!(h.final_clusters, 1);
    assert_eq!(a.outcome.as_deref(), Some("complete"));
    // Fig. 3's squeezed coordinate: the final cluster collapses onto one line, within the
    // contact tolerance (0.05) for each of the 4 contacts.
    let last = &h.spacetime.last().unwrap().1;
    let hi = last.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let lo = last.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(hi - lo < 4.0 * 0.05, "spread {}", hi - lo);
}

/// complete.toml ends in one cluster; arrested.toml ends with more than one and
/// every cylinder slower than the arrest speed at the end.
#[test]
fn complete_and_arrested_outcomes() {
    let dir = tempfile::tempdir().unwrap();
    let complete = dir.path().join("complete");
    common::run_into(&common::scenario("complete.toml"), &complete, &[]);
    let a = analyze(&complete, ReferenceSource::Simulate).unwrap();
    assert_eq!(a.clusters.as_ref().unwrap().final_clusters, 1);
    assert_eq!(a.outcome.as_deref(), Some("complete"));

    let arrested = dir.path().join("arrested");
    common::run_into(&common::scenario("arrested.toml"), &arrested, &[]);
    let a = analyze(&arrested, ReferenceSource::Simulate).unwrap();
    assert!(a.clusters.as_ref().unwrap().final_clusters > 1);
    assert_eq!(a.outcome.as_deref(), Some("arrested"));
    let data = RunData::read(&arrested).unwrap();
    let speed = data.scenario.run.arrest_speed;
    for r in &data.last_cylinders().rows {
        assert!(r.vx.hypot(r.vy) < speed, "cylinder {} at {}", r.id, r.vx.hypot(r.vy));
    }
}
