//! The structured kernel on the FCC slab (3D): its stencil is the slab's bond set; its forces,
//! energy and fused steps equal an independent bond-list reference written here (each bond's
//! force once, each bead's bonds summed in the canonical order of docs/model.md), bit for bit,
//! on every SIMD path and thread count, with walls or periodic in x and z; its forces are minus
//! the gradient of its energy.

mod common;

use cheerios::force::bond::rest_length;
use cheerios::gel::fcc::{build_fcc, FccSlab};
use cheerios::gel::store::BeadStore;
use cheerios::gel::Walls;
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog, SimdPath};
use cheerios::util::SplitMix64;

const K: f64 = 2000.0;
const PARAMS: BondParams = BondParams { stiffness: K, bond_length: 1.0, lj_length: 1.0 };

fn spacing() -> f64 {
    rest_length(K, 1.0, 1.0).unwrap()
}

/// Slabs with every wall combination: narrower than a vector, a few vectors wide, periodic
/// axes of the fewest rows the kernel takes and more.
fn slabs() -> Vec<(String, FccSlab)> {
    let a = spacing();
    let mut out = Vec::new();
    for (wx, wz) in [
        (Walls::Pinned, Walls::Pinned),
        (Walls::Roller, Walls::Free),
        (Walls::Periodic, Walls::Pinned),
        (Walls::Free, Walls::Periodic),
        (Walls::Periodic, Walls::Periodic),
    ] {
        for (w, l) in [(5.0, 4.0), (19.0, 7.0)] {
            let s = build_fcc(a, w * a, 3.0 * a, l * a, wx, wz).unwrap();
            out.push((format!("walls x {wx:?} z {wz:?}, {} beads", s.pos.len()), s));
        }
    }
    out
}

/// Minimum image on a periodic axis, by the kernel's convention (`Lanes::min_image`, as
/// `geometry::separation`): d - p round(d / p), rounding half away from zero, where |d| > p/2.
fn wrap(d: f64, period: Option<f64>) -> f64 {
    match period {
        Some(p) if d.abs() > 0.5 * p => d - p * (d / p).round(),
        _ => d,
    }
}

/// The bond-list reference: each bond's force from its owner (the end that sees the other
/// above it in (class of dy, dz, dx)), each bead's bonds in that order.
struct Reference {
    /// Per bead: (other bead, whether this bead owns the bond), in canonical order.
    order: Vec<Vec<(usize, bool)>>,
    period: [Option<f64>; 2],
}

/// The canonical order's key: class of dy, then dz, then dx.
type Key = (i8, f64, f64);

fn key(d: [f64; 3]) -> Key {
    ((d[1] > 0.0) as i8 - (d[1] < 0.0) as i8, d[2], d[0])
}

impl Reference {
    fn new(s: &FccSlab) -> Reference {
        let period = [s.period_x, s.period_z];
        let mut seen: Vec<Vec<(Key, usize)>> = vec![Vec::new(); s.pos.len()];
        for &[a, b] in &s.bonds {
            let (a, b) = (a as usize, b as usize);
            let (p, q) = (s.pos[a], s.pos[b]);
            let d = [wrap(q[0] - p[0], period[0]), q[1] - p[1], wrap(q[2] - p[2], period[1])];
            seen[a].push((key(d), b));
            seen[b].push((key(d.map(|v| -v)), a));
        }
        let order = seen
            .into_iter()
            .map(|mut v| {
                v.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap());
                v.into_iter().map(|(k, other)| (other, k > (0, 0.0, 0.0))).collect()
            })
            .collect();
        Reference { order, period }
    }

    /// The force of bond a-b on a (a the owner) and its energy: `force::bond`'s expression.
    fn bond(&self, pa: [f64; 3], pb: [f64; 3]) -> (f64, [f64; 3]) {
        let d = [wrap(pb[0] - pa[0], self.period[0]), pb[1] - pa[1], wrap(pb[2] - pa[2], self.period[1])];
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let inv_r = 1.0 / r2.sqrt();
        let inv_r2 = inv_r * inv_r;
        let s6 = PARAMS.lj_length.powi(6) * inv_r2 * inv_r2 * inv_r2;
        let stretch = r2 * inv_r - PARAMS.bond_length;
        let coef = (K * stretch + 6.0 * s6 * inv_r) * inv_r;
        (0.5 * K * stretch * stretch - s6, d.map(|v| v * coef))
    }

    /// Every bead's force: its bonds in order (+f where it owns the bond, -f of the owner's
    /// otherwise), then the external force, then the body force.
    fn forces(&self, pos: &[[f64; 3]], external: &[[f64; 3]], body: [f64; 3]) -> Vec<[f64; 3]> {
        (0..pos.len())
            .map(|i| {
                let mut f = [0.0; 3];
                for &(j, owns) in &self.order[i] {
                    if owns {
                        let (_, b) = self.bond(pos[i], pos[j]);
                        (0..3).for_each(|k| f[k] += b[k]);
                    } else {
                        let (_, b) = self.bond(pos[j], pos[i]);
                        (0..3).for_each(|k| f[k] -= b[k]);
                    }
                }
                std::array::from_fn(|k| f[k] + external[i][k] + body[k])
            })
            .collect()
    }
}

