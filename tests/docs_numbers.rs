//! Numbers in README.md and docs/*.md that come from runs are checked against fresh runs, so
//! they cannot go stale. Each is marked in the Markdown source with invisible comments,
//! `<!--m:KEY-->10.10<!--/m-->`, and compared at the precision it is printed with
//! (`tests/common/markers.rs`). When a change moves them on purpose,
//!
//!     CHEERIOS_BLESS=1 cargo test --release --test docs_numbers
//!
//! rewrites them in place (review the diff). Keys are computed here:
//!
//! - the default test runs single.toml, pair.toml and five.toml (each analysed as `cheerios
//!   analyze` does), the FIRE checks, a pre-stressed, a periodic and a 300-wide gel (~40 s);
//! - `sens.*`, the sensitivity table of `cheerios reproduce` (25 runs, 4-9 min on a shared
//!   2-core machine), only with `-- --ignored` (CI runs it; bless it with the same variable
//!   and `-- --ignored`);
//! - `fpair.*` and `ffive.*`, the Coulomb sweeps of docs/friction.md (85 runs, ~20 s), only
//!   with `-- --ignored`;
//! - `reference.*` by `tests/reference.rs` (the LAMMPS comparison), `sphere3d.*` by
//!   `tests/reference_3d.rs` (the 3D spheres), `limit2d.*` by `tests/two_d_limit.rs` (the 2D
//!   limit of a rod).

mod common;

use cheerios::analysis::lone::analyze_run;
use cheerios::analysis::Analysis;
use cheerios::compute::surface_profile;
use cheerios::io::RunFolder;
use cheerios::ops::write_relaxed;
use cheerios::relax::{relax, RelaxOptions};
use cheerios::report::sensitivity::VARIANTS;
use cheerios::report::{run_study, ReproduceOptions};
use cheerios::sweep::{self, Axis};
use cheerios::{Scenario, Simulation};
use common::markers::{self, format_like};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

type Values = BTreeMap<String, f64>;

fn load(file: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(&common::scenario_path(file), &sets).expect("a bundled scenario loads")
}

