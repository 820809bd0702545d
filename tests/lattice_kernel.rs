//! The structured lattice kernel (`cheerios::kernel`) against the generic bond list, bit for
//! bit: its stencil is the lattice's bond set; its forces, energy and fused step equal the
//! canonical-order reference (`kernel::reference`) followed by the library's leap-frog, on
//! every SIMD path and thread count; its forces are minus the gradient of its energy; the
//! step reports the fastest bead (and NaN) correctly.

mod common;

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::force::GelForce;
use cheerios::gel::lattice::{self, Lattice};
use cheerios::gel::store::BeadStore;
use cheerios::integrate::ArrayBeads;
use cheerios::kernel::reference::{bond_force, CanonicalBonds};
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog, SimdPath, Threading};
use cheerios::scenario::{LatticeKind, Walls};
use cheerios::util::SplitMix64;
use rapier2d_f64::math::Vector;

const K: f64 = 2000.0;
const PARAMS: BondParams = BondParams { stiffness: K, bond_length: 1.0, lj_length: 1.0 };
const MASS: f64 = 1.0;
const DAMPING: f64 = 10.0;
const DT: f64 = 0.01;

const KINDS: [LatticeKind; 2] = [LatticeKind::Triangular, LatticeKind::Square];
const WALLS: [Walls; 4] = [Walls::Pinned, Walls::Roller, Walls::Free, Walls::Periodic];

fn spacing() -> f64 {
    rest_length(K, 1.0, 1.0).unwrap()
}

fn build(kind: LatticeKind, walls: Walls, width: f64, depth: f64) -> Lattice {
    lattice::build(kind, spacing(), width, depth, walls)
}

/// A random state of a lattice: beads jittered by up to 3 % of a spacing, random velocities,
/// random external forces (coupling-sized), as a store and as the generic `Gel`.
struct Case {
    label: String,
    store: BeadStore,
    gel: ArrayBeads,
    external: Vec<Vector>,
    body: Vector,
}

fn case(kind: LatticeKind, walls: Walls, width: f64, depth: f64, seed: u64) -> Case {
    let l = build(kind, walls, width, depth);
    let mut rng = SplitMix64::new(seed);
    let mut r = move || rng.next_f64() - 0.5;
    let a = l.info.spacing;
    let n = l.pos.len();
    let pos: Vec<Vector> = l.pos.iter().map(|p| *p + Vector::new(r(), r()) * (0.06 * a)).collect();
    let vel: Vec<Vector> = (0..n).map(|_| Vector::new(r(), r()) * 0.1).collect();
    let external: Vec<Vector> = (0..n).map(|_| Vector::new(r(), r()) * 10.0).collect();
    let body = if seed % 2 == 0 { Vector::new(0.0, -0.35) } else { Vector::ZERO };
    let mut store = BeadStore::from_lattice(&l);
    for i in 0..n {
        store.set_position(i, pos[i]);
        store.set_velocity(i, vel[i]);
    }
    let label = format!("{kind:?} {walls:?} width {width} depth {depth} ({n} beads, {} rows)", l.rows.len());
    let mut gel = ArrayBeads::from_lattice(&l, MASS, DAMPING);
    gel.pos = pos;
    gel.vel = vel;
    Case { label, store, gel, external, body }
}

fn add_external(store: &mut BeadStore, external: &[Vector]) {
    for (i, f) in external.iter().enumerate() {
        store.add_force(i, *f);
    }
}

fn kernel(kind: LatticeKind, walls: Walls, width: f64, depth: f64, options: KernelOptions) -> LatticeKernel {
    LatticeKernel::new(&build(kind, walls, width, depth), PARAMS, options).unwrap()
}

fn reference(kind: LatticeKind, walls: Walls, width: f64, depth: f64) -> CanonicalBonds {
    CanonicalBonds::new(&build(kind, walls, width, depth), PARAMS)
}