/// A random state: beads jittered by up to 3 % of a spacing, random velocities and external
/// forces, into a store; returns the store, positions, velocities and external forces.
struct Case {
    store: BeadStore,
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    external: Vec<[f64; 3]>,
}

fn case(s: &FccSlab, seed: u64) -> Case {
    let mut rng = SplitMix64::new(seed);
    let mut r = move || rng.next_f64() - 0.5;
    let a = spacing();
    let pos: Vec<[f64; 3]> = s.pos.iter().map(|p| p.map(|v| v + 0.06 * a * r())).collect();
    let vel: Vec<[f64; 3]> = s.pos.iter().map(|_| [r(), r(), r()].map(|v| 0.1 * v)).collect();
    let external: Vec<[f64; 3]> = s.pos.iter().map(|_| [r(), r(), r()].map(|v| 10.0 * v)).collect();
    let mut store = BeadStore::from_fcc(s, a);
    for i in 0..pos.len() {
        store.set_position_3d(i, pos[i]);
        store.set_velocity_3d(i, vel[i]);
    }
    Case { store, pos, vel, external }
}

fn add_external(store: &mut BeadStore, external: &[[f64; 3]]) {
    for (i, f) in external.iter().enumerate() {
        store.add_force_3d(i, *f);
    }
}

fn bits3(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|p| p.map(f64::to_bits)).collect()
}

fn positions(store: &BeadStore) -> Vec<[f64; 3]> {
    (0..store.len()).map(|i| store.state_3d(i)[0]).collect()
}

const BODY: [f64; 3] = [0.0, -0.35, 0.0];

#[test]
fn the_fcc_stencil_is_exactly_the_slabs_bond_set() {
    for (label, s) in slabs() {
        let kernel = LatticeKernel::fcc(&s, PARAMS, KernelOptions::default()).unwrap();
        let mut got: Vec<[u32; 2]> = kernel
            .bonds()
            .iter()
            .map(|(b, rest)| {
                assert_eq!(*rest, 1.0, "{label}");
                *b
            })
            .collect();
        got.sort_unstable();
        assert_eq!(got, s.bonds, "{label}");
        // The half stencil: 6 links per bulk bead, so bond lanes per bead about 6 (padding
        // and the slab's faces move it; 12 would mean each bond computed twice).
        let lanes = kernel.bond_lanes_per_step() as f64 / s.pos.len() as f64;
        assert!(lanes > 3.0 && lanes < 9.0, "{label}: {lanes} bond lanes per bead");
    }
}

/// Forces and energy of `evaluate_3d`, and the reference's, bit for bit; the energy is a sum
/// in another order, so it is compared to rounding (1e-12 relative: a few hundred bonds'
/// energies of order 1, each summed with relative error 1e-16).
#[test]
fn fcc_forces_equal_the_bond_list_reference_bit_for_bit() {
    for (label, s) in slabs() {
        let reference = Reference::new(&s);
        for path in common::simd_paths_to_compare() {
            let mut c = case(&s, 7);
            let options = KernelOptions { simd: Some(path), ..KernelOptions::default() };
            let mut kernel = LatticeKernel::fcc(&s, PARAMS, options).unwrap();
            add_external(&mut c.store, &c.external);
            let mut got = vec![[0.0; 3]; s.pos.len()];
            let energy = kernel.evaluate_3d(&mut c.store, BODY, &mut got);
            let want = reference.forces(&c.pos, &c.external, BODY);
            let (g, w) = (bits3(&got), bits3(&want));
            let first = g.iter().zip(&w).position(|(a, b)| a != b);
            assert!(
                first.is_none(),
                "{label} {path:?}: bead {first:?}: {:?} vs {:?}",
                got[first.unwrap()],
                want[first.unwrap()]
            );
            let mut e = 0.0;
            for &[a, b] in &s.bonds {
                e += reference.bond(c.pos[a as usize], c.pos[b as usize]).0;
            }
            assert!((energy - e).abs() <= 1e-12 * e.abs().max(1.0), "{label}: energy {energy} vs {e}");
        }
    }
}

