//! Determinism: the same scenario gives the same bits whatever the number of threads and
//! whatever the SIMD path. The gel here (about 38k beads, 94 rows) is split into bands of rows
//! on two threads, and spans several parallel chunks of the generic path.

mod common;

use cheerios::force::BondPath;
use cheerios::kernel::SimdPath;
use cheerios::pipeline::SimulationBuilder;
use common::bundled;

fn bits_after(steps: usize, configure: impl FnOnce(SimulationBuilder) -> SimulationBuilder) -> Vec<u64> {
    bits_stepping(steps, configure, |_, _| ())
}

/// `bits_after`, calling `before_step(sim, n)` before every step n.
fn bits_stepping(
    steps: usize,
    configure: impl FnOnce(SimulationBuilder) -> SimulationBuilder,
    mut before_step: impl FnMut(&mut cheerios::pipeline::Simulation, usize),
) -> Vec<u64> {
    let s = bundled("pair.toml", &["gel.width=400", "gel.depth=80"]);
    let mut sim = configure(s.builder().unwrap()).build().unwrap();
    for n in 0..steps {
        before_step(&mut sim, n);
        sim.step().unwrap();
    }
    let mut bits: Vec<u64> = sim.gel().positions().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]).collect();
    bits.extend(sim.gel().velocities().flat_map(|v| [v.x.to_bits(), v.y.to_bits()]));
    bits.extend(sim.cylinder_states().iter().flat_map(|s| [s.pos.x.to_bits(), s.pos.y.to_bits()]));
    bits.push(sim.energies().gel().to_bits());
    bits
}

fn differing(a: &[u64], b: &[u64]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(a, b)| a != b).count()
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let one = bits_after(300, |b| b.threads(1));
    let two = bits_after(300, |b| b.threads(2));
    assert!(one.len() > 140_000);
    assert_eq!(differing(&one, &two), 0, "coordinates differ between 1 and 2 kernel threads");
}

/// The engine may change the kernel's threads between any two steps (`kernel::tuner` does,
/// on its own timing): a run that goes through 1, 2 and 3 threads, back to a band cut it
/// held before and to one it must build again, gives the one-thread bits.
#[test]
fn changing_threads_between_steps_keeps_the_bits() {
    let one = bits_after(300, |b| b.threads(1));
    let mut seen = std::collections::BTreeSet::new();
    let switching = bits_stepping(
        300,
        |b| b.threads(1),
        |sim, n| {
            if n % 7 == 0 {
                sim.set_threads([2, 1, 3, 1][n / 7 % 4]);
                seen.insert(sim.threads());
            }
        },
    );
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), [1, 2, 3], "every cut was run");
    assert_eq!(differing(&one, &switching), 0, "coordinates differ after changing threads mid-run");
}

/// Every SIMD path this CPU has gives the scalar path's bits through whole coupled steps (the
/// kernel tests check the sweep alone; this checks the engine hands every path the same data).
#[test]
fn every_simd_path_gives_the_scalar_bits() {
    let scalar = bits_after(100, |b| b.threads(2).simd(SimdPath::Scalar));
    let others: Vec<SimdPath> =
        common::simd_paths_to_compare().into_iter().filter(|p| *p != SimdPath::Scalar).collect();
    assert!(
        !others.is_empty() || !cfg!(target_arch = "x86_64"),
        "no SIMD path to compare with the scalar one"
    );
    for path in others {
        let other = bits_after(100, |b| b.threads(2).simd(path));
        assert_eq!(differing(&scalar, &other), 0, "the {path} path differs from the scalar path");
    }
}

/// The generic bond-list path (the fallback and the benchmark's baseline) is the same physics:
/// after 100 steps its beads agree with the structured kernel's to rounding. Each bead sums its
/// bonds in another order, so bits differ by a few ulps of forces ~1e-2 per step; over 100 damped
/// steps positions agree far below 1e-9 (a wrong stencil bond would move beads by ~1e-4).
#[test]
fn the_generic_path_agrees_with_the_structured_kernel() {
    let s = bundled("pair.toml", &["gel.width=100", "gel.depth=40"]);
    let run = |path| {
        let mut sim = s.builder().unwrap().bond_path(path).build().unwrap();
        for _ in 0..100 {
            sim.step().unwrap();
        }
        assert_eq!(sim.bond_path_name().starts_with("generic"), path == BondPath::Generic);
        sim.gel().positions().collect::<Vec<_>>()
    };
    let (structured, generic) = (run(BondPath::Structured), run(BondPath::Generic));
    let worst = structured.iter().zip(&generic).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "the generic path is {worst:e} away from the structured kernel");
}