fn bits(v: impl Iterator<Item = Vector>) -> Vec<[u64; 2]> {
    v.map(|p| [p.x.to_bits(), p.y.to_bits()]).collect()
}

fn first_difference(a: &[[u64; 2]], b: &[[u64; 2]]) -> Option<usize> {
    a.iter().zip(b).position(|(x, y)| x != y)
}

fn available_paths() -> Vec<SimdPath> {
    common::simd_paths_to_compare()
}

/// Widths from narrower than one vector (3-7 beads per row) to several vectors, odd and even
/// bead counts, and a width that is not a whole number of spacings.
const WIDTHS: [f64; 9] = [2.0, 3.0, 4.0, 6.0, 7.0, 8.0, 16.0, 23.0, 17.4];

#[test]
fn the_stencil_is_exactly_the_lattices_bond_set() {
    let mut checked = 0;
    for kind in KINDS {
        for walls in WALLS {
            for width in WIDTHS.iter().copied().chain([100.0, 0.6, 1.0]) {
                for depth in [0.0, 1.0, 2.0, 5.0] {
                    let l = build(kind, walls, width, depth);
                    let narrow_periodic = walls == Walls::Periodic && l.rows[0].len < 3;
                    let k = LatticeKernel::new(&l, PARAMS, KernelOptions::default());
                    if narrow_periodic {
                        assert!(k.is_err(), "a periodic row of {} beads must be refused", l.rows[0].len);
                        continue;
                    }
                    let k = k.unwrap_or_else(|e| panic!("{kind:?} {walls:?} {width} x {depth}: {e}"));
                    let mut ours = k.bonds();
                    let mut theirs: Vec<([u32; 2], f64)> = l
                        .bonds
                        .iter()
                        .zip(&l.bond_scale)
                        .map(|(&[a, b], &s)| ([a.min(b), a.max(b)], s))
                        .collect();
                    ours.sort_by_key(|b| b.0);
                    theirs.sort_by_key(|b| b.0);
                    assert_eq!(ours, theirs, "{kind:?} {walls:?} {width} x {depth}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 80);
}

/// Forces, energy, and one fused step (positions, velocities, the reported bead), on every
/// lattice, wall and width, on every SIMD path, against the reference and `leapfrog_step`.
#[test]
fn structured_kernel_equals_the_generic_reference_bit_for_bit() {
    let lf = Leapfrog::new(MASS, DAMPING, DT);
    let paths = available_paths();
    let mut seed = 1;
    for kind in KINDS {
        for walls in WALLS {
            for width in WIDTHS {
                let depth = 4.0;
                seed += 1;
                let mut c = case(kind, walls, width, depth, seed);
                if walls == Walls::Periodic && c.store.rows()[0].len < 3 {
                    continue;
                }
                let generic = reference(kind, walls, width, depth);
                let mut want_f = vec![Vector::ZERO; c.gel.len()];
                let want_e = generic.forces(&c.gel.pos, &c.external, c.body, &mut want_f);
                let mut gel = c.gel.clone();
                let ((moved, bead), e_step) = generic.step(&mut gel, &c.external, c.body, DT);
                assert_eq!(e_step.to_bits(), want_e.to_bits());
                for &path in &paths {
                    let label = format!("{} on {path}", c.label);
                    let mut k = kernel(
                        kind,
                        walls,
                        width,
                        depth,
                        KernelOptions { simd: Some(path), ..Default::default() },
                    );
                    let mut f = vec![Vector::ZERO; c.gel.len()];
                    let mut store = c.store.clone();
                    add_external(&mut store, &c.external);
                    let e = k.evaluate(&mut store, c.body, &mut f);
                    assert_eq!(e.to_bits(), want_e.to_bits(), "{label}: energy {e} vs {want_e}");
                    let (ours, theirs) = (bits(f.iter().copied()), bits(want_f.iter().copied()));
                    if let Some(i) = first_difference(&ours, &theirs) {
                        panic!("{label}: force on bead {i}: {:?} vs {:?}", f[i], want_f[i]);
                    }
                    assert!(
                        store.external_force(0) == Vector::ZERO,
                        "{label}: evaluate leaves the accumulator zeroed"
                    );
                    // The fused step from the same state.
                    let mut store = c.store.clone();
                    add_external(&mut store, &c.external);
                    let report = k.step(&mut store, &lf, c.body, true);
                    assert_eq!(
                        report.energy.map(f64::to_bits),
                        Some(want_e.to_bits()),
                        "{label}: step energy"
                    );
                    let (ours, theirs) = (bits(store.positions()), bits(gel.pos.iter().copied()));
                    if let Some(i) = first_difference(&ours, &theirs) {
                        panic!("{label}: position of bead {i} after a step");
                    }
                    let (ours, theirs) = (bits(store.velocities()), bits(gel.vel.iter().copied()));
                    if let Some(i) = first_difference(&ours, &theirs) {
                        panic!("{label}: velocity of bead {i} after a step");
                    }
                    assert_eq!(report.max_displacement.to_bits(), moved.to_bits(), "{label}: displacement");
                    assert_eq!(report.bead, bead, "{label}: fastest bead");
                    assert!(
                        store.external_force(c.gel.len() - 1) == Vector::ZERO,
                        "{label}: accumulator zeroed"
                    );
                }
                c.store.clear_forces();
            }
        }
    }
}

/// Many steps in a row with fresh external forces each step: trajectories stay identical
/// (ghost copies and the accumulator are carried correctly from step to step).
#[test]
fn fused_steps_follow_the_reference_trajectory() {
    let lf = Leapfrog::new(MASS, DAMPING, DT);
    for (kind, walls, width) in [
        (LatticeKind::Triangular, Walls::Periodic, 13.0),
        (LatticeKind::Square, Walls::Periodic, 5.0),
        (LatticeKind::Triangular, Walls::Roller, 20.0),
        (LatticeKind::Square, Walls::Free, 9.0),
    ] {
        let c = case(kind, walls, width, 6.0, 77);
        let generic = reference(kind, walls, width, 6.0);
        let mut k = kernel(kind, walls, width, 6.0, KernelOptions::default());
        let (mut store, mut gel) = (c.store.clone(), c.gel.clone());
        let mut rng = SplitMix64::new(5);
        for step in 0..50 {
            let ext: Vec<Vector> = (0..gel.len())
                .map(|_| Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 20.0)
                .collect();
            let ((moved, bead), _) = generic.step(&mut gel, &ext, c.body, DT);
            add_external(&mut store, &ext);
            let r = k.step(&mut store, &lf, c.body, false);
            assert_eq!(
                (r.max_displacement.to_bits(), r.bead),
                (moved.to_bits(), bead),
                "{} step {step}",
                c.label
            );
            assert_eq!(bits(store.positions()), bits(gel.pos.iter().copied()), "{} step {step}", c.label);
            assert_eq!(bits(store.velocities()), bits(gel.vel.iter().copied()), "{} step {step}", c.label);
        }
    }
}

/// Every SIMD path gives the scalar path's bits over a run, on a gel of many blocks per row.
#[test]
fn every_simd_path_equals_the_scalar_path() {
    let lf = Leapfrog::new(MASS, DAMPING, DT);
    for (kind, walls) in [(LatticeKind::Triangular, Walls::Pinned), (LatticeKind::Square, Walls::Periodic)] {
        let c = case(kind, walls, 41.0, 10.0, 3);
        let run = |path: SimdPath| {
            let mut k =
                kernel(kind, walls, 41.0, 10.0, KernelOptions { simd: Some(path), ..Default::default() });
            let mut store = c.store.clone();
            let mut energies = Vec::new();
            for _ in 0..30 {
                add_external(&mut store, &c.external);
                let r = k.step(&mut store, &lf, c.body, true);
                energies.push((r.energy.unwrap().to_bits(), r.max_displacement.to_bits(), r.bead));
            }
            (bits(store.positions()), bits(store.velocities()), energies)
        };
        let scalar = run(SimdPath::Scalar);
        for path in available_paths().into_iter().filter(|&p| p != SimdPath::Scalar) {
            assert!(run(path) == scalar, "{kind:?} {walls:?}: {path} differs from scalar");
        }
    }
}

/// 1, 2 and 3 threads (both ways of running them) give the same bits, on gels of many rows
/// per band, including a band of a single row.
#[test]
fn thread_counts_give_identical_bits() {
    let lf = Leapfrog::new(MASS, DAMPING, DT);
    for (kind, walls, width, depth) in [
        (LatticeKind::Triangular, Walls::Pinned, 60.0, 20.0),
        (LatticeKind::Square, Walls::Periodic, 30.0, 12.0),
        (LatticeKind::Triangular, Walls::Periodic, 10.0, 1.0), // 2 rows: a one-row band
    ] {
        let c = case(kind, walls, width, depth, 8);
        let run = |threads: usize, threading: Threading| {
            let options = KernelOptions { threads, threading, ..Default::default() };
            let mut k = kernel(kind, walls, width, depth, options);
            let mut store = c.store.clone();
            let mut out = Vec::new();
            for step in 0..20 {
                add_external(&mut store, &c.external);
                let r = k.step(&mut store, &lf, c.body, step % 2 == 0);
                out.push((r.energy.map(f64::to_bits), r.max_displacement.to_bits(), r.bead));
            }
            add_external(&mut store, &c.external);
            let mut f = vec![Vector::ZERO; store.len()];
            let e = k.evaluate(&mut store, c.body, &mut f);
            (
                bits(store.positions()),
                bits(store.velocities()),
                bits(f.into_iter()),
                e.to_bits(),
                out,
                k.threads(),
            )
        };
        let one = run(1, Threading::SpinBarrier);
        for threads in [2, 3] {
            for threading in [Threading::SpinBarrier, Threading::Rayon] {
                let many = run(threads, threading);
                assert_eq!(many.5, threads.min(c.store.rows().len()));
                assert!(
                    many.0 == one.0 && many.1 == one.1,
                    "{kind:?} {walls:?}: {threads} threads ({threading:?})"
                );
                assert!(
                    many.2 == one.2 && many.3 == one.3 && many.4 == one.4,
                    "{kind:?} {walls:?}: {threads} threads"
                );
            }
        }
    }
}

/// Central differences of the kernel's energy (see tests/forces.rs for the tolerance).
#[test]
fn kernel_forces_are_minus_the_energy_gradient() {
    for (kind, walls) in [
        (LatticeKind::Triangular, Walls::Pinned),
        (LatticeKind::Square, Walls::Free),
        (LatticeKind::Triangular, Walls::Periodic),
        (LatticeKind::Square, Walls::Periodic),
    ] {
        let c = case(kind, walls, 8.0, 4.0, 1); // odd seed: no body force
        let mut k = kernel(kind, walls, 8.0, 4.0, KernelOptions::default());
        let mut store = c.store.clone();
        let n = store.len();
        let mut f = vec![Vector::ZERO; n];
        k.evaluate(&mut store, Vector::ZERO, &mut f);
        let h = 1e-6;
        let mut checked = 0;
        for (i, fi) in f.iter().enumerate() {
            for axis in 0..2 {
                let p = store.position(i);
                let mut energy_at = |q: Vector| {
                    store.set_position(i, q);
                    let mut scratch = vec![Vector::ZERO; n];
                    k.evaluate(&mut store, Vector::ZERO, &mut scratch)
                };
                let mut step = Vector::ZERO;
                step[axis] = h;
                let (up, down) = (energy_at(p + step), energy_at(p - step));
                store.set_position(i, p);
                let fd = -(up - down) / (2.0 * h);
                let tol = 1e-5 * fi[axis].abs().max(fd.abs()) + 1e-6;
                assert!(
                    (fi[axis] - fd).abs() < tol,
                    "{kind:?} {walls:?} bead {i} axis {axis}: {} vs {fd}",
                    fi[axis]
                );
                checked += (fd.abs() > 1e-3) as usize;
            }
        }
        assert!(checked > n / 2, "{kind:?} {walls:?}: forces too small to check anything");
        let total: Vector = f.iter().copied().sum();
        assert!(total.length() < 1e-9, "{kind:?} {walls:?}: bond forces sum to {total:?}");
    }
}

/// The fastest bead is reported with the first id on ties, and a NaN always wins (the first
/// NaN in id order); on periodic rows too, where a row's first block is updated last.
#[test]
fn the_step_reports_the_fastest_bead_and_nan() {
    let lf = Leapfrog::new(MASS, 0.0, DT);
    for walls in [Walls::Free, Walls::Periodic] {
        let (kind, width, depth) = (LatticeKind::Triangular, 30.0, 8.0);
        let l = build(kind, walls, width, depth);
        let n = l.pos.len();
        let row = l.rows[3]; // a mobile row; columns 2 and 10 share a lane, in blocks 0 and 1
        let (c2, c10) = (row.first + 2, row.first + 10);
        let mut k = LatticeKernel::new(&l, PARAMS, KernelOptions::threads(2)).unwrap();
        let fresh = BeadStore::from_lattice(&l);
        // A stress-free lattice at rest: every bond force is ~1e-13, so velocities set here
        // are what the step keeps (keep = 1 without damping), up to that.
        let mut run = |set: &[(usize, Vector)], force: &[(usize, Vector)]| {
            let mut s = fresh.clone();
            for &(i, v) in set {
                s.set_velocity(i, v);
            }
            for &(i, f) in force {
                s.add_force(i, f);
            }
            k.step(&mut s, &lf, Vector::ZERO, false)
        };
        let r = run(&[(200, Vector::new(3.0, 4.0)), (17, Vector::new(0.0, 1.0))], &[]);
        assert_eq!(r.bead, 200, "{walls:?}");
        assert!((r.max_displacement - 5.0 * DT).abs() < 1e-9);
        // Equal speeds (exactly: the ~1e-15 kick of the bond forces is below half an ulp of
        // 1024): the lower id wins, wherever the beads are in the lanes and bands.
        let v = Vector::new(0.0, 1024.0);
        for pair in [(45usize, 280usize), (n - 2, n - 1), (40, 41), (c2, c10)] {
            let r = run(&[(pair.1, v), (pair.0, v)], &[]);
            assert_eq!(r.bead, pair.0, "{walls:?}: tie between {pair:?}");
        }
        let nan = Vector::new(f64::NAN, 0.0);
        let r = run(&[(250, Vector::new(100.0, 0.0))], &[(n - 3, nan), (123, nan)]);
        assert!(r.max_displacement.is_nan());
        assert_eq!(r.bead, 123, "{walls:?}");
        let r = run(&[], &[(c10, nan), (c2, nan)]);
        assert_eq!(r.bead, c2, "{walls:?}: NaNs in one lane");
        let r = run(&[], &[(0, Vector::new(0.0, f64::NAN))]);
        assert!(r.max_displacement.is_nan());
        assert_eq!(r.bead, 0);
        // At rest: ~0.
        let r = run(&[], &[]);
        assert!(r.max_displacement < 1e-9);
    }
}

/// `reference::bond_force` (the expression the kernel vectorises) is `BondTerm`'s, bit for bit.
#[test]
fn the_reference_bond_expression_is_bond_terms() {
    let mut rng = SplitMix64::new(21);
    for period in [None, Some(7.0)] {
        for _ in 0..500 {
            let a = Vector::new(7.0 * rng.next_f64(), rng.next_f64());
            let b = a + Vector::new(rng.next_f64() * 2.0 - 1.0, rng.next_f64() * 2.0 - 1.0) * 1.5;
            let b = Vector::new(b.x.rem_euclid(7.0), b.y);
            let rest = if rng.next_f64() < 0.5 { 1.0 } else { std::f64::consts::SQRT_2 };
            let mut term = BondTerm::new(vec![[0, 1]], vec![rest], K, 1.0, period, 2);
            let mut f = [Vector::ZERO; 2];
            let e = term.accumulate(&[a, b], &mut f);
            let (e2, f2) = bond_force(a, b, rest, K, 1.0, period);
            assert_eq!(
                (e.to_bits(), f[0].x.to_bits(), f[0].y.to_bits()),
                (e2.to_bits(), f2.x.to_bits(), f2.y.to_bits())
            );
        }
    }
}

/// On the paper's gel (non-periodic, under two of `BondTerm`'s blocks) the canonical order is
/// `BondTerm`'s own: its forces are the same bits. (On periodic or larger gels they are not;
/// see the `kernel` docs.)
#[test]
fn the_canonical_order_is_bond_terms_on_the_papers_gel() {
    let c = case(LatticeKind::Triangular, Walls::Pinned, 100.0, 40.0, 9);
    let l = build(LatticeKind::Triangular, Walls::Pinned, 100.0, 40.0);
    let mut term = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), K, 1.0, None, l.pos.len());
    let mut f = vec![Vector::ZERO; l.pos.len()];
    term.accumulate(&c.gel.pos, &mut f);
    let mut g = vec![Vector::ZERO; l.pos.len()];
    reference(LatticeKind::Triangular, Walls::Pinned, 100.0, 40.0).forces(
        &c.gel.pos,
        &vec![Vector::ZERO; l.pos.len()],
        Vector::ZERO,
        &mut g,
    );
    assert_eq!(bits(f.into_iter()), bits(g.into_iter()));
}

/// Where the orders differ (periodic seams), `BondTerm` and the reference agree to rounding:
/// the same physics summed in another order.
#[test]
fn bond_term_and_the_reference_agree_to_rounding_on_periodic_gels() {
    for kind in KINDS {
        let c = case(kind, Walls::Periodic, 12.0, 5.0, 11);
        let l = build(kind, Walls::Periodic, 12.0, 5.0);
        let mut term =
            BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), K, 1.0, l.info.period, l.pos.len());
        let mut f = vec![Vector::ZERO; l.pos.len()];
        term.accumulate(&c.gel.pos, &mut f);
        let mut g = vec![Vector::ZERO; l.pos.len()];
        let zeros = vec![Vector::ZERO; l.pos.len()];
        reference(kind, Walls::Periodic, 12.0, 5.0).forces(&c.gel.pos, &zeros, Vector::ZERO, &mut g);
        let scale = f.iter().map(|v| v.length()).fold(0.0, f64::max);
        let worst = f.iter().zip(&g).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
        assert!(worst < 1e-13 * scale, "{kind:?}: differ by {worst} (forces ~{scale})");
        let differing = f.iter().zip(&g).filter(|(a, b)| a != b).count();
        println!("{kind:?} periodic: {differing} of {} beads differ in the last bits", f.len());
    }
}

#[test]
fn simd_paths_parse_and_the_scalar_path_is_always_there() {
    assert_eq!("AVX512".parse::<SimdPath>().unwrap(), SimdPath::Avx512);
    assert_eq!(" scalar ".parse::<SimdPath>().unwrap(), SimdPath::Scalar);
    assert!("sse".parse::<SimdPath>().is_err());
    assert!(SimdPath::Scalar.is_available());
    assert!(SimdPath::best().is_available());
    let bytes =
        BeadStore::from_lattice(&build(LatticeKind::Triangular, Walls::Pinned, 100.0, 40.0)).bytes_per_bead();
    assert!(bytes < 90.0, "{bytes} bytes per bead");
}
