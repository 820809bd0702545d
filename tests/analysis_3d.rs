//! `cheerios analyze` of a 3D run folder: the lone sphere's azimuthally averaged dent, read
//! back from the folder, is the simulation's own height field; both laws are fitted to the
//! same rings and the verdict is the smaller residual sum; the radial profile of a folder that
//! is not a lone sphere's is refused naming why. The rest of `analysis::slab`: the rods' angle
//! is the simulation's own quaternions', mirrored rods turn the other way by as much, two
//! spheres placed symmetrically sink equally, the coalescence law's fit recovers an exact law,
//! the cluster history counts the simulation's clusters, and bad folders are refused by name.

mod common;

use std::path::Path;

use cheerios::analysis::coalescence::fit_free_law;
use cheerios::analysis::radial::analyze_slab;
use cheerios::analysis::slab::analyze_slab_folder;
use cheerios::dynamics::Dim3;
use cheerios::error::RunError;
use cheerios::io::RunFolder;
use cheerios::ops::{execute, RunControl};
use cheerios::pipeline::{Observer, SlabObservation};
use cheerios::Scenario;

/// A sphere of radius 2 on a periodic 40 x 40 slab, 8 layers (about 15,000 beads), run to
/// t = 40 (about 3 s): the dent has settled to a few 1e-4 of its depth per output interval.
const LONE: &str = r#"
name = "lone-sphere"
dimensions = 3

[gel]
width = 40.0
depth = 6.0
length = 40.0
walls = "periodic"

[[bodies]]
shape = "sphere"
radius = 2.0

[run]
duration = 40.0

[output]
interval = 10.0
"#;

fn run(text: &str, dir: &Path) -> cheerios::Simulation<cheerios::dynamics::Dim3> {
    let s = Scenario::from_toml_str(text, Path::new("lone.toml"), Some("lone"), &[]).unwrap();
    let mut sim = s.slab_simulation().unwrap();
    let folder = RunFolder::create(dir, false).unwrap();
    execute(&folder, &s, &mut sim, &RunControl::default(), &mut [], &mut |_| {}).unwrap();
    sim
}

#[test]
fn the_radial_profile_is_the_simulations_height_field_averaged() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lone");
    let sim = run(LONE, &dir);
    let p = analyze_slab(&dir).unwrap();
    let gel = sim.gel();
    // Every top-layer bead is in exactly one ring.
    assert_eq!(p.rings.iter().map(|g| g.beads).sum::<usize>(), gel.surface().len());
    // The innermost ring, recomputed from the simulation: the beads within a ring width of
    // the centre (nearest image on the periodic slab), their mean height.
    let c = sim.body_states()[0].pos;
    let [px, pz] = gel.periods_3d();
    let image = |d: f64, p: Option<f64>| p.map_or(d, |p| d - p * (d / p).round());
    let inner: Vec<f64> = gel
        .surface()
        .iter()
        .filter(|&&i| {
            let [x, _, z] = gel.position_3d(i);
            image(x - c.x, px).hypot(image(z - c.z, pz)) < p.ring_width
        })
        .map(|&i| gel.position_3d(i)[1] - gel.reference_position_3d(i)[1])
        .collect();
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    // The file holds shortest round-trip decimals of the same doubles: the means agree to the
    // rounding of a sum of a few terms.
    assert!((p.settling_depth + mean).abs() < 1e-15, "{} vs {}", p.settling_depth, -mean);
    assert!(p.settling_depth > 0.0, "the sphere dents the slab");
    // The verdict is the smaller residual sum over the same rings.
    assert_eq!(p.exponential.points, p.bessel_k0.points);
    let want =
        if p.bessel_k0.residual_sum < p.exponential.residual_sum { "bessel_k0" } else { "exponential" };
    assert_eq!(p.better, want);
    // The window starts outside the contact zone and ends at half the distance to the nearest
    // "wall", half the shorter period.
    let half_period = 0.5 * px.unwrap().min(pz.unwrap());
    assert!(p.window[0] > p.contact_radius && (p.window[1] - 0.5 * half_period).abs() < 1e-12);

    let (code, out, err) = common::cheerios(&["analyze", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("exponential") && out.contains("bessel_k0") && out.contains("better"), "{out}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("analysis.json")).unwrap()).unwrap();
    assert_eq!(json["radial"]["better"], p.better);
    assert_eq!(
        (json["bodies"].as_u64(), json["pair"].is_null(), json["rods"].is_null()),
        (Some(1), true, true)
    );

    // docs/analysis.md's sample (three shifted windows, so three shifts).
    assert_eq!(p.better, "exponential", "docs/analysis.md says the exponential fits better");
    let shift = |k: usize| p.window_sensitivity[k].exponential_length;
    let agreeing = p.window_sensitivity.iter().filter(|w| w.better == p.better).count() as f64;
    let values = [
        ("radial.exp_length", p.exponential.length),
        ("radial.exp_length_se", p.exponential.length_se),
        ("radial.exp_r2", p.exponential.r_squared),
        ("radial.k0_length", p.bessel_k0.length),
        ("radial.k0_length_se", p.bessel_k0.length_se),
        ("radial.k0_r2", p.bessel_k0.r_squared),
        ("radial.agreeing_windows", agreeing),
        ("radial.exp_length_shift1", shift(0)),
        ("radial.exp_length_shift2", shift(1)),
        ("radial.exp_length_shift3", shift(2)),
    ];
    let values = values.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    common::markers::check(&values, &|k| k.starts_with("radial."), "cargo test --release --test analysis_3d");
}

#[test]
fn only_a_lone_sphere_has_a_radial_profile() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("pair");
    let text = LONE
        .replace("radius = 2.0\n", "radius = 2.0\ncount = 2\ngap = 4.0\n")
        .replace("40.0\n\n[output]", "1.0\n\n[output]");
    run(&text, &dir);
    let err = analyze_slab(&dir).unwrap_err().to_string();
    assert!(err.contains("summary.json") && err.contains("lone sphere") && err.contains("2 bodies"), "{err}");
    // `cheerios analyze` measures the pair instead, with no radial profile.
    let a = analyze_slab_folder(&dir, None).unwrap();
    assert!(a.radial.is_none() && a.pair.is_some() && a.clusters.is_some(), "{a:?}");
    assert!(a.notes.iter().any(|n| n.contains("no lone-sphere reference")), "{:?}", a.notes);
}

