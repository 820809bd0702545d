//! Dynamics against analytic results (the leap-frog's energy conservation is a unit test of
//! `integrate::leapfrog`): the drift speed F/zeta of
//! a Rapier cylinder (and no sleeping while it creeps), a settled cylinder's mirror-symmetric
//! dent, and two cylinders coalescing.

mod common;

use common::{bundled, run, scenario};

/// A cylinder far above the gel falls under its weight W with drag zeta: after the transient
/// (time scale m/zeta = 0.1) it moves at exactly W/zeta. Rapier's own linear_damping would give
/// W/zeta + (W/m) dt (N+1)/(2N), 6 % too fast: this guards that pitfall.
#[test]
fn cylinder_drifts_at_force_over_drag() {
    let s = scenario(
        "[cylinders]\ncount = 1\nheight = 200.0\n[run]\nduration = 10.0\n[output]\ninterval = 1.0\n",
    );
    let (sim, rec, _) = run(&s);
    let w = sim.cylinders()[0].weight;
    let v = sim.state().bodies().state(0).vel.y;
    assert!((v + w / 10.0).abs() < 1e-9 * w, "drift {v} vs -W/zeta = {}", -w / 10.0);
    // Positions advance at that speed between outputs (not only the stored velocity).
    let dy = rec.y[10][0] - rec.y[9][0];
    assert!((dy + w / 10.0).abs() < 1e-6 * w, "moved {dy} in one time unit");
}

/// Creeping at 1e-4 (far below Rapier's sleep threshold of 0.05 for 0.5 s), a cylinder must
/// keep moving: a sleeping body would stop and fake an arrest.
#[test]
fn creeping_cylinder_never_sleeps() {
    let s = scenario(
        "[cylinders]\ncount = 1\nheight = 200.0\nweight = 1e-3\n[run]\nduration = 100.0\n[output]\ninterval = 10.0\n",
    );
    let (sim, rec, _) = run(&s);
    let v = sim.state().bodies().state(0).vel.y;
    assert!((v + 1e-4).abs() < 1e-12, "speed {v}, expected -1e-4");
    let moved = rec.y[0][0] - rec.y.last().unwrap()[0];
    // 100 time units at 1e-4, less the 0.1-unit start-up transient.
    assert!((moved - 1e-2).abs() < 2e-5, "moved {moved}, expected 1e-2");
}

/// One cylinder at the mirror line of the gel: the settled dent points down, is deepest under
/// the cylinder, decays away from it, and is mirror-symmetric (to rounding) about it.
#[test]
fn single_cylinder_dent_is_symmetric_and_downward() {
    let s = bundled("single.toml", &["run.duration=60"]);
    let (sim, _, _) = run(&s);
    let xc = sim.state().bodies().state(0).pos.x;
    assert!((xc - 0.5 * s.gel.width).abs() < 1e-9, "cylinder drifted off the mirror line: x = {xc}");
    let profile = cheerios::compute::surface_profile(sim.gel());
    let deepest = profile.iter().map(|p| p.xi).fold(f64::INFINITY, f64::min);
    let n = profile.len();
    let centre = profile.iter().min_by(|a, b| (a.x - xc).abs().total_cmp(&(b.x - xc).abs())).unwrap();
    assert!(
        deepest < 0.0 && (centre.xi - deepest).abs() < 1e-12,
        "the dent is not deepest under the cylinder"
    );
    for i in 0..n / 2 {
        let (l, r) = (profile[i], profile[n - 1 - i]);
        assert!(((l.x - xc) + (r.x - xc)).abs() < 1e-9, "surface beads are not mirror pairs");
        // Rounding in ~1e4 steps of sums of order K * 1e-2: far below 1e-8 of the dent depth.
        assert!(
            (l.xi - r.xi).abs() < 1e-8 * deepest.abs(),
            "asymmetric at x = {}: {} vs {}",
            l.x,
            l.xi,
            r.xi
        );
    }
    // Decays monotonically from the cylinder out to 20 units (before the far-field ripple).
    let right: Vec<_> = profile.iter().filter(|p| p.x >= xc && p.x < xc + 20.0).collect();
    assert!(right.windows(2).all(|w| w[1].xi > w[0].xi), "the dent does not decay away from the cylinder");
}

