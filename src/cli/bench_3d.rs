//! `cheerios bench --dimensions 3`: the gel kernel on an FCC slab (3D) against the same kernel
//! on a 2D gel of about as many beads, side by side in interleaved rounds, kernel alone (no
//! coupling or bodies: the kernel is what the target is about). Issue 19's target: at 300k beads on 2
//! threads, 3D at >= 45 % of 2D's bead-steps/s, with <= 200 bytes a bead.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use cheerios::force::bond::rest_length;
use cheerios::gel::fcc::build_fcc;
use cheerios::gel::lattice;
use cheerios::gel::store::BeadStore;
use cheerios::gel::{LatticeKind, Walls};
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog};
use rapier2d_f64::math::Vector;

/// The paper's bond law in model units.
const PARAMS: BondParams = BondParams { stiffness: 2000.0, bond_length: 1.0, lj_length: 1.0 };
/// Layers of the slab: the LAMMPS 3D reference's (assets/reference/lammps-3d).
const LAYERS: f64 = 16.0;
const ROUNDS: usize = 5;

/// One gel under its kernel.
struct Gel {
    kernel: LatticeKernel,
    store: BeadStore,
    three_d: bool,
}

impl Gel {
    /// Bead-steps per second over about `seconds`.
    fn rate(&mut self, seconds: f64) -> f64 {
        let lf = Leapfrog::new(1.0, 10.0, 0.01);
        let start = Instant::now();
        let mut steps = 0;
        while start.elapsed().as_secs_f64() < seconds || steps < 2 {
            if self.three_d {
                self.kernel.step_3d(&mut self.store, &lf, [0.0, -0.35, 0.0], false);
            } else {
                self.kernel.step(&mut self.store, &lf, Vector::new(0.0, -0.35), false);
            }
            steps += 1;
        }
        (steps * self.store.len()) as f64 / start.elapsed().as_secs_f64()
    }

    fn bytes_per_bead(&self) -> f64 {
        self.store.bytes_per_bead() + self.kernel.scratch_bytes() as f64 / self.store.len() as f64
    }
}

/// A 2D gel of the paper's aspect (depth 0.4 of the width, pinned) and an FCC slab of 16
/// layers, square in x and z and periodic in both (as the LAMMPS reference), of about `beads`.
fn gels(beads: usize, threads: usize) -> Result<(Gel, Gel), String> {
    let a = rest_length(PARAMS.stiffness, PARAMS.bond_length, PARAMS.lj_length).ok_or("no rest length")?;
    let depth = (beads as f64 * a * a * 3f64.sqrt() / 2.0 / 2.5).sqrt();
    let l = lattice::build(LatticeKind::Triangular, a, 2.5 * depth, depth, Walls::Pinned);
    let side = (beads as f64 / LAYERS * 3f64.sqrt() / 2.0).sqrt() * a;
    let slab_depth = (LAYERS - 1.0) * a * (2.0f64 / 3.0).sqrt();
    let slab =
        build_fcc(a, side, slab_depth, side, Walls::Periodic, Walls::Periodic).map_err(|e| e.to_string())?;
    let options = KernelOptions::threads(threads);
    let flat = Gel {
        kernel: LatticeKernel::new(&l, PARAMS, options).map_err(|e| e.to_string())?,
        store: BeadStore::from_lattice(&l),
        three_d: false,
    };
    let fcc = Gel {
        kernel: LatticeKernel::fcc(&slab, PARAMS, options).map_err(|e| e.to_string())?,
        store: BeadStore::from_fcc(&slab, a),
        three_d: true,
    };
    Ok((flat, fcc))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Measures every bead count on every thread count; returns the table (also in `bench-3d.md`).
pub fn bench_3d(beads: &[usize], threads: &[usize], round: f64, out: &Path) -> Result<String, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut table = String::from(
        "| beads 2D | beads 3D | threads | path | 2D (bead-steps/s) | 3D (bead-steps/s) | 3D / 2D | B/bead 2D | B/bead 3D |\n\
         |---:|---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for &n in beads {
        for &t in threads {
            let (mut flat, mut fcc) = gels(n, t)?;
            let (mut r2, mut r3) = (Vec::new(), Vec::new());
            for _ in 0..ROUNDS {
                r2.push(flat.rate(round));
                r3.push(fcc.rate(round));
            }
            let (m2, m3) = (median(r2), median(r3));
            let _ = writeln!(
                table,
                "| {} | {} | {t} | {} | {m2:.3e} | {m3:.3e} | {:.2} | {:.0} | {:.0} |",
                flat.store.len(),
                fcc.store.len(),
                fcc.kernel.simd().name(),
                m3 / m2,
                flat.bytes_per_bead(),
                fcc.bytes_per_bead()
            );
        }
    }
    let text = format!(
        "Kernel alone, 2D triangular gel against FCC slab (16 layers, periodic in x and z), \
         {ROUNDS} interleaved rounds of {round} s each, medians.\n\n{table}"
    );
    let path = out.join("bench-3d.md");
    std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(text)
}
