//! 3D scenarios (`dimensions = 3`): the `[[bodies]]` shorthand places what it says, a resolved
//! scenario reads back to the same bodies, the build makes the slab and bodies it describes,
//! and every malformed 3D scenario is refused with the file and the field named, before
//! anything is allocated; `cheerios check` builds one, `cheerios run` refuses it (not yet a
//! front of 3D) without creating a run folder.

mod common;

use std::path::Path;

use cheerios::dynamics::Shape;
use cheerios::Scenario;

/// A periodic 40 x 10 x 40 slab with a 2 x 2 grid of spheres and one rod.
const VALID: &str = r#"
dimensions = 3

[gel]
width = 40.0
depth = 10.0
length = 40.0
walls = "periodic"

[[bodies]]
shape = "sphere"
radius = 3.0
count = 4
row = 2
gap = 6.0

[[bodies]]
shape = "rod"
length = 6.0
angle = 30.0
x = 5.0
z = 33.0

[run]
duration = 1.0
"#;

fn load(text: &str) -> Result<Scenario, String> {
    Scenario::from_toml_str(text, Path::new("slab.toml"), Some("slab"), &[]).map_err(|e| e.to_string())
}

#[test]
fn bodies_are_placed_as_the_shorthand_says_and_read_back_resolved() {
    let s = load(VALID).unwrap();
    let specs = s.body_specs();
    assert_eq!(specs.len(), 5);
    // The grid: pitch 2R + gap = 12, centred on the slab's middle (20, 20), rows along x.
    let at: Vec<(f64, f64)> = specs.iter().take(4).map(|b| (b.params.x, b.params.z)).collect();
    assert_eq!(at, vec![(14.0, 14.0), (26.0, 14.0), (14.0, 26.0), (26.0, 26.0)]);
    // Weights: rho g R^3 for a sphere (the LAMMPS reference's 92.7045 at the defaults),
    // rho g R^2 length for a rod.
    let (g, rho) = (9.81, 0.35);
    assert!((specs[0].params.weight - rho * g * 27.0).abs() < 1e-12);
    let rod = &specs[4].params;
    assert_eq!(rod.shape, Shape::Rod { length: 6.0 });
    assert!((rod.weight - rho * g * 9.0 * 6.0).abs() < 1e-12);
    assert!((rod.angle - 30f64.to_radians()).abs() < 1e-15);
    // The resolved scenario lists every body; read back, it places the same bodies.
    let again = load(&s.resolved().to_toml()).unwrap();
    let back: Vec<_> = again.body_specs().into_iter().map(|b| b.params).collect();
    let first: Vec<_> = specs.into_iter().map(|b| b.params).collect();
    assert_eq!(back, first);
}

#[test]
fn a_3d_scenario_builds_its_slab_and_bodies() {
    let s = load(VALID).unwrap();
    let sim = s.slab_simulation().unwrap();
    assert_eq!(sim.body_count(), 5);
    // 40 / a periods of a along x, 40 / (a sqrt 3) periods of two rows along z, 13 layers in
    // a depth of 10 (a sqrt(2/3) apart): the FCC builder's counts.
    let a = sim.gel().lattice().spacing;
    let nx = (40.0 / a).round();
    let nz = 2.0 * (40.0 / (a * 3f64.sqrt())).round();
    let layers = (10.0 / (a * (2.0f64 / 3.0).sqrt())).floor() + 1.0;
    assert_eq!(sim.gel().len() as f64, nx * nz * layers);
    // Each body starts its height above the top layer, where the scenario puts it.
    let top = sim.gel().lattice().top_y;
    for (i, b) in s.body_specs().iter().enumerate() {
        let p = sim.state().bodies().state(i).pos;
        assert!((p.y - top - b.params.height).abs() < 1e-12 && (p.x - b.params.x).abs() < 1e-12);
    }
}