/// Runs the bundled scenario `name` with `--set` overrides (and text `edits` of the file)
/// (every occurrence) into `dir`, with `extra` observing.
fn run_bundled(
    name: &str,
    sets: &[&str],
    edits: &[(&str, &str)],
    dir: &Path,
    extra: &mut [&mut dyn Observer<Dim3>],
) -> cheerios::Simulation<Dim3> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_toml_str(&text, &path, None, &sets).unwrap();
    let mut sim = s.slab_simulation().unwrap();
    let folder = RunFolder::create(dir, false).unwrap();
    execute(&folder, &s, &mut sim, &RunControl::default(), extra, &mut |_| {}).unwrap();
    sim
}

/// rods-turn.toml kept to t = 10 (about 2 s; the rods lie flat that long, the free rods'
/// tilt out of the slab starts near t = 40).
const RODS_SHORT: [&str; 2] = ["run.duration=10", "output.interval=2"];

/// A mirror plane x = c of the periodic FCC slab of the bundled scenario `name`, near x = 20:
/// its sites sit at whole multiples of a/2 of x, with the parity of their row and layer
/// (`gel::fcc::build_fcc`), and the period is a whole number of spacings a, so x -> 2c - x
/// maps the slab onto itself when c is a whole multiple of a. (x = 20 itself is not one: the
/// spacing is not 1.)
fn mirror_plane(name: &str, sets: &[&str]) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let sim = Scenario::load(&path, &sets).unwrap().slab_simulation().unwrap();
    let gel = sim.gel();
    let mut x: Vec<f64> = gel.surface().iter().map(|&i| gel.position_3d(i)[0]).collect();
    x.sort_by(f64::total_cmp);
    x.dedup();
    let half = x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let a = 2.0 * half;
    a * (20.0 / a).round()
}

