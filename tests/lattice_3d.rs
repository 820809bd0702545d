//! The FCC slab of the 3D front (`gel::fcc`, docs/model.md "Three dimensions") against the
//! independent LAMMPS reference's geometry (`assets/reference/lammps-3d/geometry.json`, built
//! by its own generator, `make_inputs.py`, which finds bonds by a distance search of its own),
//! and against what an FCC slab must be: 12 neighbours in the bulk, 9 on the two free faces,
//! the second shell at a sqrt 2, ABC stacking.

use cheerios::gel::fcc::{build_fcc, FccSlab};
use cheerios::gel::Walls;

fn reference() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/reference/lammps-3d/geometry.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Bonds per bead.
fn coordination(s: &FccSlab) -> Vec<usize> {
    let mut n = vec![0; s.pos.len()];
    for b in &s.bonds {
        n[b[0] as usize] += 1;
        n[b[1] as usize] += 1;
    }
    n
}

/// Both LAMMPS slabs (nx = 40 and 60, nz = 46, H = 10, periodic in x and z): the same counts
/// of layers, beads, mobile beads and bonds, the same box and top layer to 1e-12 (both compute
/// from the same closed forms; 1e-12 allows the last bits of a different evaluation order), and
/// the ids of the reference's central hollow (LAMMPS's id - 1): three mutually bonded beads
/// whose centroid is where the reference puts its sphere (to 1e-9), which pins the id order
/// and the positions of the top layer.
#[test]
fn the_periodic_slab_is_the_lammps_references() {
    let g = reference();
    let a = g["r0"].as_f64().unwrap();
    for name in ["lone", "pair"] {
        let r = &g["scenarios"][name];
        let (nx, nz) = (r["nx"].as_f64().unwrap(), r["nz"].as_f64().unwrap());
        let s = build_fcc(
            a,
            nx * a,
            r["H"].as_f64().unwrap(),
            nz * a * 3f64.sqrt() / 2.0,
            Walls::Periodic,
            Walls::Periodic,
        )
        .unwrap();
        assert_eq!(s.layers as u64, r["layers"].as_u64().unwrap(), "{name}");
        assert_eq!(s.pos.len() as u64, r["beads"].as_u64().unwrap(), "{name}");
        assert_eq!(s.bonds.len() as u64, r["bonds"].as_u64().unwrap(), "{name}");
        let mobile = s.mobility.iter().filter(|m| m.iter().all(|&c| c == 1.0)).count();
        assert_eq!(mobile as u64, r["mobile"].as_u64().unwrap(), "{name}");
        let close =
            |x: f64, key: &str| assert!((x - r[key].as_f64().unwrap()).abs() < 1e-12, "{name}: {key} {x}");
        close(s.period_x.unwrap(), "W");
        close(s.period_z.unwrap(), "D");
        close(s.top_y, "y_top");
        // The hollow the reference puts its lone sphere over: three mutually bonded top beads.
        if name == "lone" {
            let ids: Vec<u32> = r["hollow_beads"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as u32 - 1)
                .collect();
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                assert!(
                    s.bonds.binary_search(&[ids[p].min(ids[q]), ids[p].max(ids[q])]).is_ok(),
                    "hollow bond {p}-{q}"
                );
            }
            let centroid = |c: usize| ids.iter().map(|&i| s.pos[i as usize][c]).sum::<f64>() / 3.0;
            let sphere = r["sphere"].as_array().unwrap();
            assert!((centroid(0) - sphere[0].as_f64().unwrap()).abs() < 1e-9);
            assert!((centroid(2) - sphere[2].as_f64().unwrap()).abs() < 1e-9);
        }
    }
}

