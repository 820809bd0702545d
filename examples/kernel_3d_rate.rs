//! The FCC kernel's speed against the 2D kernel's, measured side by side in one process (issue
//! 19's target: at 300k beads on 2 threads, >= 45 % of the 2D kernel's bead-steps/s, <= 200
//! bytes a bead). Kernel alone, no coupling or bodies (the 3D engine has none yet).
//!
//! `cargo run --release --example kernel_3d_rate -- [BEADS] [THREADS] [ROUNDS]`
//! (defaults 300000, 2, 5): interleaved rounds of about 0.5 s each, medians printed.

use std::time::Instant;

use cheerios::force::bond::rest_length;
use cheerios::gel::fcc::build_fcc;
use cheerios::gel::lattice;
use cheerios::gel::store::BeadStore;
use cheerios::gel::{LatticeKind, Walls};
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog};

const PARAMS: BondParams = BondParams { stiffness: 2000.0, bond_length: 1.0, lj_length: 1.0 };

/// Bead-steps per second of `steps` steps.
fn rate(kernel: &mut LatticeKernel, store: &mut BeadStore, steps: usize, three_d: bool) -> f64 {
    let lf = Leapfrog::new(1.0, 10.0, 0.01);
    let start = Instant::now();
    for _ in 0..steps {
        if three_d {
            kernel.step_3d(store, &lf, [0.0, -0.35, 0.0], false);
        } else {
            kernel.step(store, &lf, rapier2d_f64::math::Vector::new(0.0, -0.35), false);
        }
    }
    (steps * store.len()) as f64 / start.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (beads, threads, rounds) = (
        args.first().copied().unwrap_or(300_000),
        args.get(1).copied().unwrap_or(2),
        args.get(2).copied().unwrap_or(5),
    );
    let a = rest_length(PARAMS.stiffness, 1.0, 1.0).unwrap();
    // 2D: the paper's aspect (width 4.3 x depth); 3D: 16 layers, square in x and z.
    let depth_2d = (beads as f64 * a * a * 0.866 / 4.3).sqrt();
    let l2 = lattice::build(LatticeKind::Triangular, a, 4.3 * depth_2d, depth_2d, Walls::Pinned);
    let layers = 16.0;
    let side = (beads as f64 / layers / 1.155).sqrt() * a;
    let depth_3d = (layers - 1.0) * a * (2.0f64 / 3.0).sqrt();
    let slab = build_fcc(a, side, depth_3d, side, Walls::Periodic, Walls::Periodic).unwrap();
    let options = KernelOptions::threads(threads);
    let mut k2 = LatticeKernel::new(&l2, PARAMS, options).unwrap();
    let mut k3 = LatticeKernel::fcc(&slab, PARAMS, options).unwrap();
    let mut s2 = BeadStore::from_lattice(&l2);
    let mut s3 = BeadStore::from_fcc(&slab, a);
    let steps = |n: usize| (2.5e7 / n as f64).ceil() as usize;
    let (mut r2, mut r3) = (Vec::new(), Vec::new());
    rate(&mut k2, &mut s2, 2, false);
    rate(&mut k3, &mut s3, 2, true);
    let (n2, n3) = (steps(s2.len()), steps(s3.len()));
    for _ in 0..rounds {
        r2.push(rate(&mut k2, &mut s2, n2, false));
        r3.push(rate(&mut k3, &mut s3, n3, true));
    }
    let bytes =
        |s: &BeadStore, k: &LatticeKernel| s.bytes_per_bead() + k.scratch_bytes() as f64 / s.len() as f64;
    let (m2, m3) = (median(r2), median(r3));
    println!("simd {:?}, {threads} thread(s), {rounds} interleaved rounds (medians)", k3.simd());
    println!("2D triangular: {} beads, {m2:.3e} bead-steps/s, {:.0} B/bead", s2.len(), bytes(&s2, &k2));
    println!("3D FCC:        {} beads, {m3:.3e} bead-steps/s, {:.0} B/bead", s3.len(), bytes(&s3, &k3));
    println!("3D / 2D: {:.2}", m3 / m2);
}