#[test]
fn the_rods_angle_is_the_simulations_own_and_mirrors_flip_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("rods");
    // Both rods' centres on the slab's mirror plane, so that the mirrored run below is the
    // exact mirror image of this one.
    let c = format!("x = {}", mirror_plane("rods-turn.toml", &RODS_SHORT));
    let sim = run_bundled("rods-turn.toml", &RODS_SHORT, &[("x = 20.0", &c)], &dir, &mut []);
    let a = analyze_slab_folder(&dir, None).unwrap();
    let r = a.rods.as_ref().expect("two rods");
    assert_eq!((a.bodies, r.ids, r.series.len()), (2, [0, 1], 6));
    // The angle at the end from the simulation's own quaternions: each axis is the rotation
    // of the body's x axis, its heading atan2(z, x). bodies.csv holds shortest round-trip
    // decimals of the same quaternions, and the two ways of rotating (x, 0, 0) differ by
    // rounding only: 1e-12 degrees is a thousand times that and far below any turn.
    let states = sim.body_states();
    let heading = |i: usize| {
        let v = states[i].rotation * rapier3d_f64::math::Vector::X;
        v.z.atan2(v.x).to_degrees()
    };
    let own = heading(1) - heading(0);
    let last = r.series.last().unwrap();
    assert!((last.angle - own).abs() < 1e-12, "{} vs {own}", last.angle);
    assert!((r.angle_range[0] - 30.0).abs() < 1e-9, "the rods start 30 degrees apart: {:?}", r.angle_range);
    assert!(last.angle != r.angle_range[0], "the field turns the rods");
    // The rate is the angle's finite difference and the torques are the file's y columns.
    let p = &r.series[2];
    let want = (r.series[3].angle - r.series[1].angle) / (r.series[3].t - r.series[1].t);
    assert!((p.rate - want).abs() < 1e-12 * want.abs().max(1.0));
    assert!(p.field_torque.iter().all(|t| t.is_finite() && *t != 0.0), "{p:?}");
    assert!(r.max_tilt[0] < 1.0, "no rod tilts in 10 time units: {:?}", r.max_tilt);
    assert!(a.notes.iter().all(|n| !n.contains("tilts")), "{:?}", a.notes);

    // Mirrored in x about that plane: the second rod at -30 degrees. Every angle and the
    // second rod's vertical torque flip sign with the same magnitude; only the rounding of
    // sums differs between the two runs (1e-9 over 10 time units of smooth damped motion).
    let mirror = tmp.path().join("mirror");
    let edits = [("x = 20.0", c.as_str()), ("angle = 30.0", "angle = -30.0")];
    run_bundled("rods-turn.toml", &RODS_SHORT, &edits, &mirror, &mut []);
    let m = analyze_slab_folder(&mirror, None).unwrap();
    for (p, q) in r.series.iter().zip(&m.rods.as_ref().unwrap().series) {
        assert!((p.angle + q.angle).abs() < 1e-9, "t = {}: {} and {}", p.t, p.angle, q.angle);
        assert!((p.field_torque[1] + q.field_torque[1]).abs() < 1e-9, "{p:?} {q:?}");
    }

    let (code, out, err) = common::cheerios(&["analyze", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("angle") && out.contains("torque"), "{out}");
    assert!(dir.join("rod_angle.png").is_file() && dir.join("rod_angle.svg").is_file());
}

#[test]
fn two_spheres_placed_symmetrically_sink_equally() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("pair");
    // sphere-pair.toml to t = 40 (about 3 s), the pair centred on a mirror plane of the slab:
    // the two spheres are each other's mirror image.
    let sets = ["run.duration=40"];
    let c = format!("gap = 3.0\nx = {}", mirror_plane("sphere-pair.toml", &sets));
    run_bundled("sphere-pair.toml", &sets, &[("gap = 3.0", &c)], &dir, &mut []);
    let a = analyze_slab_folder(&dir, None).unwrap();
    let p = a.pair.as_ref().expect("two spheres");
    assert_eq!(p.depth.len(), 9, "one depth per output time");
    // Equal to the rounding of the two spheres' sums (1e-12 of a depth of order 1e-2).
    assert!(p.depth_asymmetry < 1e-12, "{}", p.depth_asymmetry);
    let last = p.depth.last().unwrap();
    assert!(last.depths[0] > 0.0 && last.gap < p.depth[0].gap, "they sink and approach: {p:?}");
}

