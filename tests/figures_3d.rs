//! The figures of a 3D run folder, read back as pixels, text and frames: the top view's
//! colours are the height field's and its outlines are where the bodies are, the radial
//! figure labels the fits of analysis.json, the section cuts the row under the body, the movie
//! has one frame per output time (or --max-frames), and a folder without surface.csv is
//! refused by name.

mod common;

use std::path::Path;

use cheerios::plot::slab_top::{HeightScale, BINS, BOTTOM, LEFT, RIGHT, TOP};
use cheerios::plot::FIGURE_SIZE;

/// A sphere of R = 2 off the centre of a periodic 30 x 30 slab 5 deep, settled by t = 30
/// (about 3 s); outputs every 5 (7 output times).
const SPHERE: &str = r#"
name = "fig-sphere"
dimensions = 3

[gel]
width = 30.0
depth = 5.0
length = 30.0
walls = "periodic"

[[bodies]]
shape = "sphere"
radius = 2.0
x = 11.0
z = 18.0

[run]
duration = 30.0

[output]
interval = 5.0
"#;

/// The sphere's slab with a rod of R = 1.5, length 8, at 60 degrees beside it (about 3 s).
fn sphere_and_rod() -> String {
    SPHERE.replace("x = 11.0\nz = 18.0\n", "x = 9.0\nz = 15.0\n").replace(
        "[run]",
        "[[bodies]]\nshape = \"rod\"\nradius = 1.5\nlength = 8.0\nx = 20.0\nz = 15.0\nangle = 60.0\n\n\
         [cylinders]\nmass = 10.0\n\n[run]",
    )
}

fn run(text: &str, dir: &Path) {
    std::fs::create_dir_all(dir.parent().unwrap()).unwrap();
    let toml = dir.with_extension("toml");
    std::fs::write(&toml, text).unwrap();
    common::run_into(&toml, dir, &[]);
}

/// surface.csv's rows (x, z, height) at its last output time.
fn last_heights(dir: &Path) -> Vec<(f64, f64, f64)> {
    let text = std::fs::read_to_string(dir.join("surface.csv")).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let t = rows.last().unwrap()[0];
    rows.iter().filter(|r| r[0] == t).map(|r| (r[2], r[3], r[5])).collect()
}

/// bodies.csv's last row of body `id`: x, y, z, qw, qx, qy, qz.
fn last_body(dir: &Path, id: usize) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("bodies.csv")).unwrap();
    let row = text.lines().skip(1).filter(|l| l.split(',').nth(1) == Some(&id.to_string())).last().unwrap();
    row.split(',').skip(2).take(7).map(|v| v.parse().unwrap()).collect()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A decoded RGB PNG.
struct Image {
    w: u32,
    h: u32,
    rgb: Vec<u8>,
}

impl Image {
    fn read(path: &Path) -> Self {
        let reader = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = reader.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
        buf.truncate(info.buffer_size());
        Self { w: info.width, h: info.height, rgb: buf }
    }

    fn at(&self, (x, y): (i32, i32)) -> [u8; 3] {
        let k = 3 * (y as usize * self.w as usize + x as usize);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// Whether an outline pixel (strong red, which viridis has not) is within 2 pixels of `p`.
    fn red_near(&self, (x, y): (i32, i32)) -> bool {
        (-2..=2).flat_map(|dx| (-2..=2).map(move |dy| (x + dx, y + dy))).any(|p| {
            let [r, g, b] = self.at(p);
            r > 200 && g < 90 && b < 90
        })
    }
}

/// The top view's mapping of (x, z) to pixels, derived here from its documented layout: the
/// plot area is the figure less LEFT, RIGHT, TOP, BOTTOM; it shows the beads' extent plus half
/// a spacing, in whole cells of half a spacing; x runs right and z up.
struct Axes {
    x: (f64, f64),
    z: (f64, f64),
    w: u32,
    h: u32,
}

impl Axes {
    fn of(beads: &[(f64, f64, f64)], spacing: f64, img: &Image) -> Self {
        let range = |v: Vec<f64>| {
            let (lo, hi) =
                v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            let n = ((hi - lo + spacing) / (0.5 * spacing)).ceil();
            (lo - 0.5 * spacing, lo - 0.5 * spacing + n * 0.5 * spacing)
        };
        Self {
            x: range(beads.iter().map(|b| b.0).collect()),
            z: range(beads.iter().map(|b| b.1).collect()),
            w: img.w,
            h: img.h,
        }
    }