/// Runs a scenario into `dir` as `cheerios run` does, and analyses it as `cheerios analyze`
/// does (a many-cylinder run settles its own lone reference).
fn run_and_analyze(s: &Scenario, dir: &Path) -> (Simulation, Analysis) {
    let mut sim = s.simulation().expect("the scenario builds");
    let folder = RunFolder::create(dir, true).unwrap();
    cheerios::ops::execute(&folder, s, &mut sim, &Default::default(), &mut [], &mut |_| {})
        .expect("the run finishes");
    let a = analyze_run(dir, None).expect("the run folder analyses");
    (sim, a)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn put(v: &mut Values, key: &str, value: f64) {
    assert!(value.is_finite(), "{key} = {value}");
    v.insert(key.to_string(), value);
}

/// single.toml: the lattice, the lone profile and its fit, the step count; then FIRE on the
/// same scenario (as `reproduce` compares them).
fn single(dir: &Path, v: &mut Values) {
    let s = load("single.toml", &[]);
    let run_dir = dir.join("single");
    let (sim, a) = run_and_analyze(&s, &run_dir);
    let sum = summary(&run_dir);
    let lat = &sum["lattice"];
    put(v, "single.spacing", lat["spacing"].as_f64().unwrap());
    put(v, "single.rows", lat["rows"].as_f64().unwrap());
    put(v, "single.beads", lat["beads"].as_f64().unwrap());
    put(v, "single.bonds", lat["bonds"].as_f64().unwrap());
    put(v, "single.top_y", lat["top_y"].as_f64().unwrap());
    put(v, "single.dt_bound", sum["dt_stability_bound"].as_f64().unwrap());
    put(v, "single.steps", sum["steps"].as_f64().unwrap());
    let p = &a.reference.profile;
    put(v, "single.lc", p.fit.decay_length);
    put(v, "single.a", p.fit.amplitude);
    put(v, "single.r2", p.fit.r_squared);
    put(v, "single.points", p.fit.points as f64);
    put(v, "single.window_lo", p.window[0]);
    put(v, "single.window_hi", p.window[1]);
    put(v, "single.contact_beads", p.contact_zone.beads as f64);
    put(v, "single.contact_half_width", p.contact_zone.half_width);
    put(v, "single.depth", p.settling_depth);
    let radius = s.cylinders.radius;
    // Distance from the centre to the dented surface under it, in units of R.
    let standoff = (a.settling[0].centre_height + a.settling[0].settling_depth) / radius;
    put(v, "single.standoff_r", standoff);
    put(v, "single.float_r", standoff - 1.0);
    // The local decay length -xi / (dxi/dd): under the contact zone (past the first bead,
    // where the centred difference straddles the cylinder), over the window, at the wall.
    let local = &p.local_decay_length;
    let min_over = |lo: f64, hi: f64| {
        local.iter().filter(|(d, _)| (lo..hi).contains(d)).map(|&(_, l)| l).fold(f64::INFINITY, f64::min)
    };
    put(v, "single.local_lc_inner_min", min_over(1.5, p.window[0] - 1e-9));
    put(v, "single.local_lc_window_min", min_over(p.window[0] - 1e-9, p.window[1] + 1e-9));
    let (max_d, max_l) = local
        .iter()
        .filter(|(d, _)| (p.window[0] - 1e-9..=p.window[1] + 1e-9).contains(d))
        .fold((0.0, f64::NEG_INFINITY), |a, &(d, l)| if l > a.1 { (d, l) } else { a });
    put(v, "single.local_lc_max", max_l);
    put(v, "single.local_lc_max_d", max_d);
    let wall = local.iter().fold((0.0, 0.0), |a, &(d, l)| if d > a.0 { (d, l) } else { a });
    put(v, "single.local_lc_wall", wall.1);

    // FIRE against these dynamics, as `reproduce` measures it.
    let mut fire = s.simulation().unwrap();
    let report = relax(&mut fire, RelaxOptions::default()).unwrap();
    assert!(report.converged, "{report:?}");
    put(v, "fire.steps", report.steps as f64);
    let xi_fire = surface_profile(fire.gel());
    let xi_dyn = surface_profile(sim.gel());
    let scale = xi_fire.iter().map(|p| p.xi.abs()).fold(0.0, f64::max);
    let diff = xi_fire.iter().zip(&xi_dyn).map(|(p, q)| (p.xi - q.xi).abs()).fold(0.0, f64::max);
    put(v, "fire.rel_diff", diff / scale);
    let folder = RunFolder::create(&dir.join("single-relaxed"), true).unwrap();
    write_relaxed(&s, &fire, &folder, &report).unwrap();
    let relaxed = analyze_run(&folder.dir, None).unwrap();
    put(v, "fire.lc", relaxed.reference.profile.fit.decay_length);

    // The step counts of tests/relax.rs: FIRE to forces below 1e-8; the dynamics, checked every
    // 100 steps, until its profile is within 1e-5 of the dent of FIRE's.
    let mut fire = s.simulation().unwrap();
    let report = relax(&mut fire, RelaxOptions { force_tolerance: 1e-8, max_steps: 200_000 }).unwrap();
    put(v, "relax.fire_steps", report.steps as f64);
    let target = surface_profile(fire.gel());
    let scale = target.iter().map(|p| p.xi.abs()).fold(0.0, f64::max);
    let mut dynamics = s.simulation().unwrap();
    let reached = loop {
        for _ in 0..100 {
            dynamics.step().unwrap();
        }
        let now = surface_profile(dynamics.gel());
        let diff = target.iter().zip(&now).map(|(p, q)| (p.xi - q.xi).abs()).fold(0.0, f64::max);
        if diff / scale < 1e-5 {
            break dynamics.step_count();
        }
        assert!(dynamics.time() < s.run.duration, "the dynamics never came within 1e-5");
    };
    put(v, "relax.dynamics_steps", reached as f64);
}

/// pair.toml to coalescence: the contact time and the Fig. 2D law.
fn pair(dir: &Path, v: &mut Values) {
    let (_, a) = run_and_analyze(&load("pair.toml", &[]), &dir.join("pair"));
    let law = a.coalescence.expect("the pair's coalescence law");
    put(v, "pair.contact_time", law.contact_time.expect("the pair touched"));
    put(v, "pair.law_slope", law.fit.slope);
    put(v, "pair.law_r2", law.fit.r_squared);
    put(v, "pair.law_predicted", law.predicted_slope);
    put(v, "pair.law_ratio", law.slope_ratio);
    put(v, "pair.law_t0", law.window[0]);
    put(v, "pair.law_t1", law.window[1]);
}

/// five.toml: its lone profile (the Fig. 3 gel) and the cluster events.
fn five(dir: &Path, v: &mut Values) {
    let (sim, a) = run_and_analyze(&load("five.toml", &[]), &dir.join("five"));
    put(v, "five.lc", a.reference.profile.fit.decay_length);
    let events = a.clusters.expect("a cluster history").events;
    let of_size = |k: usize| events.iter().filter(move |e| e.size == k).map(|e| e.t);
    let pairs: Vec<f64> = of_size(2).collect();
    assert!(pairs.len() >= 2, "five.toml: fewer than two pairs: {pairs:?}");
    put(v, "five.pair1", pairs[0]);
    put(v, "five.pair2", pairs[1]);
    put(v, "five.triplet", of_size(3).next().expect("a triplet"));
    put(v, "five.all", of_size(sim.cylinder_count()).next().expect("one cluster"));
}

/// complete.toml and arrested.toml (Movies 6 and 5): the cluster events, when each outcome
/// was reached, the arrested clusters' sizes and how much of static friction holds them.
fn many(dir: &Path, v: &mut Values) {
    for name in ["complete", "arrested"] {
        let run_dir = dir.join(name);
        let (_, a) = run_and_analyze(&load(&format!("{name}.toml"), &[]), &run_dir);
        let sum = summary(&run_dir);
        put(v, &format!("{name}.time"), sum["outcome_time"].as_f64().expect("the outcome was reached"));
        let events = a.clusters.expect("a cluster history").events;
        let of_size = |k: usize| events.iter().filter(move |e| e.size == k).map(|e| e.t);
        let pairs: Vec<f64> = of_size(2).collect();
        assert!(pairs.len() >= 2, "{name}: fewer than two pairs: {pairs:?}");
        put(v, &format!("{name}.pair1"), pairs[0]);
        put(v, &format!("{name}.pair2"), pairs[1]);
        put(v, &format!("{name}.triplet"), of_size(3).next().expect("a triplet"));
        if name == "arrested" {
            let labels: Vec<usize> =
                sum["clusters"].as_array().unwrap().iter().map(|c| c.as_u64().unwrap() as usize).collect();
            let mut sizes = vec![0.0; sum["cluster_count"].as_u64().unwrap() as usize];
            labels.iter().for_each(|&c| sizes[c] += 1.0);
            put(v, "arrested.clusters", sizes.len() as f64);
            put(v, "arrested.large", sizes.iter().copied().fold(0.0, f64::max));
            put(v, "arrested.small", sizes.iter().copied().fold(f64::INFINITY, f64::min));
            put(v, "arrested.use", sum["static_friction_use"].as_f64().unwrap());
        }
    }
}

/// The worked example of docs/model.md, "Elastic constants and physical units": the paper's
/// gel (mu = 18 Pa) and 3/16-inch aluminium rods through `cheerios::units::map`, the simulated
/// Lc of single.toml mapped back to mm, and the thinner gel the map gives for Lc = 2.25 mm, run.
fn units_example(dir: &Path, v: &mut Values) {
    use cheerios::gel::LatticeKind;
    use cheerios::units::{map, stress_free_constants, Anchor, ModelChoice, Physical};
    let lc = *v.get("single.lc").expect("single.toml runs first");
    let tri = stress_free_constants(LatticeKind::Triangular, 2000.0, 1.0).unwrap();
    let sq = stress_free_constants(LatticeKind::Square, 2000.0, 1.0).unwrap();
    put(v, "units.shear", tri.shear);
    put(v, "units.bulk", tri.bulk);
    put(v, "units.uniaxial", tri.uniaxial);
    put(v, "units.square_shear", sq.shear);
    put(v, "units.square_shear_diagonal", sq.shear_diagonal);
    put(v, "units.square_bulk", sq.bulk);
    put(v, "units.square_prestress", sq.prestress);
    let radius = 3.0 / 16.0 * 0.0254 / 2.0;
    let depth = 40.0; // single.toml's gel.depth
    let paper = Physical {
        shear_modulus: 18.0,
        thickness: depth * radius / 3.0,
        radius,
        density: 2800.0,
        gel_density: 1000.0,
        g: 9.81,
    };
    let m = map(&paper, &ModelChoice::default()).unwrap();
    put(v, "units.length_mm", 1e3 * m.length_scale);
    put(v, "units.thickness_mm", 1e3 * paper.thickness);
    put(v, "units.time_s", m.time_scale);
    put(v, "units.rho", m.rho);
    put(v, "units.load", m.load_number);
    put(v, "units.model_load", 0.35 * 9.81 * 3.0 / tri.shear);
    put(v, "units.elastogravity_mm", 1e3 * m.elastogravity_length);
    put(v, "units.lc_mm", 1e3 * m.length_to_si(lc));
    put(v, "units.paper_lc_mm", 1e3 * m.length_to_si(7.23));
    let soft = map(&paper, &ModelChoice { anchor: Anchor::Rho(0.35), ..Default::default() }).unwrap();
    put(v, "units.k_for_rho", soft.stiffness);
    // Lc ~ H: the thickness at which the simulated Lc / H gives the experiment's 2.25 mm, and
    // that gel run (at the paper's rho: the load barely moves Lc in this linear model); then
    // the thickness on the straight line Lc(H) through both runs, run too.
    let run_at = |thickness: f64, name: &str| {
        let m = map(&Physical { thickness, ..paper }, &ModelChoice::default()).unwrap();
        let s = load("single.toml", &[&format!("gel.depth={}", m.depth)]);
        let (_, a) = run_and_analyze(&s, &dir.join(name));
        (m.clone(), a.reference.profile.fit.decay_length)
    };
    let first = 2.25e-3 * depth / lc;
    let (thin, thin_lc) = run_at(first, "units-thin");
    put(v, "units.thin_thickness_mm", 1e3 * first);
    put(v, "units.thin_depth", thin.depth);
    put(v, "units.thin_lc", thin_lc);
    put(v, "units.thin_lc_mm", 1e3 * thin.length_to_si(thin_lc));
    let slope = (lc - thin_lc) / (depth - thin.depth);
    let target = 2.25e-3 / m.length_scale;
    let depth2 = thin.depth + (target - thin_lc) / slope;
    let (fit, fit_lc) = run_at(depth2 * m.length_scale, "units-fit");
    put(v, "units.fit_thickness_mm", 1e3 * depth2 * m.length_scale);
    put(v, "units.fit_depth", fit.depth);
    put(v, "units.fit_lc", fit_lc);
    put(v, "units.fit_lc_mm", 1e3 * fit.length_to_si(fit_lc));
}

/// Gels other than the default: the pre-stressed sag, the periodic period, FIRE on a periodic
/// gel, and the far field of a 300-wide gel.
fn other_gels(dir: &Path, v: &mut Values) {
    let sim = load("single.toml", &["gel.prestressed=true"]).simulation().unwrap();
    let mid = sim.gel().surface()[sim.gel().surface().len() / 2];
    let sag = sim.gel().lattice().top_y - sim.gel().reference_position(mid).y;
    put(v, "prestress.sag", sag);
    let dent = *v.get("single.depth").expect("single.toml runs first");
    put(v, "prestress.sag_over_dent", sag / dent);

    let sim = load("single.toml", &["gel.width=200", "gel.walls=\"periodic\""]).simulation().unwrap();
    let period = sim.gel().period().expect("a periodic gel");
    put(v, "periodic200.period", period);
    put(v, "periodic200.spacings", (period / sim.gel().lattice().spacing).round());

    // A periodic gel: the gel's sideways push after 200 time units of dynamics, and FIRE's
    // slide and residual after 20,000 steps.
    let s = load("single.toml", &["gel.walls=\"periodic\"", "run.duration=200"]);
    let mut sim = s.simulation().unwrap();
    sim.run(&s.run_plan(), &mut [], &mut |_| {}).unwrap();
    put(v, "periodic.push", sim.records()[0].gel_force.x.abs());
    let mut fire = s.simulation().unwrap();
    let x0 = fire.state().bodies().state(0).pos.x;
    let report = relax(&mut fire, RelaxOptions { force_tolerance: 1e-7, max_steps: 20_000 }).unwrap();
    put(v, "periodic.fire_slide", (fire.state().bodies().state(0).pos.x - x0).abs());
    put(v, "periodic.fire_residual", report.residual_force);

    // A 300-wide gel: where the dent crosses zero on the right of the cylinder, and its
    // positive maximum beyond.
    let (_, a) = run_and_analyze(&load("single.toml", &["gel.width=300"]), &dir.join("wide"));
    let p = &a.reference.profile;
    let right: Vec<(f64, f64)> = p.points.iter().copied().filter(|&(d, _)| d > 0.0).collect();
    let k = right.windows(2).position(|w| w[0].1 < 0.0 && w[1].1 >= 0.0).expect("the dent crosses zero");
    let ((d0, x0), (d1, x1)) = (right[k], right[k + 1]);
    put(v, "wide.zero_d", d0 + (d1 - d0) * (-x0) / (x1 - x0));
    let (max_d, max_xi) =
        right[k + 1..].iter().fold((0.0, f64::NEG_INFINITY), |a, &(d, x)| if x > a.1 { (d, x) } else { a });
    put(v, "wide.max_xi", max_xi);
    put(v, "wide.max_d", max_d);
    put(v, "wide.max_pct", 100.0 * max_xi / p.settling_depth);
}

/// The key families other tests check (their markers are left to them).
fn checked_elsewhere(key: &str) -> bool {
    key.starts_with("reference.")
        || key.starts_with("sens.")
        || key.starts_with("fpair.")
        || key.starts_with("ffive.")
        || key.starts_with("sphere3d.")
        || key.starts_with("limit2d.")
        || key.starts_with("radial.")
}

#[test]
fn number_formats_follow_the_printed_precision() {
    assert_eq!(format_like("10.10", 10.096845).unwrap(), "10.10");
    assert_eq!(format_like("7.54e-4", 7.540082e-4).unwrap(), "7.54e-4");
    assert_eq!(format_like("2e-4", 1.6e-4).unwrap(), "2e-4");
    assert_eq!(format_like("4,724", 4724.0).unwrap(), "4,724");
    assert_eq!(format_like("10,000", 10000.0).unwrap(), "10,000");
    assert_eq!(format_like("1407", 1480.82).unwrap(), "1481");
    assert_eq!(format_like("+1.4e-4", 1.38e-4).unwrap(), "+1.4e-4");
    assert_eq!(format_like("0.9994", 0.99941).unwrap(), "0.9994");
    assert!(format_like("six", 6.0).is_none() && format_like("1.2.3", 1.0).is_none());
    let text = "a <!--m:x.y-->1.5<!--/m--> b `<!--m:not.this-->2<!--/m-->` c";
    let found = markers::parse(Path::new("t.md"), text).unwrap();
    assert_eq!(found.len(), 1);
    assert_eq!((found[0].key.as_str(), found[0].printed.as_str()), ("x.y", "1.5"));
    assert!(markers::parse(Path::new("t.md"), "<!--m:x-->1.5").is_err());
}

#[test]
fn documented_numbers_match_fresh_runs() {
    let dir = tempfile::tempdir().unwrap();
    let values = Mutex::new(Values::new());
    std::thread::scope(|scope| {
        // pair.toml and five.toml are the long ones (~25 s each): one thread each.
        scope.spawn(|| {
            let mut v = Values::new();
            five(dir.path(), &mut v);
            values.lock().unwrap().extend(v);
        });
        scope.spawn(|| {
            let mut v = Values::new();
            single(dir.path(), &mut v);
            units_example(dir.path(), &mut v);
            other_gels(dir.path(), &mut v);
            pair(dir.path(), &mut v);
            many(dir.path(), &mut v);
            values.lock().unwrap().extend(v);
        });
    });
    let values = values.into_inner().unwrap();
    // Every key a marker names must be known, also those checked elsewhere.
    let sens = sens_keys();
    for m in markers::all() {
        let known = values.contains_key(&m.key) || sens.contains(&m.key) || checked_elsewhere(&m.key);
        assert!(known, "{}:{}: unknown number marker `{}`", m.file.display(), m.line, m.key);
    }
    markers::check(&values, &|k| !checked_elsewhere(k), "cargo test --release --test docs_numbers");
}

/// The sensitivity variants of `reproduce` under the names the docs use, with the overrides
/// each must have (so a reordered or changed table is noticed).
const SENS: &[(&str, &[&str])] = &[
    ("defaults", &[]),
    ("square", &["gel.lattice=square"]),
    ("prestressed", &["gel.prestressed=true"]),
    ("l08", &["gel.bond_length=0.8"]),
    ("roller", &["gel.walls=roller"]),
    ("periodic", &["gel.walls=periodic"]),
    ("cut15", &["cylinders.cutoff_factor=1.5"]),
    ("cut3", &["cylinders.cutoff_factor=3"]),
    ("depth20", &["gel.depth=20"]),
    ("depth60", &["gel.depth=60"]),
    ("width150", &["gel.width=150"]),
    ("k500", &["gel.stiffness=500"]),
];

fn sens_keys() -> Vec<String> {
    let mut keys: Vec<String> =
        SENS.iter().flat_map(|(id, _)| ["lc", "depth", "time"].map(|q| format!("sens.{id}.{q}"))).collect();
    keys.extend(
        ["sens.square.relax_steps", "sens.square_gap4.time", "sens.max_other_lc_pct"].map(String::from),
    );
    keys
}

/// The sensitivity table of docs/analysis.md: the runs `cheerios reproduce` makes for it (one
/// single-cylinder and one pair run per variant, the pair at gap 10 for up to 10,000 time
/// units), two at a time, and the square lattice's pair at gap 4.
#[test]
#[ignore = "25 runs, 4-9 minutes on two cores: run with -- --ignored (CI does)"]
fn sensitivity_numbers_match_fresh_runs() {
    assert_eq!(VARIANTS.len(), SENS.len(), "the sensitivity study changed: update SENS and the docs");
    for (v, (id, sets)) in VARIANTS.iter().zip(SENS) {
        assert_eq!(v.sets, *sets, "sensitivity variant `{id}` is now {} = {}", v.parameter, v.value);
    }
    let dir = tempfile::tempdir().unwrap();
    let opts = ReproduceOptions {
        out: dir.path().to_path_buf(),
        quick: false,
        scenarios: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios"),
        stop: None,
        resume: false,
    };
    // Jobs: each variant, then the square lattice's pair at gap 4 (index SENS.len()).
    let next = AtomicUsize::new(0);
    let values = Mutex::new(Values::new());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k > SENS.len() {
                    break;
                }
                let mut v = Values::new();
                if k == SENS.len() {
                    let sets: Vec<String> = ["gel.lattice=square", "cylinders.gap=4", "run.duration=10000"]
                        .map(String::from)
                        .into();
                    let pair = run_study(&opts, "square-gap4", "pair.toml", &sets, false).unwrap();
                    let law = pair.analysis.coalescence.as_ref().expect("a law");
                    put(&mut v, "sens.square_gap4.time", law.contact_time.expect("they touch"));
                } else {
                    let id = SENS[k].0;
                    let sets: Vec<String> = SENS[k].1.iter().map(|s| s.to_string()).collect();
                    let single =
                        run_study(&opts, &format!("sens-{k:02}-single"), "single.toml", &sets, false)
                            .unwrap();
                    let p = &single.analysis.reference.profile;
                    put(&mut v, &format!("sens.{id}.lc"), p.fit.decay_length);
                    put(&mut v, &format!("sens.{id}.depth"), p.settling_depth);
                    if id == "square" {
                        let steps = summary(&single.dir)["gel_relaxation"]["steps"].as_f64().unwrap();
                        put(&mut v, "sens.square.relax_steps", steps);
                    }
                    let mut pair_sets = sets.clone();
                    pair_sets.push("cylinders.gap=10".into());
                    pair_sets.push("run.duration=10000".into());
                    let pair = run_study(&opts, &format!("sens-{k:02}-pair"), "pair.toml", &pair_sets, false)
                        .unwrap();
                    if let Some(t) = pair.analysis.coalescence.as_ref().and_then(|c| c.contact_time) {
                        put(&mut v, &format!("sens.{id}.time"), t);
                    }
                }
                values.lock().unwrap().extend(v);
            });
        }
    });
    let mut values = values.into_inner().unwrap();
    // The largest relative change of Lc from the defaults over every variant but the depths.
    let base = values["sens.defaults.lc"];
    let others = SENS.iter().map(|(id, _)| *id).filter(|id| !id.starts_with("depth") && *id != "defaults");
    let max = others.map(|id| (values[&format!("sens.{id}.lc")] / base - 1.0).abs()).fold(0.0, f64::max);
    put(&mut values, "sens.max_other_lc_pct", 100.0 * max);
    markers::check(
        &values,
        &|k| k.starts_with("sens."),
        "cargo test --release --test docs_numbers -- --ignored",
    );
}

