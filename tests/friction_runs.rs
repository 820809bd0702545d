//! Friction models inside the coupled simulation: power never positive over a run (for every
//! model, bead reactions included), exact arrest with static friction, per-cylinder overrides,
//! and bad friction input refused with the field named.

use cheerios::{Scenario, Simulation};
use std::path::Path;

/// Two cylinders 6 apart on a small gel (40 x 12, about 540 beads).
fn pair(extra: &str) -> Scenario {
    let text = format!(
        "[gel]\nwidth = 40.0\ndepth = 12.0\n[cylinders]\ncount = 2\ngap = 6.0\n[run]\nduration = 100.0\n{extra}"
    );
    Scenario::from_toml_str(&text, Path::new("test.toml"), Some("test"), &[]).unwrap()
}

fn with_model(model: &str, more: &[&str]) -> Scenario {
    let mut set: Vec<String> = vec![format!("friction.model={model}")];
    set.extend(more.iter().map(|s| s.to_string()));
    let text = "[gel]\nwidth = 40.0\ndepth = 12.0\n[cylinders]\ncount = 2\ngap = 6.0\n";
    Scenario::from_toml_str(text, Path::new("test.toml"), Some("test"), &set).unwrap()
}

#[test]
fn friction_power_is_never_positive_over_a_run() {
    let cases: [(&str, &[&str]); 6] = [
        ("viscous", &[]),
        ("coulomb", &["friction.mu_static=0.0004", "friction.mu_kinetic=0.0002"]),
        ("stribeck", &["friction.mu_static=0.0004", "friction.mu_kinetic=0.0002", "friction.zeta=1"]),
        ("power", &["friction.exponent=0.5", "friction.power_coefficient=0.3"]),
        ("interface", &[]),
        ("interface", &["friction.rolling=2"]),
    ];
    for (model, set) in cases {
        // dt = 0.005, half the default: see the energy balance below.
        let mut set: Vec<&str> = set.to_vec();
        set.push("run.dt=0.005");
        let mut sim = with_model(model, &set).simulation().unwrap();
        let mut dissipated = 0.0;
        sim.compute_forces().unwrap();
        let start = total_energy(&sim);
        for _ in 0..8000 {
            for (i, p) in sim.records().iter().map(|r| r.friction_power).enumerate() {
                // Each power is a sum of terms that are each <= 0 (a force against a velocity,
                // or -gamma w s^2 for a bead pair) evaluated in f64: only rounding of the
                // largest term, ~1e-16 of it, could show up as a positive value.
                assert!(p <= 1e-15, "{model}: cylinder {i} power {p} at t = {}", sim.time());
                dissipated -= p * sim.dt();
            }
            sim.advance().unwrap();
            sim.compute_forces().unwrap();
        }
        // Energy balance: what friction removed is part of what the system lost (the rest
        // went into the beads' own damping), so dissipated <= released; a friction power
        // reported with a wrong factor, or that is not the work of the applied force, breaks
        // it. The landing cylinders carry nearly all the released energy and friction acts
        // on them, so it must also be the main sink: more than half.
        // The balance needs dt below the default: the explicit gel-Rapier coupling gains
        // energy at the impact of a lightly damped landing, an error of first order in dt
        // (viscous, zeta = 1: friction removes 41.33 of the 37.17 released at dt = 0.01,
        // 36.39 at 0.005, 34.36 at 0.0025; with the default zeta = 10, 36.88 of 37.16 at
        // 0.01). docs/validation.md, "Energy balance at impact".
        let released = start - total_energy(&sim);
        assert!(released > 1.0, "{model}: the cylinders should land and release energy, released {released}");
        assert!(
            dissipated <= released,
            "{model} {set:?}: friction dissipated {dissipated}, more than the {released} released"
        );
        assert!(
            dissipated > 0.5 * released,
            "{model} {set:?}: friction dissipated only {dissipated} of {released}"
        );
    }
}