/// Two cylinders 10 apart on the default gel (pair.toml) coalesce into one cluster; once both
/// have landed the gap only shrinks, and they never overlap by more than Rapier's contact
/// compliance (overlap = F / (m_eff (2 pi 30 Hz)^2) ~ 1e-5 for these forces; 1e-3 allowed).
#[test]
fn pair_coalesces_with_a_monotonically_shrinking_gap() {
    let s = bundled("pair.toml", &[]);
    let (_, rec, report) = run(&s);
    assert_eq!(report.cluster_count, 1, "the pair did not coalesce by t = {}", report.simulated_time);
    let landed = rec.t.iter().position(|&t| t >= 5.0).unwrap();
    let gaps: Vec<f64> = rec.gaps.iter().map(|g| g[0]).collect();
    for w in gaps[landed..].windows(2) {
        assert!(w[1] <= w[0] + 1e-12, "the gap grew from {} to {}", w[0], w[1]);
    }
    let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(min_gap > -1e-3, "overlap {min_gap}");
    // They start exactly 10 apart and the pull (~1e-3 per cylinder at this gap) moves them by
    // well under 0.03 while they land (measured 7.5e-3 by t = 5).
    assert!(gaps[landed] < 10.0 && gaps[landed] > 9.97, "they should start 10 apart, gap {}", gaps[landed]);
    // The run stops at the first output time at which the pair is one cluster, so the gap just
    // before is still open and the last one closed.
    let n = gaps.len();
    assert!(
        gaps[n - 1] < s.cluster_gap() && gaps[n - 2] >= s.cluster_gap(),
        "stopped at the wrong time: {:?}",
        &gaps[n - 2..]
    );
    // Regression pin (not an independent value): the contact time README.md states,
    // pair.contact_time, itself checked against a fresh run by tests/docs_numbers.rs; the
    // independent check of the dynamics is tests/reference.rs against LAMMPS.
    let pinned = 2185.0;
    assert!((report.simulated_time / pinned - 1.0).abs() < 0.01, "contact at t = {}", report.simulated_time);
}

/// `cylinders.release_time` holds x exactly while the cylinders settle, then lets them go.
#[test]
fn held_cylinders_keep_x_until_release() {
    let s = scenario(
        "[gel]\nwidth = 40.0\ndepth = 12.0\n[cylinders]\ncount = 2\ngap = 4.0\nrelease_time = 10.0\n\
         [run]\nduration = 30.0\n[output]\ninterval = 1.0\n",
    );
    let (_, rec, _) = run(&s);
    let x0 = rec.x[0].clone();
    for (t, x) in rec.t.iter().zip(&rec.x) {
        if *t <= 10.0 {
            assert_eq!(x, &x0, "x moved while held, at t = {t}");
        }
    }
    assert!(rec.y[10][0] < rec.y[0][0] - 0.5, "the cylinders did not settle while held");
    let last = rec.x.last().unwrap();
    assert!(last[1] - last[0] < x0[1] - x0[0] - 1e-3, "after release the pair did not approach");
}

/// With damping on both sides, the total energy (bonds + coupling + the cylinders' weight
/// potential + kinetic) is a Lyapunov function: it may only fall. A sign error in the force
/// exchange between the gel and Rapier would make it rise. Checked every 0.1 time units while
/// two cylinders land and start to attract; the tolerance is the O(dt^2) discretisation error
/// of the energy (none is seen: see the assertion).
#[test]
fn damped_total_energy_never_rises() {
    let s = scenario("[gel]\nwidth = 50.0\ndepth = 15.0\n[cylinders]\ncount = 2\ngap = 4.0\n");
    let mut sim = s.simulation().unwrap();
    let total = |sim: &cheerios::Simulation| {
        let cyl: f64 = (0..sim.cylinder_count())
            .map(|i| {
                let st = sim.state().bodies().state(i);
                let c = &sim.cylinders()[i];
                c.weight * st.pos.y + 0.5 * c.mass * st.vel.length_squared()
            })
            .sum();
        sim.energies().gel() + sim.energies().get("coupling") + sim.gel().kinetic_energy() + cyl
    };
    let mut series = Vec::new();
    for step in 0..3000 {
        sim.compute_forces().unwrap();
        if step % 10 == 0 {
            series.push(total(&sim));
        }
        sim.advance().unwrap();
    }
    let released = series[0] - series.last().unwrap();
    assert!(released > 1.0, "the cylinders should land and release energy, released {released}");
    let worst_rise = series.windows(2).map(|w| w[1] - w[0]).fold(f64::NEG_INFINITY, f64::max);
    // Measured: it falls in every 0.1-unit interval, by at least 1.2e-5 (3e-7 of the energy
    // released); rounding of energies of size ~1e2 is ~1e-14. So any rise at all is a defect.
    assert!(worst_rise < 0.0, "energy rose by {worst_rise} (released {released})");
}

