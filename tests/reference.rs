//! The independent reference: `scenarios/reference-lammps.toml` (pair.toml with the paper's soft
//! cylinder contact, no stop condition) against the LAMMPS trajectory of the same model in
//! `assets/reference/` (its README gives the set-up). What this checks and what it does not:
//! docs/validation.md.
//!
//! Gaps and heights are compared, not raw x: the LAMMPS lattice starts at x = 0, ours is
//! centred in [0, 100], 0.1533 further right. The run takes ~30 s (306,000 steps).

mod common;

use common::markers;

use std::path::Path;

struct RefRow {
    t: f64,
    gap: f64,
    y: [f64; 2],
}

fn reference() -> Vec<RefRow> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/reference/lammps-pair-gap10-soft.csv");
    let text = std::fs::read_to_string(&path).expect("the reference CSV is in the repository");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,gap,x1,x2,y1,y2"), "{}: unexpected header", path.display());
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            assert_eq!(v.len(), 6, "{}: bad row {l}", path.display());
            // The file's gap is the centre distance minus 2R; check it against its own columns.
            let d = ((v[3] - v[2]).powi(2) + (v[5] - v[4]).powi(2)).sqrt() - 6.0;
            assert!(
                (d - v[1]).abs() < 1e-9,
                "{}: row {l}: gap {} but centres give {d}",
                path.display(),
                v[1]
            );
            RefRow { t: v[0], gap: v[1], y: [v[4], v[5]] }
        })
        .collect()
}

#[test]
fn pair_with_soft_contact_follows_the_lammps_trajectory() {
    let reference = reference();
    let last = reference.last().unwrap().t;
    assert_eq!(last, 3060.0);
    let s = common::bundled("reference-lammps.toml", &[]);
    assert_eq!(s.run.duration, last, "the scenario must run to the reference's last time");
    let started = std::time::Instant::now();
    let (_, rec, _) = common::run(&s);
    let wall = started.elapsed().as_secs_f64();

    // Largest |ours - LAMMPS| of the gap over the trajectory, of the heights during the landing
    // transient (t <= 20) and after it, each with the time where it occurs.
    let (mut gap, mut y_landing, mut y_settled) = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0));
    let mut compared = 0;
    for r in &reference {
        let k = rec.t.iter().position(|&t| (t - r.t).abs() < 1e-6);
        let k = k.unwrap_or_else(|| panic!("no output at the reference time t = {}", r.t));
        let dg = (rec.gaps[k][0] - r.gap).abs();
        if dg > gap.0 {
            gap = (dg, r.t);
        }
        let dy = (0..2).map(|i| (rec.y[k][i] - r.y[i]).abs()).fold(0.0, f64::max);
        let worst = if r.t <= 20.0 { &mut y_landing } else { &mut y_settled };
        if dy > worst.0 {
            *worst = (dy, r.t);
        }
        compared += 1;
    }
    let final_gap = (rec.gaps.last().unwrap()[0] - reference.last().unwrap().gap).abs();
    eprintln!(
        "reference: {compared} times compared in {wall:.1} s; largest |gap difference| {:.2e} at t = {}, \
         final gap difference {final_gap:.2e}; largest |height difference| {:.2e} at t = {} (landing), \
         {:.2e} at t = {} (t > 20)",
        gap.0, gap.1, y_landing.0, y_landing.1, y_settled.0, y_settled.1
    );
    assert_eq!(compared, 307);

    // Tolerances. The two programs integrate the same equations differently: LAMMPS by
    // velocity Verlet with the viscous force -10 v as an ordinary force on every particle, tabulated
    // bonds (20,001 points); cheerios the beads by a leap-frog with centred damping, the cylinders
    // by Rapier's symplectic Euler with an explicit drag of the previous step's velocity. Both are
    // consistent, but the cylinders' drag differs by O(zeta dt) = 10 % in the decay rate of a
    // transient (the landing at t ~ 0.4, lasting 1/zeta = 0.1) while steady drift is exact in
    // both. Measured (this machine, this commit): the gap within 5.5e-6 at every time, the
    // largest at the end, where both pairs settle to rest gaps ~6e-6 apart (not isolated; the
    // tabulated bond of the LAMMPS run is a likely cause); heights within 3.25e-6 at t = 10 (what
    // is left of the landing in the gel's slow modes), 2.4e-7 at t = 20 and 1.3e-7 later.
    //
    // - Gap at every reference time: 1e-4, 18 times the measured difference. The gap closes at
    //   up to 5e-3 per time unit, so 1e-4 is a time shift of 0.02 (two steps) at the fastest: a
    //   change in the bond law, the coupling, the contact, the drag or the step order moves it
    //   by far more (halving the drag, for one, doubles the speed).
    // - Final gap (the pair at rest, held apart by the soft contact): 1e-3, as issue 7 asks;
    //   looser than the trajectory bound, which already implies it, and the precision to which
    //   the reference README quotes the rest gap (2.2132).
    // - Heights during the landing transient (t <= 20): 2e-5, six times the measured 3.25e-6:
    //   the O(zeta dt) transient difference above, decaying in the gel.
    // - Heights after it: 2e-6, fifteen times the measured 1.3e-7; the dents (0.03-0.04) are
    //   then the same to 5e-5 of themselves.
    assert!(gap.0 < 1e-4, "gap differs from LAMMPS by {:.3e} at t = {}", gap.0, gap.1);
    assert!(final_gap < 1e-3, "final gap differs from LAMMPS by {final_gap:.3e}");
    assert!(y_landing.0 < 2e-5, "height differs from LAMMPS by {:.3e} at t = {}", y_landing.0, y_landing.1);
    assert!(y_settled.0 < 2e-6, "height differs from LAMMPS by {:.3e} at t = {}", y_settled.0, y_settled.1);

    // The measured differences as docs/validation.md and the README print them.
    let values = [
        ("reference.gap_diff", gap.0),
        ("reference.gap_diff_t", gap.1),
        ("reference.final_gap_diff", final_gap),
        ("reference.final_gap", rec.gaps.last().unwrap()[0]),
        ("reference.y_landing_diff", y_landing.0),
        ("reference.y_landing_diff_t", y_landing.1),
        ("reference.y_settled_diff", y_settled.0),
    ];
    let values = values.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    markers::check(&values, &|k| k.starts_with("reference."), "cargo test --release --test reference");
}
