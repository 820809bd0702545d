//! Force terms against their energies: every force is minus the finite-difference gradient of
//! the energy the same term reports, on random configurations; internal forces sum to zero.

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::force::cohesion::CohesionTerm;
use cheerios::force::coupling::Coupling;
use cheerios::force::soft_contact::SoftContact;
use cheerios::force::{Body, CylinderForce, GelForce};
use cheerios::gel::lattice;
use cheerios::scenario::{LatticeKind, Walls};
use cheerios::util::SplitMix64;
use rapier2d_f64::math::Vector;

/// A small lattice with every bead displaced by up to `amp` spacings at random.
fn jittered(kind: LatticeKind, walls: Walls, amp: f64, seed: u64) -> (Vec<Vector>, BondTerm) {
    let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
    let l = lattice::build(kind, r0, 8.0, 4.0, walls);
    let mut rng = SplitMix64::new(seed);
    let pos = l
        .pos
        .iter()
        .map(|p| *p + Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * (2.0 * amp))
        .collect();
    let bonds = BondTerm::new(l.bonds, l.bond_scale, 2000.0, 1.0, l.info.period, l.pos.len());
    (pos, bonds)
}

/// Central differences with step h have error ~ h^2 U''' / 6; with h = 1e-6 and the stiffest
/// term (K = 2000, r^-12 walls at r ~ sigma) that is < 1e-6 relative, while rounding in
/// energies of size E is ~ 1e-16 E / h. A relative tolerance of 1e-5 (plus an absolute floor of
/// 1e-6 for near-zero components) separates both from any real error in a force expression.
fn assert_gradient(
    name: &str,
    n: usize,
    energy: &mut dyn FnMut(&[Vector]) -> f64,
    force: &[Vector],
    pos: &[Vector],
) {
    let h = 1e-6;
    let mut p = pos.to_vec();
    let mut checked = 0;
    for i in 0..n {
        for axis in 0..2 {
            let orig = p[i];
            p[i][axis] = orig[axis] + h;
            let up = energy(&p);
            p[i][axis] = orig[axis] - h;
            let down = energy(&p);
            p[i] = orig;
            let fd = -(up - down) / (2.0 * h);
            let f = force[i][axis];
            let tol = 1e-5 * f.abs().max(fd.abs()) + 1e-6;
            assert!((f - fd).abs() < tol, "{name}: particle {i} axis {axis}: force {f} vs -dU/dx {fd}");
            checked += (f.abs() > 1e-3) as usize;
        }
    }
    assert!(checked > 0, "{name}: every force was ~0, the test checked nothing");
}

fn term_forces(term: &mut dyn GelForce, pos: &[Vector]) -> (f64, Vec<Vector>) {
    let mut f = vec![Vector::ZERO; pos.len()];
    let e = term.accumulate(pos, &mut f);
    (e, f)
}

#[test]
fn bond_forces_are_minus_the_energy_gradient() {
    for (kind, walls, seed) in [
        (LatticeKind::Triangular, Walls::Pinned, 1),
        (LatticeKind::Square, Walls::Pinned, 2),
        (LatticeKind::Triangular, Walls::Periodic, 3),
    ] {
        let (pos, mut bonds) = jittered(kind, walls, 0.05, seed);
        let (_, f) = term_forces(&mut bonds, &pos);
        let n = pos.len();
        assert_gradient(
            &format!("bond {kind:?} {walls:?}"),
            n,
            &mut |p| term_forces(&mut bonds, p).0,
            &f,
            &pos,
        );
        let total: Vector = f.iter().copied().sum();
        assert!(total.length() < 1e-9, "bond forces sum to {total:?}");
    }
}

#[test]
fn cohesion_forces_are_minus_the_energy_gradient() {
    for walls in [Walls::Free, Walls::Periodic] {
        let (pos, bonds) = jittered(LatticeKind::Triangular, walls, 0.1, 4);
        let mut cohesion = CohesionTerm::new(1.0, 2.5, &bonds.pairs, bonds.period);
        let (e, f) = term_forces(&mut cohesion, &pos);
        assert!(e < 0.0, "cohesion is attractive: energy {e}");
        assert_gradient("cohesion", pos.len(), &mut |p| term_forces(&mut cohesion, p).0, &f, &pos);
        let total: Vector = f.iter().copied().sum();
        assert!(total.length() < 1e-9, "cohesion forces sum to {total:?}");
    }
}

