//! The hot loop: the gel's bond kernel and a whole coupled step, at gel sizes from the paper's
//! 4.7k beads up to ~470k. Each group also times a baseline in the same run, so the figures to
//! report are ratios: our kernel against a textbook one (per bond: `length()`, a division for
//! the unit vector, `powi(6)`), and the whole step against the bond kernel alone.
//!
//! Run: `cargo bench --bench gel_kernel` (criterion; HTML report in target/criterion/).

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::force::GelForce;
use cheerios::gel::lattice;
use cheerios::scenario::{LatticeKind, Walls};
use cheerios::{Scenario, Simulation};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rapier2d_f64::math::Vector;
use std::hint::black_box;
use std::path::Path;

fn network(width: f64, depth: f64) -> (Vec<Vector>, BondTerm) {
    let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
    let l = lattice::build(LatticeKind::Triangular, r0, width, depth, Walls::Pinned);
    // A small smooth deformation so that no bond sits exactly at rest.
    let pos = l.pos.iter().map(|p| *p + Vector::new(0.0, -0.01 * (p.x * 0.1).sin())).collect();
    let n = l.pos.len();
    (pos, BondTerm::new(l.bonds, l.bond_scale, 2000.0, 1.0, None, n))
}

/// The baseline: the bond force written the obvious way.
fn textbook(bonds: &BondTerm, pos: &[Vector], force: &mut [Vector]) -> f64 {
    let mut e = 0.0;
    for (&[a, b], &rest) in bonds.pairs.iter().zip(&bonds.rest) {
        let d = pos[b as usize] - pos[a as usize];
        let r = d.length();
        let u = d / r;
        e += 0.5 * bonds.stiffness * (r - rest).powi(2) - (bonds.lj_length / r).powi(6);
        let du = bonds.stiffness * (r - rest) + 6.0 * bonds.lj_length.powi(6) / r.powi(7);
        force[a as usize] += u * du;
        force[b as usize] -= u * du;
    }
    e
}

fn bond_kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("bond kernel");
    for (w, h) in [(100.0, 40.0), (400.0, 160.0), (1000.0, 400.0)] {
        let (pos, mut bonds) = network(w, h);
        let mut force = vec![Vector::ZERO; pos.len()];
        g.throughput(Throughput::Elements(bonds.pairs.len() as u64));
        let label = format!("{} beads", pos.len());
        g.bench_with_input(BenchmarkId::new("cheerios", &label), &(), |b, _| {
            b.iter(|| black_box(bonds.accumulate(black_box(&pos), &mut force)))
        });
        g.bench_with_input(BenchmarkId::new("textbook baseline", &label), &(), |b, _| {
            b.iter(|| black_box(textbook(&bonds, black_box(&pos), &mut force)))
        });
    }
    g.finish();
}

fn coupled_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupled step");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pair.toml");
    for width in ["100", "400"] {
        let s = Scenario::load(&path, &[format!("gel.width={width}")]).unwrap();
        let mut sim = Simulation::new(&s).unwrap();
        for _ in 0..200 {
            sim.step().unwrap(); // land the cylinders first
        }
        let (pos, mut bonds) = network(s.gel.width, s.gel.depth);
        let mut force = vec![Vector::ZERO; pos.len()];
        g.throughput(Throughput::Elements(sim.beads() as u64));
        let label = format!("{} beads", sim.beads());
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
