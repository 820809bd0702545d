//! Determinism: the same scenario gives the same bits whatever the number of threads. The gel
//! here (about 38k beads) spans several parallel chunks of the bond kernel and the leap-frog.

mod common;

use common::bundled;

fn positions_after(threads: usize, steps: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let s = bundled("pair.toml", &["gel.width=400", "gel.depth=80"]);
        let mut sim = s.simulation().unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let mut bits: Vec<u64> = sim.gel().positions().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]).collect();
        bits.extend(sim.current_states().iter().flat_map(|s| [s.pos.x.to_bits(), s.pos.y.to_bits()]));
        bits.push(sim.energies().gel().to_bits());
        bits
    })
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let one = positions_after(1, 300);
    let two = positions_after(2, 300);
    assert!(one.len() > 70_000);
    let differing = one.iter().zip(&two).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "{differing} coordinates differ between 1 and 2 threads");
}