/// A periodic slab: 12 neighbours in every inner layer, 9 in the bottom and top layers, and
/// no pair of unbonded beads closer than the second shell, a sqrt 2 (to 1e-9).
#[test]
fn an_fcc_bead_has_twelve_neighbours_and_its_second_shell_is_at_a_sqrt_2() {
    let a = 1.0;
    let s = build_fcc(a, 12.0, 5.0, 6.0 * 3f64.sqrt(), Walls::Periodic, Walls::Periodic).unwrap();
    let n = coordination(&s);
    for r in &s.rows {
        let want = if r.layer == 0 || r.layer == s.layers - 1 { 9 } else { 12 };
        assert!((r.first..r.first + r.len).all(|i| n[i] == want), "layer {} row {}", r.layer, r.row);
    }
    let (p, q) = (s.period_x.unwrap(), s.period_z.unwrap());
    let mut closest = f64::INFINITY;
    for i in 0..s.pos.len() {
        for j in i + 1..s.pos.len() {
            if s.bonds.binary_search(&[i as u32, j as u32]).is_ok() {
                continue;
            }
            let d = |c: usize, per: Option<f64>| {
                let x = s.pos[j][c] - s.pos[i][c];
                per.map_or(x, |p| x - p * (x / p).round())
            };
            closest =
                closest.min((d(0, Some(p)).powi(2) + d(1, None).powi(2) + d(2, Some(q)).powi(2)).sqrt());
        }
    }
    assert!((closest - 2f64.sqrt() * a).abs() < 1e-9, "closest unbonded pair at {closest}");
}

/// ABC stacking: layer j + 3 is layer j lifted by 3 layer spacings, bead for bead; layers j and
/// j + 1 never share an (x, z) site.
#[test]
fn layers_stack_abc() {
    let s = build_fcc(1.0, 10.0, 6.0, 5.0 * 3f64.sqrt(), Walls::Periodic, Walls::Periodic).unwrap();
    let layer = |j: usize| -> Vec<(i64, i64)> {
        let mut v: Vec<(i64, i64)> = s
            .rows
            .iter()
            .filter(|r| r.layer == j)
            .flat_map(|r| r.first..r.first + r.len)
            .map(|i| ((s.pos[i][0] * 1e6).round() as i64, (s.pos[i][2] * 1e6).round() as i64))
            .collect();
        v.sort();
        v
    };
    assert!(s.layers >= 5);
    for j in 0..s.layers - 3 {
        assert_eq!(layer(j), layer(j + 3), "layer {j} and {}", j + 3);
        assert!(
            layer(j).iter().all(|p| layer(j + 1).binary_search(p).is_err()),
            "layers {j}, {} overlap",
            j + 1
        );
    }
}

/// Walls that are not periodic: inner beads still have 12 neighbours, beads on the faces
/// fewer; pinned walls hold every component of the side beads, rollers only the one across
/// the wall; the bottom layer never moves.
#[test]
fn walled_slabs_hold_their_faces() {
    let s = build_fcc(1.0, 8.0, 4.0, 7.0, Walls::Pinned, Walls::Roller).unwrap();
    let n = coordination(&s);
    let (lo_x, hi_x) = (0.0 + 1.1, 8.0 - 1.1);
    let (lo_z, hi_z) = (1.1, 7.0 - 1.1);
    let top = s.top_y - 0.1;
    for (i, p) in s.pos.iter().enumerate() {
        let inner = p[0] > lo_x && p[0] < hi_x && p[2] > lo_z && p[2] < hi_z && p[1] > 0.1 && p[1] < top;
        if inner {
            assert_eq!(n[i], 12, "inner bead {i} at {p:?}");
        }
        assert!(n[i] <= 12);
    }
    for r in &s.rows {
        for i in r.first..r.first + r.len {
            let m = s.mobility[i];
            if r.layer == 0 {
                assert_eq!(m, [0.0; 3]);
            } else if i == r.first || i == r.first + r.len - 1 {
                assert_eq!(m, [0.0; 3], "x walls are pinned");
            } else if r.row == 0 {
                assert_eq!(m, [1.0, 1.0, 0.0], "z walls are rollers");
            }
        }
    }
    assert!(build_fcc(1.0, 0.2, 4.0, 7.0, Walls::Periodic, Walls::Free).is_err(), "no whole period in x");
}