/// Beads and two cylinders at random: the coupling's forces on beads and on cylinders are the
/// gradients of one energy, and they cancel (Newton's third law) to rounding.
#[test]
fn coupling_forces_are_minus_the_energy_gradient_and_cancel() {
    for (walls, seed) in [(Walls::Free, 6), (Walls::Periodic, 7)] {
        let (beads, bonds) = jittered(LatticeKind::Triangular, walls, 0.2, seed);
        let period = bonds.period;
        // Centres near the surface (top at y ~ 3.5), sigma 2, cutoff 4: many beads in range,
        // none closer than ~1.2 sigma where r^-12 would dwarf the test's resolution.
        let site = |x: f64, y: f64| Body {
            pos: Vector::new(x, y),
            half_axis: Vector::ZERO,
            radius: 1.0,
            mass: 1.0,
            weight: 1.0,
            sigma: 2.0,
            cutoff: 4.0,
        };
        let sites = [site(2.0, 6.0), site(7.6, 5.8)];
        let energy_and_forces = |beads: &[Vector], sites: &[Body]| {
            let mut c = Coupling::default();
            let mut fb = vec![Vector::ZERO; beads.len()];
            let mut fs = vec![Vector::ZERO; sites.len()];
            let e = c.accumulate(&beads.to_vec(), sites, &mut fs, period);
            for k in &c.contacts {
                fb[k.bead as usize] -= k.force_on_cylinder;
            }
            (e, fb, fs)
        };
        let (e, fb, fs) = energy_and_forces(&beads, &sites);
        assert!(e > 0.0);
        assert_gradient(
            "coupling (beads)",
            beads.len(),
            &mut |p| energy_and_forces(p, &sites).0,
            &fb,
            &beads,
        );
        let centres: Vec<Vector> = sites.iter().map(|s| s.pos).collect();
        let mut as_sites = |p: &[Vector]| {
            let moved: Vec<Body> = sites.iter().zip(p).map(|(s, &pos)| Body { pos, ..*s }).collect();
            energy_and_forces(&beads, &moved).0
        };
        assert_gradient("coupling (cylinders)", 2, &mut as_sites, &fs, &centres);
        let total: Vector = fb.iter().chain(&fs).copied().sum();
        let scale: f64 = fs.iter().map(|f| f.length()).sum();
        assert!(total.length() < 1e-12 * scale.max(1.0), "coupling forces sum to {total:?}");
    }
}

#[test]
fn soft_cylinder_contact_is_minus_the_energy_gradient() {
    let pos = vec![Vector::new(0.0, 0.0), Vector::new(6.7, 0.4), Vector::new(12.0, -0.3)];
    let radius = [3.0, 3.0, 2.5];
    let run = |p: &[Vector]| {
        let bodies: Vec<Body> = p
            .iter()
            .zip(radius)
            .map(|(&pos, radius)| Body {
                pos,
                half_axis: Vector::ZERO,
                radius,
                mass: 1.0,
                weight: 1.0,
                sigma: 2.0,
                cutoff: 4.0,
            })
            .collect();
        let mut f = vec![Vector::ZERO; p.len()];
        let e = SoftContact { cutoff_factor: 2.0, period: None }.accumulate(
            &bodies,
            &mut f,
            &mut vec![0.0; p.len()],
        );
        (e, f)
    };
    let (_, f) = run(&pos);
    assert_gradient("soft contact", 3, &mut |p| run(p).0, &f, &pos);
    let total: Vector = f.iter().copied().sum();
    assert!(total.length() < 1e-12);
}

/// Energies are continuous at the cutoffs (the shifts): just inside and just outside agree.
#[test]
fn cut_and_shifted_energies_vanish_at_the_cutoff() {
    let (e_in, _) = cheerios::force::coupling::wall_energy(6.0, 12.0, 12.0 - 1e-9);
    assert!(e_in.abs() < 1e-12, "coupling energy at the cutoff: {e_in}");
    let beads = [Vector::new(0.0, 0.0), Vector::new(2.5 - 1e-9, 0.0)];
    let mut c = CohesionTerm::new(1.0, 2.5, &[], None);
    let mut f = [Vector::ZERO; 2];
    let e = c.accumulate(&beads, &mut f);
    assert!(e.abs() < 1e-10, "cohesion energy at the cutoff: {e}");
}

/// The bond kernel on one thread and on two gives the same bits (forces and energy), on a
/// periodic gel of several blocks (its seam bonds reach a whole row ahead).
#[test]
fn serial_and_parallel_bond_kernels_agree() {
    let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
    let l = lattice::build(LatticeKind::Triangular, r0, 200.0, 60.0, Walls::Periodic);
    let mut rng = SplitMix64::new(9);
    let pos: Vec<Vector> =
        l.pos.iter().map(|p| *p + Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 0.1).collect();
    let bonds = BondTerm::new(l.bonds, l.bond_scale, 2000.0, 1.0, l.info.period, l.pos.len());
    let (mut serial, mut parallel) = (vec![Vector::ZERO; pos.len()], vec![Vector::ZERO; pos.len()]);
    let es = bonds.accumulate_with(&pos, &mut serial, false);
    let ep = pool(2).install(|| bonds.accumulate_with(&pos, &mut parallel, true));
    assert_eq!(es.to_bits(), ep.to_bits(), "energies {es} vs {ep}");
    assert!(serial.iter().zip(&parallel).all(|(a, b)| a == b), "forces differ between one and two threads");
    // What makes the parallel writes safe: blocks of one parity share no bead.
    assert!(
        bonds.block_count() >= 4,
        "only {} blocks: the test does not exercise the phases",
        bonds.block_count()
    );
    for parity in 0..2 {
        let mut owner = vec![usize::MAX; pos.len()];
        for k in (parity..bonds.block_count()).step_by(2) {
            for &[a, b] in bonds.block(k) {
                for bead in [a as usize, b as usize] {
                    assert!(
                        owner[bead] == usize::MAX || owner[bead] == k,
                        "bead {bead} in blocks {} and {k}",
                        owner[bead]
                    );
                    owner[bead] = k;
                }
            }
        }
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
}