/// Every malformed 3D scenario is refused naming the file and the field.
#[test]
fn bad_3d_scenarios_name_the_file_and_the_field() {
    let slab = "dimensions = 3\n[gel]\nwidth = 40.0\ndepth = 10.0\nlength = 40.0\nwalls = \"pinned\"\n";
    let cases: Vec<(String, &str)> = vec![
        ("dimensions = 4\n".into(), "dimensions"),
        ("[gel]\nlength = 30.0\n".into(), "gel.length"),
        ("[[bodies]]\nradius = 3.0\n".into(), "bodies"),
        ("dimensions = 3\n[gel]\nwalls = \"periodic\"\n[[bodies]]\nradius = 3.0\n".into(), "gel.length"),
        (format!("{slab}[cylinders]\ncount = 2\n[[bodies]]\n"), "cylinders.count"),
        (format!("{slab}[[bodies]]\nshape = \"rod\"\n"), "bodies[0].length"),
        (format!("{slab}[[bodies]]\nlength = 4.0\n"), "bodies[0].length"),
        (format!("{slab}[[bodies]]\nradius = -3.0\n"), "bodies[0].radius"),
        (format!("{slab}[[bodies]]\nraduis = 3.0\n"), "raduis"),
        (format!("{slab}[[bodies]]\nshape = \"cube\"\n"), "cube"),
        (format!("{slab}[[bodies]]\ncount = 0\n"), "bodies[0].count"),
        (format!("{slab}[[bodies]]\nx = 20.0\n[[bodies]]\nx = 24.0\n"), "bodies[1].x"),
        (format!("{slab}[[bodies]]\nx = 1.0\n"), "bodies[0].x"),
        (format!("{slab}[[bodies]]\nz = 39.0\n"), "bodies[0].z"),
        (format!("{slab}[[bodies]]\ncount = 1000000000000\n"), "bodies"),
        (format!("{slab}[[bodies]]\nangle = inf\n"), "bodies[0].angle"),
        // zeta dt / m = 10 * 0.01 / 0.04 = 2.5: the drag on this light body is unstable.
        (format!("{slab}[[bodies]]\nmass = 0.04\n"), "friction.zeta"),
        // A mass whose time-step bound would vanish, named as the body's own field.
        (format!("{slab}[[bodies]]\nmass = 1e-9\n"), "bodies[0].mass"),
        (
            "dimensions = 3\n[gel]\nwidth = 40.0\ndepth = 10.0\nlength = 40.0\nwalls_z = \"periodic\"\n\
             [[bodies]]\nshape = \"rod\"\nlength = 20.0\nangle = 90.0\n"
                .into(),
            "bodies[0].length",
        ),
    ];
    for (text, field) in cases {
        let err = load(&text).expect_err(&format!("must be refused:\n{text}"));
        assert!(err.contains("slab.toml") && err.contains(field), "{text}\nmust name {field}: {err}");
    }
}

#[test]
fn cheerios_check_builds_a_3d_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("slab.toml");
    std::fs::write(&file, VALID).unwrap();
    let (code, out, err) = common::cheerios(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("ok: 3D") && err.contains("5 bodies"), "{err}");
    assert!(out.contains("dimensions = 3") && out.contains("[[bodies]]"), "the resolved scenario: {out}");
}

/// The drag's stability (zeta dt / m < 2) is checked against each `[[bodies]]` entry's own
/// mass, not `[cylinders].mass` (only their default): heavy bodies take a drag that would be
/// unstable on a body of mass 1, and a light one among them is refused, named.
#[test]
fn the_drag_check_uses_the_bodies_masses() {
    let slab = "dimensions = 3\n[gel]\nwidth = 40.0\ndepth = 10.0\nlength = 40.0\nwalls = \"periodic\"\n";
    // zeta dt / m = 300 * 0.01 / 10 = 0.3 on both bodies (it would be 3 at the default mass 1).
    let heavy = format!(
        "{slab}[friction]\nzeta = 300.0\n[[bodies]]\nx = 10.0\nmass = 10.0\n[[bodies]]\nx = 30.0\nmass = 10.0\n"
    );
    let s = load(&heavy).unwrap_or_else(|e| panic!("a stable drag refused: {e}"));
    assert_eq!(s.body_specs().iter().map(|b| b.params.mass).collect::<Vec<_>>(), [10.0, 10.0]);
    // The second body at mass 1.2: 300 * 0.01 / 1.2 = 2.5, unstable; the first (10) is fine,
    // so the message must name the second, with the bound for its mass: 2 * 1.2 / 0.01 = 240.
    let light = heavy.replacen("x = 30.0\nmass = 10.0", "x = 30.0\nmass = 1.2", 1);
    let err = load(&light).expect_err("an unstable drag on bodies[1]");
    assert!(err.contains("slab.toml") && err.contains("friction.zeta"), "{err}");
    assert!(err.contains("bodies[1]") && err.contains("mass 1.2") && err.contains("zeta < 240"), "{err}");
    assert!(!err.contains("bodies[0]"), "only the failing body is named: {err}");
}

/// The rolling drag's bound uses the body's own least moment of inertia, as Rapier gives it: a
/// sphere's 2 m R^2 / 5, not the 2D disk's m R^2 / 2. A coefficient between the two bounds was
/// accepted on a sphere whose rotation it makes unstable.
#[test]
fn the_rolling_check_uses_a_spheres_inertia() {
    let slab = "dimensions = 3\n[gel]\nwidth = 40.0\ndepth = 10.0\nlength = 40.0\nwalls = \"periodic\"\n";
    // m = 1, R = 2, dt = 0.01: the sphere's I = 1.6 bounds rolling < 2 I / dt = 320; a disk's
    // I = 2 would have allowed up to 400.
    let with = |rolling: f64| {
        format!("{slab}[friction]\nrolling = {rolling:.1}\n[[bodies]]\nx = 20.0\nradius = 2.0\nmass = 1.0\n")
    };
    load(&with(300.0)).unwrap_or_else(|e| panic!("a stable rolling drag refused: {e}"));
    let err = load(&with(360.0)).expect_err("rolling dt / I = 2.25 on the sphere");
    assert!(err.contains("friction.rolling") && err.contains("rolling < 320"), "{err}");
}