/// The two cheap Coulomb sweeps of docs/friction.md ("A worked study"), in process with two
/// jobs as the page runs them (~20 s): the pair's outcome counts and, per
/// mu_static, the smallest gap from which every larger gap of the grid arrests; the row's
/// counts.
#[test]
#[ignore = "85 runs, about 20 s on two cores: run with -- --ignored (CI does)"]
fn friction_study_numbers_match_fresh_runs() {
    let dir = tempfile::tempdir().unwrap();
    let sweep_of = |file: &str, axes: &[&str], out: &str| {
        let axes: Vec<Axis> = axes.iter().map(|a| Axis::parse(a).unwrap()).collect();
        let out = dir.path().join(out);
        std::fs::create_dir_all(&out).unwrap();
        let set = vec!["friction.mu_kinetic=0".to_string()];
        let points = sweep::points(&common::scenario_path(file), &set, &axes, &out).unwrap();
        let (rows, _) = sweep::run(&points, 2, &()).unwrap();
        assert!(rows.iter().all(|r| r.status == "finished"), "a point failed");
        rows
    };
    let count =
        |rows: &[sweep::Row], outcome: &str| rows.iter().filter(|r| r.outcome == outcome).count() as f64;
    let mut v = Values::new();

    let pair = sweep_of(
        "friction-pair.toml",
        &["cylinders.gap=4:24:2", "friction.mu_static=0,0.0001,0.0002,0.0003,0.0005"],
        "pair-coulomb",
    );
    put(&mut v, "fpair.complete", count(&pair, "complete"));
    put(&mut v, "fpair.arrested", count(&pair, "arrested"));
    for (mu, key) in [("0.0002", "mu2"), ("0.0003", "mu3"), ("0.0005", "mu5")] {
        let mut by_gap: Vec<(f64, bool)> = pair
            .iter()
            .filter(|r| r.values[1] == mu)
            .map(|r| (r.values[0].parse().unwrap(), r.outcome == "arrested"))
            .collect();
        by_gap.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The smallest gap from which every gap of the grid is arrested.
        let from = by_gap.iter().rposition(|&(_, arrested)| !arrested).map_or(0, |k| k + 1);
        assert!(from < by_gap.len(), "mu_static = {mu}: no arrest up to the largest gap");
        put(&mut v, &format!("fpair.from_{key}"), by_gap[from].0);
    }
    let times: Vec<f64> =
        pair.iter().filter(|r| r.outcome == "arrested").map(|r| r.outcome_time.unwrap()).collect();
    put(&mut v, "fpair.arrest_t_min", times.iter().copied().fold(f64::INFINITY, f64::min));
    put(&mut v, "fpair.arrest_t_max", times.iter().copied().fold(0.0, f64::max));

    let five = sweep_of(
        "friction-five.toml",
        &["cylinders.gap=4:12:2", "friction.mu_static=0:0.001:0.0002"],
        "five-coulomb",
    );
    put(&mut v, "ffive.complete", count(&five, "complete"));
    put(&mut v, "ffive.arrested", count(&five, "arrested"));
    markers::check(
        &v,
        &|k| k.starts_with("fpair.") || k.starts_with("ffive."),
        "cargo test --release --test docs_numbers -- --ignored",
    );
}