/// The largest eigenvalue of M^-1 H of a built slab (power iteration on its bond Hessian,
/// the bottom layer pinned), from the bonds at their built length a.
fn slab_rate(s: &FccSlab, along: f64, across: f64, mass: f64) -> f64 {
    let n = s.pos.len();
    let (px, pz) = (s.period_x, s.period_z);
    let unit: Vec<[f64; 3]> = s
        .bonds
        .iter()
        .map(|&[i, j]| {
            let mut d: [f64; 3] = std::array::from_fn(|c| s.pos[j as usize][c] - s.pos[i as usize][c]);
            for (c, p) in [(0, px), (2, pz)] {
                if let Some(p) = p {
                    d[c] -= p * (d[c] / p).round();
                }
            }
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            d.map(|x| x / r)
        })
        .collect();
    let mut v: Vec<f64> = (0..3 * n).map(|k| ((k * 7919) % 1013) as f64 / 1013.0 - 0.5).collect();
    let mut rate = 0.0;
    for _ in 0..400 {
        let mut hv = vec![0.0; 3 * n];
        for (&[i, j], u) in s.bonds.iter().zip(&unit) {
            let (i, j) = (i as usize, j as usize);
            let dv: [f64; 3] = std::array::from_fn(|c| v[3 * j + c] - v[3 * i + c]);
            let along_dv = u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2];
            for c in 0..3 {
                let f = along * along_dv * u[c] + across * (dv[c] - along_dv * u[c]);
                hv[3 * i + c] -= f;
                hv[3 * j + c] += f;
            }
        }
        for (k, h) in hv.iter_mut().enumerate() {
            *h *= s.mobility[k / 3][k % 3] / mass;
        }
        let norm = hv.iter().map(|x| x * x).sum::<f64>().sqrt();
        rate = norm / v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v = hv.iter().map(|x| x / norm).collect();
    }
    rate
}

/// The FCC band edge (`force::stability::fcc_band_edge_rate`, the 3D time-step bound):
/// - on the stress-free slab it is 8 k / m, k the bond's along-bond stiffness at r0 (the
///   maximum of the dynamical matrix sits at the phase (0, 0, pi), a sample; the margin is
///   the function's 1e-3 for smooth maxima between samples);
/// - it bounds the built slab's own largest mode from above (the slab's Hessian is a
///   principal submatrix of the lattice's with some PSD bond blocks removed), and a slab of
///   16 layers comes within 3 % of it (its modes are standing waves of the lattice's; the
///   layer-alternating mode of the maximum is cut short by the two faces);
/// - under tension (a = 1.02 r0) the transverse term raises it, still above the slab's.
#[test]
fn the_fcc_band_edge_bounds_the_slab_and_is_8k_over_m_stress_free() {
    use cheerios::force::stability::fcc_band_edge_rate;
    let (k, l, m) = (2000.0, 1.0, 1.0);
    let r0 = reference()["r0"].as_f64().unwrap();
    let along = k - 42.0 / r0.powi(8);
    let rate = fcc_band_edge_rate(k, l, r0, m);
    let ratio = rate / (8.0 * along / m);
    assert!((1.0..=1.0 + 1.0e-3 + 1e-12).contains(&ratio), "band edge {rate} against 8k/m: {ratio}");
    // 8 x 4 periods of the layer, 16 layers, at spacing a.
    let slab_at = |a: f64| {
        let (height, length) = (15.0 * a * (2.0f64 / 3.0).sqrt(), 4.0 * 3f64.sqrt() * a);
        build_fcc(a, 8.0 * a, height, length, Walls::Periodic, Walls::Periodic).unwrap()
    };
    let slab = slab_at(r0);
    assert_eq!(slab.layers, 16);
    let finite = slab_rate(&slab, along, 0.0, m);
    println!("stress-free: slab {finite:.2}, band edge {rate:.2}, 8k/m {:.2}", 8.0 * along / m);
    assert!(finite <= rate && finite >= 0.97 * rate / (1.0 + 1e-3), "slab {finite}, band edge {rate}");
    let a = 1.02 * r0;
    let stretched = slab_at(a);
    let du = k * (a - l) + 6.0 / a.powi(7);
    let tense = fcc_band_edge_rate(k, l, a, m);
    let finite = slab_rate(&stretched, k - 42.0 / a.powi(8), du / a, m);
    assert!(
        finite <= tense && tense > 8.0 * (k - 42.0 / a.powi(8)),
        "stretched: slab {finite}, band edge {tense}"
    );
}