/// The law l(t) = Lc ln(exp(l0 / Lc) - s t), sampled exactly, is recovered: Lc and s to the
/// golden-section search's convergence on log Lc (the cost is quadratic at its minimum, so
/// 1e-6 relative is well above where the search stops), with R^2 = 1 to rounding.
#[test]
fn the_coalescence_fit_recovers_an_exact_law() {
    let (lc, l0, s): (f64, f64, f64) = (2.5, 6.0, 0.05);
    let t: Vec<f64> = (0..40).map(|k| 2.0 * k as f64).collect();
    let l: Vec<f64> = t.iter().map(|&t| lc * ((l0 / lc).exp() - s * t).ln()).collect();
    assert!(l[l.len() - 1] > 1.0, "the synthetic gaps stay open: {l:?}");
    let f = fit_free_law(&t, &l).unwrap();
    assert!((f.decay_length / lc - 1.0).abs() < 1e-6, "{f:?}");
    assert!((f.y_slope / s - 1.0).abs() < 1e-6, "{f:?}");
    assert!(f.r_squared > 1.0 - 1e-12 && f.rms_residual < 1e-9, "{f:?}");
    // A gap closing at constant speed is the law's Lc -> infinity limit, not an exponential:
    // the fit runs to its bracket's top (1000 times the largest gap).
    let line: Vec<f64> = t.iter().map(|&t| 9.0 - 0.1 * t).collect();
    assert!(fit_free_law(&t, &line).unwrap().decay_length > 100.0 * 9.0);
    assert!(fit_free_law(&t[..3], &l[..3]).is_none(), "three points do not fit three parameters");
}

/// Records the number of clusters the simulation sees at each output time.
struct ClusterCounts(Vec<(f64, usize)>);

impl Observer<Dim3> for ClusterCounts {
    fn observe(&mut self, obs: &SlabObservation<'_>) -> Result<(), RunError> {
        if obs.is_output {
            self.0.push((obs.time, obs.cluster_count));
        }
        Ok(())
    }
}

#[test]
fn the_cluster_history_counts_the_simulations_clusters() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("raft");
    let mut seen = ClusterCounts(Vec::new());
    // raft-complete.toml to t = 25 (about 6 s): its lines of three close by t = 20.
    let sim = run_bundled(
        "raft-complete.toml",
        &["run.duration=25", "output.interval=2.5"],
        &[],
        &dir,
        &mut [&mut seen],
    );
    let a = analyze_slab_folder(&dir, None).unwrap();
    let c = a.clusters.as_ref().unwrap();
    assert_eq!(c.count, seen.0, "the history's counts are the simulation's (Simulation::body_clusters)");
    let last = sim.body_clusters().iter().max().map_or(0, |m| m + 1);
    assert_eq!(c.count.last().unwrap().1, last);
    assert_eq!(c.final_sizes.iter().sum::<usize>(), 12);
    assert!(c.count[0].1 > last && !c.events.is_empty(), "clusters merge: {c:?}");
    // Each merge is first seen when the count drops or a cluster grows.
    for e in &c.events {
        assert!(c.count.iter().any(|&(t, _)| t == e.t) && e.size == e.members.len() && e.size >= 2);
    }
}

#[test]
fn a_damaged_3d_folder_is_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("rods");
    run_bundled("rods-turn.toml", &["run.duration=2", "output.interval=1"], &[], &dir, &mut []);
    // The seal goes first (edits of an ended run are refused); without it, the reader's own
    // checks must hold too.
    std::fs::remove_file(dir.join(cheerios::io::seal::SEAL_FILE)).unwrap();
    let bodies = dir.join("bodies.csv");
    let text = std::fs::read_to_string(&bodies).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[2] = &lines[2][..lines[2].len() / 2];
    std::fs::write(&bodies, lines.join("\n") + "\n").unwrap();
    let err = analyze_slab_folder(&dir, None).unwrap_err().to_string();
    assert!(err.contains("bodies.csv") && err.contains("row"), "{err}");
    // A torn last row (no end of line) is dropped with a note, and the rest measured.
    std::fs::write(&bodies, &text[..text.len() - 5]).unwrap();
    let a = analyze_slab_folder(&dir, None).unwrap();
    assert!(a.notes.iter().any(|n| n.contains("bodies.csv") && n.contains("torn")), "{:?}", a.notes);
    std::fs::remove_file(&bodies).unwrap();
    let err = analyze_slab_folder(&dir, None).unwrap_err().to_string();
    assert!(err.contains("bodies.csv") && err.contains("missing"), "{err}");
    let (code, _, stderr) = common::cheerios(&["analyze", dir.to_str().unwrap()]);
    assert!(code == 2 && stderr.contains("bodies.csv"), "{code} {stderr}");
}
