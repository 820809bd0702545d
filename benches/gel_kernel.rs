//! The hot loop: the gel's bond kernel and a whole coupled step, at gel sizes from the paper's
//! 4.7k beads up to ~470k. Each group also times baselines in the same run, so the figures to
//! report are ratios: our kernel (on rayon's pool above 100k bonds) against itself on one
//! thread and against a textbook one (per bond: `length()`, a division for the unit vector,
//! `powi(6)`, one pass in the given bond order), and the whole step against the kernel alone.
//!
//! Run: `cargo bench --bench gel_kernel` (criterion; HTML report in target/criterion/).

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::force::GelForce;
use cheerios::gel::lattice;
use cheerios::scenario::{LatticeKind, Walls};
use cheerios::Scenario;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rapier2d_f64::math::Vector;
use std::hint::black_box;
use std::path::Path;

/// Positions, our bond term, and the bonds in the lattice's own order (for the baseline).
fn network(width: f64, depth: f64) -> (Vec<Vector>, BondTerm, Vec<[u32; 2]>, Vec<f64>) {
    let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
    let l = lattice::build(LatticeKind::Triangular, r0, width, depth, Walls::Pinned);
    // A small smooth deformation so that no bond sits exactly at rest.
    let pos = l.pos.iter().map(|p| *p + Vector::new(0.0, -0.01 * (p.x * 0.1).sin())).collect();
    let n = l.pos.len();
    let (pairs, rest) = (l.bonds.clone(), l.bond_scale.clone());
    (pos, BondTerm::new(l.bonds, l.bond_scale, 2000.0, 1.0, None, n), pairs, rest)
}

/// The baseline: the bond force written the obvious way (K = 2000, L = 1).
fn textbook(pairs: &[[u32; 2]], rests: &[f64], pos: &[Vector], force: &mut [Vector]) -> f64 {
    let (k, l) = (2000.0, 1.0f64);
    let mut e = 0.0;
    for (&[a, b], &rest) in pairs.iter().zip(rests) {
        let d = pos[b as usize] - pos[a as usize];
        let r = d.length();
        let u = d / r;
        e += 0.5 * k * (r - rest).powi(2) - (l / r).powi(6);
        let du = k * (r - rest) + 6.0 * l.powi(6) / r.powi(7);
        force[a as usize] += u * du;
        force[b as usize] -= u * du;
    }
    e
}

fn bond_kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("bond kernel");
    for (w, h) in [(100.0, 40.0), (400.0, 160.0), (1000.0, 400.0)] {
        let (pos, mut bonds, pairs, rest) = network(w, h);
        let mut force = vec![Vector::ZERO; pos.len()];
        g.throughput(Throughput::Elements(bonds.pairs.len() as u64));
        let label = format!("{} beads", pos.len());
        g.bench_with_input(BenchmarkId::new("cheerios", &label), &(), |b, _| {
            b.iter(|| black_box(bonds.accumulate(black_box(&pos), &mut force)))
        });
        g.bench_with_input(BenchmarkId::new("cheerios, one thread", &label), &(), |b, _| {
            b.iter(|| black_box(bonds.accumulate_with(black_box(&pos), &mut force, false)))
        });
        g.bench_with_input(BenchmarkId::new("textbook baseline", &label), &(), |b, _| {
            b.iter(|| black_box(textbook(&pairs, &rest, black_box(&pos), &mut force)))
        });
    }
    g.finish();
}

fn coupled_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupled step");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pair.toml");
    for width in ["100", "400"] {
        let s = Scenario::load(&path, &[format!("gel.width={width}")]).unwrap();
        let mut sim = s.simulation().unwrap();
        for _ in 0..200 {
            sim.step().unwrap(); // land the cylinders first
        }
        let (pos, mut bonds, _, _) = network(s.gel.width, s.gel.depth);
        let mut force = vec![Vector::ZERO; pos.len()];
        g.throughput(Throughput::Elements(sim.gel().len() as u64));
        let label = format!("{} beads", sim.gel().len());
        g.bench_with_input(BenchmarkId::new("whole step", &label), &(), |b, _| {
            b.iter(|| sim.step().unwrap())
        });
        g.bench_with_input(BenchmarkId::new("bond kernel alone", &label), &(), |b, _| {
            b.iter(|| black_box(bonds.accumulate(black_box(&pos), &mut force)))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bond_kernel, coupled_step
}
criterion_main!(benches);