/// Ten fused steps equal the reference's forces followed by the damped leap-frog
/// (v = (keep v + kick f) * mobility, x += dt v), bit for bit.
#[test]
fn fused_fcc_steps_follow_the_reference_trajectory() {
    let lf = Leapfrog::new(1.0, 10.0, 0.01);
    for (label, s) in slabs() {
        let reference = Reference::new(&s);
        let mut c = case(&s, 11);
        let mut kernel = LatticeKernel::fcc(&s, PARAMS, KernelOptions::default()).unwrap();
        let (mut pos, mut vel) = (c.pos.clone(), c.vel.clone());
        for _ in 0..10 {
            add_external(&mut c.store, &c.external);
            kernel.step_3d(&mut c.store, &lf, BODY, false);
            let f = reference.forces(&pos, &c.external, BODY);
            for i in 0..pos.len() {
                for k in 0..3 {
                    vel[i][k] = (lf.keep * vel[i][k] + lf.kick * f[i][k]) * s.mobility[i][k];
                    pos[i][k] += lf.dt * vel[i][k];
                }
            }
        }
        assert_eq!(bits3(&positions(&c.store)), bits3(&pos), "{label}");
    }
}

#[test]
fn fcc_thread_counts_and_simd_paths_give_identical_bits() {
    let lf = Leapfrog::new(1.0, 10.0, 0.01);
    let s = build_fcc(
        spacing(),
        21.0 * spacing(),
        6.0 * spacing(),
        9.0 * spacing(),
        Walls::Periodic,
        Walls::Periodic,
    )
    .unwrap();
    let run = |threads: usize, simd: SimdPath| {
        let mut c = case(&s, 3);
        let options = KernelOptions { simd: Some(simd), ..KernelOptions::threads(threads) };
        let mut kernel = LatticeKernel::fcc(&s, PARAMS, options).unwrap();
        let mut energy = 0.0;
        for n in 0..20 {
            add_external(&mut c.store, &c.external);
            let report = kernel.step_3d(&mut c.store, &lf, BODY, n == 19);
            energy = report.energy.unwrap_or(energy);
        }
        (bits3(&positions(&c.store)), energy.to_bits())
    };
    let base = run(1, SimdPath::Scalar);
    for path in common::simd_paths_to_compare() {
        for threads in [1, 2, 3, 7] {
            assert!(run(threads, path) == base, "{path:?} on {threads} threads differs from scalar on one");
        }
    }
}

/// Central differences of the energy against the force, on beads of the bulk, the faces and
/// the seams. Tolerance: h = 1e-6 gives a truncation error of order h^2 U''' (about 1e-8 for
/// K = 2000) and a rounding error of order 1e-16 U / h (about 1e-9): 1e-6 relative to the
/// force scale of 10 covers both with room.
#[test]
fn fcc_forces_are_minus_the_energy_gradient() {
    let s = build_fcc(
        spacing(),
        7.0 * spacing(),
        3.0 * spacing(),
        5.0 * spacing(),
        Walls::Periodic,
        Walls::Periodic,
    )
    .unwrap();
    let mut kernel = LatticeKernel::fcc(&s, PARAMS, KernelOptions::default()).unwrap();
    let c = case(&s, 5);
    let energy = |kernel: &mut LatticeKernel, pos: &[[f64; 3]]| {
        let mut store = BeadStore::from_fcc(&s, spacing());
        for (i, p) in pos.iter().enumerate() {
            store.set_position_3d(i, *p);
        }
        let mut f = vec![[0.0; 3]; pos.len()];
        let e = kernel.evaluate_3d(&mut store, [0.0; 3], &mut f);
        (e, f)
    };
    let (_, force) = energy(&mut kernel, &c.pos);
    let h = 1e-6;
    for i in (0..s.pos.len()).step_by(17) {
        for k in 0..3 {
            let mut p = c.pos.clone();
            p[i][k] += h;
            let up = energy(&mut kernel, &p).0;
            p[i][k] -= 2.0 * h;
            let down = energy(&mut kernel, &p).0;
            let gradient = (up - down) / (2.0 * h);
            assert!(
                (force[i][k] + gradient).abs() < 1e-6 * 10.0,
                "bead {i} axis {k}: {} vs {}",
                force[i][k],
                -gradient
            );
        }
    }
}