/// Bonds, coupling, gel kinetic energy, and each cylinder's weight potential and kinetic energy
/// (translation, and rotation of a uniform disk, I = m R^2 / 2, as Rapier's ball collider has).
fn total_energy(sim: &Simulation) -> f64 {
    let cylinders: f64 = (0..sim.cylinder_count())
        .map(|i| {
            let st = sim.state().bodies().state(i);
            let c = &sim.cylinders()[i];
            c.weight * st.pos.y
                + 0.5 * c.mass * st.vel.length_squared()
                + 0.25 * c.mass * c.radius * c.radius * st.omega * st.omega
        })
        .sum();
    sim.energies().gel() + sim.energies().get("coupling") + sim.gel().kinetic_energy() + cylinders
}

#[test]
fn static_friction_arrests_exactly() {
    // mu_s N = 0.002 * 31 = 0.06 is far above the gel's pull at gap 6 (about 0.02), so the
    // cylinders settle and stick: x velocities exactly zero, positions frozen to the bit.
    let s = with_model(
        "coulomb",
        &[
            "friction.mu_static=0.002",
            "friction.mu_kinetic=0.001",
            "run.stop_when=decided",
            "run.duration=500",
        ],
    );
    let mut sim = s.simulation().unwrap();
    let report = sim.run(&s.run_plan(), &mut [], &mut |_| {}).unwrap();
    assert_eq!(report.outcome, cheerios::compute::Outcome::Arrested);
    let x: Vec<f64> = sim.cylinder_states().iter().map(|s| s.pos.x).collect();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    for (i, s) in sim.cylinder_states().iter().enumerate() {
        assert_eq!(s.vel.x, 0.0, "cylinder {i}");
        assert_eq!(s.pos.x, x[i], "cylinder {i} crept");
        assert!(sim.records()[i].held());
    }
    // The same pair with viscous drag is still moving at that time: its arrest is not exact.
    let mut viscous = pair("").simulation().unwrap();
    for _ in 0..5000 {
        viscous.step().unwrap();
    }
    assert!(viscous.cylinder_states()[0].vel.x.abs() > 1e-5);
}

#[test]
fn per_cylinder_friction_overrides_the_table() {
    // Cylinder 0 sticks (coulomb, high mu_s); cylinder 1 keeps the viscous default and moves
    // towards it.
    let text = "[gel]\nwidth = 40.0\ndepth = 12.0\n\
        [[cylinders.list]]\nx = 14.5\nfriction = { model = \"coulomb\", mu_static = 0.01, mu_kinetic = 0.005 }\n\
        [[cylinders.list]]\nx = 25.5\n";
    let s = Scenario::from_toml_str(text, Path::new("t.toml"), None, &[]).unwrap();
    // The resolved scenario keeps the override in full and reads back to the same cylinders.
    let resolved = s.resolved();
    let back = Scenario::from_toml_str(&resolved.to_toml(), Path::new("r.toml"), None, &[]).unwrap();
    assert_eq!(back.cylinder_specs(), s.cylinder_specs());
    assert!(resolved.cylinders.list[1].friction.is_none());
    let mut sim = s.simulation().unwrap();
    for _ in 0..3000 {
        sim.step().unwrap();
    }
    let x0 = sim.cylinder_states()[0].pos.x;
    let x1 = sim.cylinder_states()[1].pos.x;
    for _ in 0..3000 {
        sim.step().unwrap();
    }
    let st = sim.cylinder_states();
    assert_eq!(st[0].pos.x, x0, "the coulomb cylinder moved");
    assert!(x1 - st[1].pos.x > 1e-3, "the viscous cylinder did not approach: {} -> {}", x1, st[1].pos.x);
}

