//! The lattices' elastic constants of `cheerios::units` against strain tests of a small gel,
//! periodic in x, with the library's own bond term (the r^-6 term included): a simple shear
//! and a confined compression (the top row moved and held, the inside relaxed by FIRE, the
//! modulus read from the force on the top row), and an isotropic compression (the energy of
//! one bulk row of a uniformly scaled lattice).

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::gel::lattice::{build, Lattice};
use cheerios::gel::{LatticeKind, Walls};
use cheerios::relax::fire::{Fire, FireParams};
use cheerios::units::{elastic_constants, ElasticConstants};
use rapier2d_f64::math::Vector;

const COLUMNS: usize = 8;
const L: f64 = 1.0;

fn row_pitch(kind: LatticeKind, a: f64) -> f64 {
    match kind {
        LatticeKind::Triangular => a * 3f64.sqrt() / 2.0,
        LatticeKind::Square => a,
    }
}

/// A periodic gel of `rows` rows at spacing a, and its bonds.
fn gel(kind: LatticeKind, k: f64, a: f64, rows: usize) -> (Lattice, BondTerm) {
    let depth = (rows - 1) as f64 * row_pitch(kind, a);
    let lat = build(kind, a, COLUMNS as f64 * a, depth, Walls::Periodic);
    assert_eq!(lat.rows.len(), rows);
    let rest = lat.bond_scale.iter().map(|s| s * L).collect();
    let bonds = BondTerm::new(lat.bonds.clone(), rest, k, L, lat.info.period, lat.pos.len());
    (lat, bonds)
}

/// Moves the top row by `shift` and holds it there (the bottom row is pinned), relaxes the
/// rest by FIRE until every free force is below 1e-11, and returns the force per length of
/// period that holds the top row.
fn traction(lat: &Lattice, bonds: &BondTerm, shift: Vector) -> Vector {
    let n = lat.pos.len();
    let mut free: Vec<f64> = lat.mobility.iter().flat_map(|m| [m.x, m.y]).collect();
    for &i in &lat.surface {
        free[2 * i] = 0.0;
        free[2 * i + 1] = 0.0;
    }
    let mut x: Vec<f64> = lat.pos.iter().flat_map(|p| [p.x, p.y]).collect();
    for &i in &lat.surface {
        x[2 * i] += shift.x;
        x[2 * i + 1] += shift.y;
    }
    let forces = |x: &[f64]| {
        let pos: Vec<Vector> = x.chunks(2).map(|c| Vector::new(c[0], c[1])).collect();
        let mut f = vec![Vector::ZERO; n];
        bonds.accumulate_with(&pos, &mut f, false);
        f
    };
    // dt below the MD bound 2 / sqrt(8 K) of the stiffest mode (K <= 2000: 0.0158).
    let mut fire = Fire::new(FireParams::new(0.001, 0.01), 2 * n);
    let mass = vec![1.0; 2 * n];
    for step in 0.. {
        let f: Vec<f64> = forces(&x).iter().flat_map(|f| [f.x, f.y]).zip(&free).map(|(f, m)| f * m).collect();
        if f.iter().fold(0.0f64, |m, f| m.max(f.abs())) < 1e-11 {
            break;
        }
        assert!(step < 200_000, "FIRE did not converge");
        fire.step(&mut x, &f, &mass);
    }
    let f = forces(&x);
    let held: Vector = lat.surface.iter().map(|&i| f[i]).sum();
    -held / lat.info.period.unwrap()
}

/// (shear, uniaxial) moduli measured by central differences of +-1e-4 strain (the O(strain^2)
/// error of the difference is ~1e-8 of the modulus).
fn measure(kind: LatticeKind, k: f64, a: f64) -> (f64, f64) {
    let rows = 9;
    let (lat, bonds) = gel(kind, k, a, rows);
    let h = (rows - 1) as f64 * row_pitch(kind, a);
    let strain = 1e-4;
    let d = |v: Vector| {
        let plus = traction(&lat, &bonds, v * h);
        let minus = traction(&lat, &bonds, -v * h);
        (plus - minus) / (2.0 * strain)
    };
    let shear = d(Vector::new(strain, 0.0));
    let uniaxial = d(Vector::new(0.0, strain));
    assert!(shear.y.abs() < 1e-6 * shear.x && uniaxial.x.abs() < 1e-6 * uniaxial.y, "{shear} {uniaxial}");
    (shear.x, uniaxial.y)
}