/// Periodic walls: two cylinders facing each other across the seam attract through it, meet
/// there as one cluster, and Rapier keeps them apart (the ghost colliders one period away).
#[test]
fn periodic_pair_coalesces_across_the_seam_without_overlap() {
    let s = scenario(
        "[gel]\nwidth = 40.0\ndepth = 12.0\nwalls = \"periodic\"\n\
         [[cylinders.list]]\nx = 3.0\n[[cylinders.list]]\nx = 35.0\n\
         [run]\nduration = 1500.0\nstop_when = \"coalesced\"\n[output]\ninterval = 1.0\n",
    );
    let (sim, rec, report) = run(&s);
    let period = sim.gel().period().unwrap();
    assert_eq!(report.cluster_count, 1, "no coalescence by t = {}", report.simulated_time);
    // Gaps: [inner gap, gap across the seam]; the seam gap is the one that closed.
    let first = &rec.gaps[5];
    let last = rec.gaps.last().unwrap();
    assert!(first[1] < first[0], "the seam gap {} should be the smaller one", first[1]);
    assert!(last[1] < s.cluster_gap() && last[0] > 10.0, "closed the wrong gap: {last:?}");
    let min_seam = rec.gaps.iter().map(|g| g[1]).fold(f64::INFINITY, f64::min);
    assert!(min_seam > -1e-3, "overlap across the seam: {min_seam}");
    assert!(rec.x.iter().flatten().all(|&x| (0.0..period).contains(&x)), "a centre left [0, period)");
}

/// `prestressed`: built at a = L, every bond is pulled by the r^-6 term, so the free gel sags;
/// it is relaxed alone before loading (to the tolerance), and that relaxed gel, not the
/// lattice, is the reference of xi. docs/model.md: the sag is larger than a cylinder's dent.
#[test]
fn prestressed_gel_is_relaxed_before_loading_and_is_the_reference() {
    let s = bundled("single.toml", &["gel.prestressed=true", "run.duration=1"]);
    let sim = s.simulation().unwrap();
    assert!(sim.relaxation().converged && sim.relaxation().steps > 0, "{:?}", sim.relaxation());
    assert!(sim.relaxation().residual_force < s.gel.relax_tolerance);
    assert_eq!(sim.gel().lattice().spacing, 1.0);
    let mid = sim.gel().surface()[sim.gel().surface().len() / 2];
    let sag = sim.gel().lattice().top_y - sim.gel().reference_position(mid).y;
    // Analytic sag: the side walls hold every row at the spacing L, so only the slanted bonds
    // relax, each to its rest length r0 of the bond law, and each of the rows above the pinned
    // one drops from L sqrt(3)/2 to sqrt(r0^2 - L^2/4). What this neglects (the rows next to
    // the walls, the second-neighbour r^-6 pull) is below 1 % of it (measured 0.4 %).
    let (l, r0) = (1.0, cheerios::force::bond::rest_length(s.gel.stiffness, 1.0, 1.0).unwrap());
    let row = l * 3f64.sqrt() / 2.0;
    let rows = (sim.gel().lattice().top_y / row).round();
    let predicted = rows * (row - (r0 * r0 - l * l / 4.0).sqrt());
    assert!((sag / predicted - 1.0).abs() < 0.01, "sag {sag}, analytic {predicted}");
    assert!(sag > 0.03, "the pre-stressed surface should sag more than a dent (~0.028), sagged {sag}");
    assert!(
        sim.gel().positions().zip(sim.gel().reference_positions()).all(|(p, r)| p == r),
        "the reference is not the relaxed gel"
    );
}
