//! Cluster histories of the bundled many-cylinder scenarios (five, complete, arrested):
//! pairs before triplets, one final cluster, an exact arrest and what it needs.

mod common;

use cheerios::analysis::lone::analyze_run;
use cheerios::compute::Outcome;

/// five.toml (the paper's Fig. 3 gel): two pairs form before the first triplet, and the
/// run ends in one cluster (outcome complete).
#[test]
fn five_cylinders_pair_then_form_triplets_then_one_cluster() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario_path("five.toml"), dir.path(), &[]);
    let a = analyze_run(dir.path(), None).unwrap();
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

/// complete.toml and arrested.toml: the same physics (gel, friction model, coefficients),
/// only the starting positions differ, and both ends are reached exactly.
#[test]
fn complete_and_arrested_outcomes() {
    let complete = common::bundled("complete.toml", &[]);
    let arrested = common::bundled("arrested.toml", &[]);
    assert_eq!((&complete.gel, &complete.friction), (&arrested.gel, &arrested.friction), "same physics");

    let (_, report) = common::run_quietly(&complete);
    assert_eq!(report.outcome, Outcome::Complete);
    assert_eq!(report.cluster_count, 1);

    let (mut sim, report) = common::run_quietly(&arrested);
    assert_eq!(report.outcome, Outcome::Arrested, "{report:?}");
    // Some neighbours coalesced first: the final clusters have different sizes.
    let mut sizes = vec![0; report.cluster_count];
    report.clusters.iter().for_each(|&c| sizes[c] += 1);
    sizes.sort();
    assert!(sizes.len() > 1 && sizes.first() != sizes.last(), "cluster sizes {sizes:?}");
    // The state cannot change: every cylinder is held by static friction, with margin, and
    // 2000 more steps move no cylinder. A held cylinder's x is frozen up to the rounding of
    // the contact force it is handed (Rapier's contacts inside a cluster): measured 2.5e-12 over
    // the 2000 steps; a real creep at the rest speed 1e-9 would move 2e-8 in 20 time units, so
    // 1e-10 separates the two by two orders each way.
    let use_ = report.static_friction_use.expect("an arrest reports its use of static friction");
    assert!(use_ > 0.0 && use_ < 1.0, "static friction use {use_}");
    let x: Vec<f64> = sim.cylinder_states().iter().map(|s| s.pos.x).collect();
    for _ in 0..2000 {
        sim.step().unwrap();
        assert!(sim.records().iter().all(|r| r.held()), "a cylinder slipped at t = {}", sim.time());
    }
    for (i, s) in sim.cylinder_states().iter().enumerate() {
        assert!((s.pos.x - x[i]).abs() < 1e-10, "cylinder {i} moved by {:e}", s.pos.x - x[i]);
    }
}

/// The arrest is the attraction held by static friction: with the gel's attraction switched
/// off (weightless cylinders make no dent) or with the friction removed, arrested.toml does not
/// arrest. Both runs go to twice the time the real arrest takes.
#[test]
fn no_arrest_without_attraction_or_without_friction() {
    let arrest_time = common::run_quietly(&common::bundled("arrested.toml", &[])).1.outcome_time.unwrap();
    let duration = format!("run.duration={}", 2.0 * arrest_time);
    for change in ["cylinders.weight=0", "friction.mu_static=0"] {
        let extra: &[&str] = if change.contains("mu_static") { &["friction.mu_kinetic=0"] } else { &[] };
        let mut set = vec![change, duration.as_str()];
        set.extend(extra);
        let (_, report) = common::run_quietly(&common::bundled("arrested.toml", &set));
        assert_ne!(report.outcome, Outcome::Arrested, "{change}: {report:?}");
    }
}