/// The bulk modulus: (1/4) d2W/deps2 under x -> (1 + eps) x, W the energy per area of one
/// bulk row (a 10-row gel less a 9-row one), by a central second difference at eps = 1e-3.
fn measure_bulk(kind: LatticeKind, k: f64, a: f64) -> f64 {
    let row_energy = |eps: f64| {
        let energy = |rows: usize| {
            let (lat, _) = gel(kind, k, a, rows);
            let rest = lat.bond_scale.iter().map(|s| s * L).collect();
            let period = lat.info.period.map(|p| p * (1.0 + eps));
            let bonds = BondTerm::new(lat.bonds.clone(), rest, k, L, period, lat.pos.len());
            let pos: Vec<Vector> = lat.pos.iter().map(|p| *p * (1.0 + eps)).collect();
            bonds.accumulate_with(&pos, &mut vec![Vector::ZERO; pos.len()], false)
        };
        (energy(10) - energy(9)) / (COLUMNS as f64 * a * row_pitch(kind, a))
    };
    let eps = 1e-3;
    (row_energy(eps) - 2.0 * row_energy(0.0) + row_energy(-eps)) / (4.0 * eps * eps)
}

fn close(what: &str, measured: f64, analytic: f64, tolerance: f64) {
    let rel = (measured / analytic - 1.0).abs();
    println!("{what}: measured {measured:.6}, analytic {analytic:.6}, relative difference {rel:.1e}");
    assert!(rel < tolerance, "{what}: measured {measured}, analytic {analytic} ({rel:.1e})");
}

/// The gel is a Bravais lattice between two held rows, so its relaxed state is the affine one
/// and the strain tests measure the infinite lattice's constants exactly: the tolerance 1e-6
/// covers FIRE's 1e-11 residual (1e-7 of the traction) and the strain's O(1e-8). The
/// pre-stress shares tested against are 1e-2 and more, so a missing term fails.
fn check(kind: LatticeKind, k: f64, a: f64) -> ElasticConstants {
    let c = elastic_constants(kind, k, L, a);
    let (shear, uniaxial) = measure(kind, k, a);
    let name = format!("{kind:?} K={k} a={a:.6}");
    close(&format!("{name} shear"), shear, c.shear, 1e-6);
    close(&format!("{name} uniaxial"), uniaxial, c.uniaxial, 1e-6);
    // The second difference in eps = 1e-3 is exact to O(eps^2) = 1e-6 of B, rounding 1e-9.
    close(&format!("{name} bulk"), measure_bulk(kind, k, a), c.bulk, 1e-5);
    c
}

#[test]
fn triangular_lattice_at_r0_matches_cauchy_born() {
    for k in [2000.0, 500.0] {
        let r0 = rest_length(k, L, L).unwrap();
        let c = check(LatticeKind::Triangular, k, r0);
        // Stress-free and isotropic: the Cauchy relation gives B = M - mu.
        assert!(c.prestress.abs() < 1e-9 && (c.bulk / (c.uniaxial - c.shear) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn prestressed_triangular_lattice_carries_its_tension_into_the_moduli() {
    // a = L: every bond pulls with phi'(L) = 6/L; the pre-stress sqrt3 * 6 = 10.4 is 1.2 % of
    // mu, 1e4 times the tolerance, so leaving the phi'/r term out of A would fail.
    let c = check(LatticeKind::Triangular, 2000.0, L);
    assert!((c.prestress / c.shear - 0.0121).abs() < 5e-4, "{c:?}");
}

#[test]
fn square_lattice_with_its_squeezed_diagonals_matches_cauchy_born() {
    for k in [2000.0, 500.0] {
        let r0 = rest_length(k, L, L).unwrap();
        let c = check(LatticeKind::Square, k, r0);
        assert!(c.prestress < -1.0, "the diagonals are squeezed: {c:?}");
    }
}