    fn pixel(&self, x: f64, z: f64) -> (i32, i32) {
        let pw = f64::from(self.w - LEFT - RIGHT);
        let ph = f64::from(self.h - TOP - BOTTOM);
        let px = f64::from(LEFT) + (x - self.x.0) / (self.x.1 - self.x.0) * pw;
        let py = f64::from(self.h - BOTTOM) - (z - self.z.0) / (self.z.1 - self.z.0) * ph;
        (px.round() as i32, py.round() as i32)
    }
}

/// The colour bin of height `v` on the scale from the deepest height to max(highest, 0), in
/// BINS equal bins (docs/analysis.md).
fn bin(v: f64, lo: f64, hi: f64) -> usize {
    (((v - lo) / (hi - lo) * BINS as f64).max(0.0) as usize).min(BINS - 1)
}

#[test]
fn a_lone_spheres_figures_show_its_dent_where_it_is() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sphere");
    run(SPHERE, &dir);
    let (code, out, err) = common::cheerios(&["analyze", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for stem in ["fig3d_topview", "fig3d_section", "fig3d_radial"] {
        for ext in ["png", "svg"] {
            assert!(out.contains(&format!("{stem}.{ext}")), "{stem}.{ext} not listed:\n{out}");
            assert!(dir.join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext} missing");
        }
    }
    check_top_view(&dir);
    check_radial_labels(&dir);
    check_section(&dir);
}

/// Under the sphere's centre the deepest colours; far from it the colour of height 0; its
/// outline a circle of radius R around its centre, not wider.
fn check_top_view(dir: &Path) {
    let img = Image::read(&dir.join("fig3d_topview.png"));
    assert_eq!(img.w, FIGURE_SIZE.0);
    let beads = last_heights(dir);
    let spacing = json(&dir.join("summary.json"))["lattice"]["spacing"].as_f64().unwrap();
    let axes = Axes::of(&beads, spacing, &img);
    let lo = beads.iter().map(|b| b.2).fold(0.0, f64::min);
    let hi = beads.iter().map(|b| b.2).fold(0.0, f64::max);
    assert!(lo < -1e-4, "the sphere dents the slab (deepest {lo})");
    let colour_bin = |p: (i32, i32)| {
        let [r, g, b] = img.at(p);
        (0..BINS).find(|&k| {
            let c = HeightScale::bin_colour(k);
            (c.0, c.1, c.2) == (r, g, b)
        })
    };
    let c = last_body(dir, 0);
    // Under the centre one of the two deepest bins, and the deepest bin itself within R/3;
    // every pixel within R/3 in the deepest third of the scale (a pixel shows its cell's
    // nearest bead, up to ~0.7 spacing away, where the dent is already steep).
    let centre = colour_bin(axes.pixel(c[0], c[2]));
    assert!(centre.is_some_and(|k| k <= 1), "bin under the centre: {centre:?}");
    let near: Vec<Option<usize>> = (0..24)
        .flat_map(|k| [0.15, 0.3].map(|f| (k, f)))
        .map(|(k, f)| {
            let a = std::f64::consts::TAU * k as f64 / 24.0;
            colour_bin(axes.pixel(c[0] + f * 2.0 * a.cos(), c[2] + f * 2.0 * a.sin()))
        })
        .collect();
    assert!(near.iter().all(|k| k.is_some_and(|k| k < BINS / 3)), "bins near the centre: {near:?}");
    assert!(
        near.contains(&Some(0)) || centre == Some(0),
        "the deepest bin is not under the sphere: {near:?}"
    );
    // Half a period away (the farthest point of the periodic slab) the height is ~0: the
    // colour of 0's bin (the far beads' |height| is far under a bin's width, checked).
    let far = (c[0] + 15.0 - if c[0] + 15.0 > 30.0 { 30.0 } else { 0.0 }, (c[2] + 15.0) % 30.0);
    let width = (hi - lo) / BINS as f64;
    let nearest = beads.iter().min_by(|a, b| {
        let d = |q: &&(f64, f64, f64)| (q.0 - far.0).hypot(q.1 - far.1);
        d(a).total_cmp(&d(b))
    });
    assert!(nearest.unwrap().2.abs() < 0.1 * width, "far bead {nearest:?}, bin width {width}");
    assert_eq!(colour_bin(axes.pixel(far.0, far.1)), Some(bin(0.0, lo, hi.max(0.0))));
    for k in 0..12 {
        let a = std::f64::consts::TAU * k as f64 / 12.0;
        let on = axes.pixel(c[0] + 2.0 * a.cos(), c[2] + 2.0 * a.sin());
        assert!(img.red_near(on), "no outline at angle {k} x 30 deg, pixel {on:?}");
        let off = axes.pixel(c[0] + 3.0 * a.cos(), c[2] + 3.0 * a.sin());
        assert!(!img.red_near(off), "outline at 1.5 R, pixel {off:?}");
    }
}

/// The radial figure's legend gives each law's length ± standard error and R^2 of
/// analysis.json (3, 3 and 4 decimals).
fn check_radial_labels(dir: &Path) {
    let a = json(&dir.join("analysis.json"));
    let svg = std::fs::read_to_string(dir.join("fig3d_radial.svg")).unwrap();
    for (law, name) in [("exponential", "Lc"), ("bessel_k0", "l")] {
        let f = &a["radial"][law];
        let v = |k: &str| f[k].as_f64().unwrap();
        let label =
            format!("{name} = {:.3} ± {:.3}, R^2 = {:.4}", v("length"), v("length_se"), v("r_squared"));
        assert!(svg.contains(&label), "{law}: {label} not in fig3d_radial.svg");
    }
    let better = a["radial"]["better"].as_str().unwrap();
    assert!(svg.contains(&format!("smaller residual sum): {better}")), "verdict {better} not shown");
}

/// The section is the row of beads nearest the sphere's z.
fn check_section(dir: &Path) {
    let beads = last_heights(dir);
    let z = last_body(dir, 0)[2];
    let row = beads.iter().map(|b| b.1).min_by(|a, b| (a - z).abs().total_cmp(&(b - z).abs())).unwrap();
    let n = beads.iter().filter(|b| (b.1 - row).abs() < 0.25).count();
    let svg = std::fs::read_to_string(dir.join("fig3d_section.svg")).unwrap();
    let label = format!("top-layer row at z = {row:.2} ({n} beads)");
    assert!(svg.contains(&label), "{label} not in fig3d_section.svg");
    assert_eq!(common::png_size(&dir.join("fig3d_section.png")), FIGURE_SIZE);
}

/// Frames of a GIF file, each decoded whole.
fn gif_frames(path: &Path) -> usize {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut n = 0;
    while d.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    n
}

#[test]
fn a_sphere_and_a_rod_get_a_top_view_a_section_and_a_movie() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("two");
    run(&sphere_and_rod(), &dir);
    let d = dir.to_str().unwrap();
    // Two bodies: no radial profile, but the top view and the section.
    let (code, out, err) = common::cheerios(&["analyze", d]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("fig3d_topview.png") && dir.join("fig3d_section.svg").is_file(), "{out}");
    assert!(!dir.join("fig3d_radial.png").exists());
    let (code, out, err) = common::cheerios(&["render", d]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("snapshot.png"), "{out}");
    check_rod_outline(&dir);
    // One frame per output time of surface.csv (t = 0, 5, ..., 30), or --max-frames of them
    // (evenly spaced, the last kept: 0, 15, 30 of 7 with at most 3).
    let surface = std::fs::read_to_string(dir.join("surface.csv")).unwrap();
    let mut times: Vec<&str> = surface.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    times.dedup();
    let outputs = times.len();
    assert_eq!(outputs, 7, "{times:?}");
    let (code, out, err) = common::cheerios(&["render", d, "--gif", "all.gif"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(&format!("({outputs} frames)")), "{out}");
    assert_eq!(gif_frames(&dir.join("all.gif")), outputs);
    let (code, _, err) = common::cheerios(&["render", d, "--gif", "three.gif", "--max-frames", "3"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(gif_frames(&dir.join("three.gif")), 3);
    let (code, _, err) = common::cheerios(&["render", d, "--gif", "three.gif", "--max-frames", "3"]);
    assert!(code == 2 && err.contains("--force"), "{code} {err}");
    // Without surface.csv: refused by name, exit 2, no panic, and no movie left behind.
    std::fs::remove_file(dir.join("surface.csv")).unwrap();
    for args in [vec!["render", d], vec!["render", d, "--gif", "x.gif"]] {
        let (code, _, err) = common::cheerios(&args);
        assert!(
            code == 2 && err.contains("surface.csv") && !err.contains("panicked"),
            "{args:?}: {code} {err}"
        );
    }
    assert!(!dir.join("x.gif").exists());
}

/// The rod's capsule reaches its two tips, centre ± (L/2 + R) along its axis from the
/// quaternion, and not the tips of the rod mirrored in x.
fn check_rod_outline(dir: &Path) {
    let img = Image::read(&dir.join("snapshot.png"));
    let spacing = json(&dir.join("summary.json"))["lattice"]["spacing"].as_f64().unwrap();
    let axes = Axes::of(&last_heights(dir), spacing, &img);
    let b = last_body(dir, 1);
    let (qw, qx, qy, qz) = (b[3], b[4], b[5], b[6]);
    // The body's x axis in the world (first column of the quaternion's rotation), in (x, z).
    let (ax, az) = (1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qz - qw * qy));
    let n = ax.hypot(az);
    let reach = 4.0 + 1.5;
    for s in [1.0, -1.0] {
        let tip = axes.pixel(b[0] + s * reach * ax / n, b[2] + s * reach * az / n);
        assert!(img.red_near(tip), "no outline at the rod's tip {tip:?}");
        let mirrored = axes.pixel(b[0] - s * reach * ax / n, b[2] + s * reach * az / n);
        assert!(!img.red_near(mirrored), "outline at the mirrored tip {mirrored:?}");
    }
}

/// `cheerios render --body K` of a 3D run: the section goes through body K's row (the data the
/// figure is drawn from: body 1's row is at its z, not body 0's, and holds other heights);
/// a body the run does not have is refused (exit 2, naming --body and the bodies 0 to 1),
/// as is --body with --gif or on a folder that is not 3D.
#[test]
fn the_cross_section_goes_through_the_body_asked_for() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("two");
    let second = "[[bodies]]\nshape = \"sphere\"\nradius = 2.0\nx = 21.0\nz = 6.0\n\n[run]";
    run(&SPHERE.replace("[run]", second), &dir);
    let run = cheerios::plot::slab_data::SlabRun::read(&dir).unwrap();
    let section = |k| cheerios::plot::slab::section_of(&run, k, "two").unwrap();
    let (s0, s1) = (section(0), section(1));
    let ((row0, z0), (row1, z1)) = (s0.row(), s1.row());
    let centre = |k: usize| run.frame_at(None).bodies[k].centre;
    assert!((z0 - centre(0)[2]).abs() < run.spacing && (z1 - centre(1)[2]).abs() < run.spacing, "{z0} {z1}");
    assert!((z0 - z1).abs() > 5.0, "two rows: {z0} {z1}");
    let heights = |row: &[&cheerios::io::format::HeightRow]| row.iter().map(|h| h.height).collect::<Vec<_>>();
    assert_ne!(heights(&row0), heights(&row1));
    // Each row is deepest under its own body.
    for (row, k) in [(&row0, 0), (&row1, 1)] {
        let low = row.iter().min_by(|a, b| a.height.total_cmp(&b.height)).unwrap();
        assert!((low.x - centre(k)[0]).abs() < 2.0, "body {k}: deepest at x = {}", low.x);
    }
    let e = cheerios::plot::slab::section_of(&run, 2, "two").err().unwrap();
    assert!(e.contains("0 to 1"), "{e}");

    let d = dir.to_str().unwrap();
    let (code, out, err) = common::cheerios(&["render", d, "--body", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("snapshot.png") && out.contains("section.png"), "{out}");
    assert!(common::png_size(&dir.join("section.png")).0 >= FIGURE_SIZE.0);
    std::fs::remove_file(dir.join("section.png")).unwrap();
    for (args, wanted) in [
        (vec!["render", d, "--body", "2"], "0 to 1"),
        (vec!["render", d, "--body", "1", "--gif", "m.gif"], "--gif"),
        (vec!["render", tmp.path().to_str().unwrap(), "--body", "0"], "3D"),
    ] {
        let (code, _, err) = common::cheerios(&args);
        assert!(
            code == 2 && err.contains("--body") && err.contains(wanted) && !err.contains("panicked"),
            "{args:?}: {code} {err}"
        );
    }
    assert!(!dir.join("section.png").exists() && !dir.join("m.gif").exists());
}
