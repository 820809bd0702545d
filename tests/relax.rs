//! FIRE relaxation against damped dynamics: both must reach the same loaded equilibrium (the
//! same surface profile and cylinder height), FIRE in far fewer force evaluations, and the
//! relaxed state must write a run folder that the analysis reads like any other.

mod common;

use cheerios::analysis::lone::analyze_run;
use cheerios::compute::surface_profile;
use cheerios::io::RunFolder;
use cheerios::ops::write_relaxed;
use cheerios::relax::{relax, RelaxOptions};
use cheerios::{Scenario, Simulation};
use std::path::Path;

/// A small gel (W = 40, H = 16: 800 beads instead of 4,724, so the dynamics reaches its
/// equilibrium in seconds) with one default cylinder.
fn small_single() -> Scenario {
    Scenario::from_toml_str(
        "[gel]\nwidth = 40.0\ndepth = 16.0\n[cylinders]\ncount = 1\n[run]\nduration = 200.0\n",
        Path::new("small-single.toml"),
        Some("small-single"),
        &[],
    )
    .unwrap()
}

fn max_rel_diff(a: &Simulation, b: &Simulation) -> f64 {
    let (pa, pb) = (surface_profile(a.gel()), surface_profile(b.gel()));
    let scale = pa.iter().map(|p| p.xi.abs()).fold(0.0, f64::max);
    pa.iter().zip(&pb).map(|(p, q)| (p.xi - q.xi).abs()).fold(0.0, f64::max) / scale
}

/// Same profile on the default gel (single.toml): max |xi_FIRE - xi_dyn| / max |xi| < 1e-5
/// once the dynamics has settled (after 100 time units its profile no longer changes at 1e-9;
/// FIRE stops at forces below 1e-8, a displacement of order 1e-8 / K against a dent of 0.03),
/// and cylinder heights agree to 1e-6. FIRE needs fewer than a third of the steps the dynamics
/// needs to come within the same 1e-5 (counted, not timed): the paper's b = 10 overdamps the
/// gel's slowest modes, which FIRE's inertia crosses quickly. On a shallow gel (H = 16) the
/// slow modes are stiff and the two take about as many steps, so the test uses the default.
#[test]
fn fire_reaches_the_damped_dynamics_equilibrium_in_fewer_steps() {
    let s = Scenario::load(&common::scenario_path("single.toml"), &[]).unwrap();
    let mut fire = s.simulation().unwrap();
    let report = relax(&mut fire, RelaxOptions { force_tolerance: 1e-8, max_steps: 200_000 }).unwrap();
    assert!(report.converged, "{report:?}");

    let mut dynamics = s.simulation().unwrap();
    let mut reached = None;
    while dynamics.time() < s.run.duration {
        for _ in 0..100 {
            dynamics.step().unwrap();
        }
        if reached.is_none() && max_rel_diff(&fire, &dynamics) < 1e-5 {
            reached = Some(dynamics.step_count());
        }
    }
    let diff = max_rel_diff(&fire, &dynamics);
    assert!(diff < 1e-5, "profiles differ by {diff:e} of the dent");
    let (yf, yd) = (fire.state().bodies().state(0).pos.y, dynamics.state().bodies().state(0).pos.y);
    assert!((yf - yd).abs() < 1e-6, "cylinder heights {yf} vs {yd}");
    let reached = reached.expect("the dynamics came within 1e-5");
    eprintln!("FIRE {} steps, dynamics {reached} steps to 1e-5; final difference {diff:e}", report.steps);
    assert!(3 * report.steps < reached, "FIRE {} steps, dynamics {reached}", report.steps);
}

/// The relaxed folder has the files of `run` and analyses to the same fit as the dynamics.
#[test]
fn relaxed_run_folder_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let s = small_single();
    let mut sim = s.simulation().unwrap();
    let report = relax(&mut sim, RelaxOptions::default()).unwrap();
    let folder = RunFolder::create(&dir.path().join("relaxed"), false).unwrap();
    write_relaxed(&s, &sim, &folder, &report).unwrap();
    for f in ["scenario.toml", "cylinders.csv", "surface.csv", "summary.json"] {
        assert!(folder.dir.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["relax"]["converged"], true);
    let a = analyze_run(&folder.dir, None).unwrap();
    // As tests/analysis.rs demands of the dynamics: the FIRE profile is exponential over the
    // window to 1 - R^2 < 1e-3 (the two solvers minimise one energy).
    assert!(1.0 - a.reference.profile.fit.r_squared < 1e-3, "R^2 = {}", a.reference.profile.fit.r_squared);
    // The CLI writes the same kind of folder.
    let out = dir.path().join("cli");
    let (code, _, err) = common::cheerios(&[
        "relax",
        common::scenario_path("single.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "gel.width=40",
        "--set",
        "gel.depth=16",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let b = analyze_run(&out, None).unwrap();
    let (la, lb) = (a.reference.profile.fit.decay_length, b.reference.profile.fit.decay_length);
    assert!((la - lb).abs() < 1e-4 * la, "Lc {la} vs {lb}");
}
