//! `cheerios analyze` of a 3D run folder: the lone sphere's azimuthally averaged dent, read
//! back from the folder, is the simulation's own height field; both laws are fitted to the
//! same rings and the verdict is the smaller residual sum; a folder that is not a lone
//! sphere's is refused naming why.

mod common;

use std::path::Path;

use cheerios::analysis::radial::analyze_slab;
use cheerios::io::RunFolder;
use cheerios::ops::{execute, RunControl};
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
    assert_eq!(json["radial_profile"]["better"], p.better);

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
    let (code, _, stderr) = common::cheerios(&["analyze", dir.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
}