fn error_of(text: &str, set: &[&str]) -> String {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match Scenario::from_toml_str(text, Path::new("bad.toml"), None, &set) {
        Ok(_) => panic!("accepted: {text} {set:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_friction_input_names_the_file_and_field() {
    let base = "[cylinders]\ncount = 1\n";
    let e = error_of(base, &["friction.model=sticky"]);
    assert!(e.contains("bad.toml") && e.contains("friction.model") && e.contains("sticky"), "{e}");
    let e = error_of(base, &["friction.mu_static=0.01", "friction.mu_kinetic=0.02"]);
    assert!(e.contains("friction.mu_kinetic") && e.contains("must not exceed"), "{e}");
    let e = error_of(base, &["friction.zeta=-1"]);
    assert!(e.contains("friction.zeta") && e.contains(">= 0"), "{e}");
    let e = error_of(base, &["friction.model=interface", "friction.gamma=50"]);
    assert!(e.contains("friction.gamma") && e.contains("unstable"), "{e}");
    let e = error_of(base, &["friction.stribeck_speed=0"]);
    assert!(e.contains("friction.stribeck_speed"), "{e}");
    let list = "[[cylinders.list]]\nx = 50.0\nfriction = { rolling = -2.0 }\n";
    let e = error_of(list, &[]);
    assert!(e.contains("cylinders.list[0].friction.rolling"), "{e}");
    let list = "[[cylinders.list]]\nx = 50.0\nfriction = { mu = 1.0 }\n";
    let e = error_of(list, &[]);
    assert!(e.contains("cylinders.list[0].friction") && e.contains("mu"), "{e}");
}

/// A list entry without a friction table of its own reads `[friction]` with its own mass: the
/// drag's stability (zeta dt / m < 2) is checked against that mass, not only the default's.
#[test]
fn a_light_list_cylinder_is_checked_against_the_shared_drag() {
    // zeta dt / m = 150 * 0.01 / 1 = 1.5 at the default mass 1: stable.
    let two = |mass: f64| {
        format!(
            "[run]\ndt = 0.01\n[friction]\nzeta = 150.0\n[[cylinders.list]]\nx = 40.0\n\
             [[cylinders.list]]\nx = 80.0\nmass = {mass:?}\n"
        )
    };
    let ok = two(2.0);
    Scenario::from_toml_str(&ok, Path::new("ok.toml"), None, &[]).unwrap_or_else(|e| panic!("{e}"));
    // 150 * 0.01 / 0.5 = 3: unstable on the second cylinder, whose bound is 2 * 0.5 / 0.01 = 100.
    let e = error_of(&two(0.5), &[]);
    assert!(e.contains("friction.zeta") && e.contains("cylinders.list[1]") && e.contains("mass 0.5"), "{e}");
    assert!(e.contains("zeta < 100"), "{e}");
}

#[test]
fn cli_refuses_a_bad_friction_model_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, "[cylinders]\ncount = 1\n[friction]\nmodel = \"glue\"\n").unwrap();
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_cheerios")).arg("check").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("friction.model") && err.contains("s.toml"), "{err}");
}

/// Held while the dents form, then released: returns the simulation right after release.
fn released_pair(mu_static: f64) -> Simulation {
    let s = with_model(
        "coulomb",
        &[&format!("friction.mu_static={mu_static}"), "friction.mu_kinetic=0", "cylinders.release_time=20"],
    );
    let mut sim = s.simulation().unwrap();
    while !sim.released() {
        sim.step().unwrap();
    }
    sim
}

#[test]
fn the_gel_pull_at_release_is_the_exact_stick_threshold() {
    // The state at release does not depend on mu_s (x is held until then), so the pull F and
    // the load N seen at the first free step are the same in every run below.
    let mut probe = released_pair(0.01);
    probe.compute_forces().unwrap();
    let (pull, load) = (probe.records()[0].gel_force.x, probe.records()[0].gel_force.y);
    assert!(pull > 1e-3 && load > 30.0, "pull {pull}, load {load}");
    let threshold = pull.abs() / load;
    let x_after = |mu: f64| {
        let mut sim = released_pair(mu);
        let x0 = sim.cylinder_states()[0].pos.x;
        for _ in 0..1000 {
            sim.step().unwrap();
        }
        sim.cylinder_states()[0].pos.x - x0
    };
    // 0.1 % above the threshold: held exactly; 0.1 % below: it slides towards its neighbour.
    assert_eq!(x_after(threshold * 1.001), 0.0);
    assert!(x_after(threshold * 0.999) * pull > 1e-4);
}
