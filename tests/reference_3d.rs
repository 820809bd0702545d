//! Spheres on the FCC slab against the independent LAMMPS runs of the same model
//! (`assets/reference/lammps-3d`; docs/validation.md, "Three dimensions"): run 1, a lone
//! sphere with x and z held, settles where LAMMPS's does, with every top-layer bead; run 2, a
//! free pair, approaches as LAMMPS's does. The 3D pieces are stepped together here as the
//! stepper's four stages step them in 2D: the coupling's forces at x(n) on beads and spheres,
//! the soft pair and the spheres' drag as user forces, one Rapier step, the kernel's fused
//! bonds and leap-frog.
//!
//! The two programs integrate differently (velocity Verlet in LAMMPS; the damped leap-frog
//! and Rapier's symplectic Euler here). A settled state is a static equilibrium, which no
//! integrator changes; a steady drift is exact in both; a transient (the landing) is not.
//! What else separates the two is LAMMPS's tables (2.8e-8 of the pair force, 6.9e-9 of the
//! bond force, assets/reference/README.md).

mod common;

use std::collections::BTreeMap;

use cheerios::dynamics::rigid3::{RigidBodies, RigidPipeline, RigidSetup};
use cheerios::dynamics::{BodyParams, ContactModel, ContactParams, Shape};
use cheerios::force::bond::rest_length;
use cheerios::force::coupling::Coupling;
use cheerios::force::soft_contact::soft_pairs;
use cheerios::gel::fcc::build_fcc;
use cheerios::gel::store::BeadStore;
use cheerios::gel::Walls;
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog};
use common::markers;
use rapier3d_f64::math::Vector;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/reference/lammps-3d");

fn geometry() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(format!("{DIR}/geometry.json")).unwrap()).unwrap()
}

/// LAMMPS's pair run every time unit: (t, gap, [y1, y2]).
fn lammps_pair() -> Vec<(f64, f64, [f64; 2])> {
    let text = std::fs::read_to_string(format!("{DIR}/pair-traj.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1], [v[3], v[6]])
        })
        .collect()
}

/// LAMMPS's settled top layer: (0-based id, dx, dy, dz) per bead.
fn lammps_surface() -> Vec<(usize, [f64; 3])> {
    let text = std::fs::read_to_string(format!("{DIR}/lone-surface.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0] as usize - 1, [v[3], v[4], v[5]])
        })
        .collect()
}

/// One of the reference's runs, set up as its generator sets it up.
struct Run {
    store: BeadStore,
    kernel: LatticeKernel,
    leapfrog: Leapfrog,
    rigid: RigidPipeline,
    bodies: RigidBodies,
    coupling: Coupling<Vector>,
    periods: [Option<f64>; 2],
    damping: f64,
    top_layer: Vec<usize>,
    /// The gel's force on each sphere at the last step.
    gel_force: Vec<Vector>,
}

/// Run `name` ("lone" or "pair") of the reference: its slab, spheres, weight, damping and dt;
/// every sphere's x and z held if `hold`.
fn set_up(name: &str, hold: bool) -> Run {
    let g = geometry();
    let r = &g["scenarios"][name];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let (k, radius, weight, damping, dt) = (2000.0, 3.0, f(&g["weight"]), 10.0, 0.01);
    let a = rest_length(k, 1.0, 1.0).unwrap();
    assert!((a - f(&g["r0"])).abs() < 1e-15, "the bond's rest length is the reference's");
    let (w, d) = (f(&r["W"]), f(&r["D"]));
    let slab = build_fcc(a, w, f(&r["H"]), d, Walls::Periodic, Walls::Periodic).unwrap();
    let bonds = BondParams { stiffness: k, bond_length: 1.0, lj_length: 1.0 };
    let starts: Vec<Vec<f64>> = match name {
        "lone" => vec![r["sphere"].as_array().unwrap().iter().map(f).collect()],
        _ => r["spheres"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_array().unwrap().iter().map(f).collect())
            .collect(),
    };
    let spheres: Vec<BodyParams> = starts
        .iter()
        .map(|p| BodyParams {
            shape: Shape::Sphere,
            x: p[0],
            z: p[2],
            height: p[1] - slab.top_y,
            angle: 0.0,
            radius,
            weight,
            mass: 1.0,
            sigma: 2.0 * radius,
            cutoff: 4.0 * radius,
        })
        .collect();
    // One substep: Rapier's step is then the symplectic Euler the drag is written for.
    let contact = ContactParams {
        model: ContactModel::Soft,
        friction: 0.0,
        soft_cutoff_factor: 2.0,
        solver_iterations: 1,
    };
    let periods = [Some(w), Some(d)];
    let setup = RigidSetup { bodies: &spheres, contact: &contact, surface_y: slab.top_y, dt, hold, periods };
    let rigid = RigidPipeline::new(&setup);
    let bodies = rigid.bodies(&setup);
    let top_layer = (0..slab.pos.len()).filter(|&i| (slab.pos[i][1] - slab.top_y).abs() < 1e-9).collect();
    Run {
        store: BeadStore::from_fcc(&slab, a),
        kernel: LatticeKernel::fcc(&slab, bonds, KernelOptions::default()).unwrap(),
        leapfrog: Leapfrog::new(1.0, damping, dt),
        rigid,
        bodies,
        coupling: Coupling::default(),
        periods,
        damping,
        top_layer,
        gel_force: vec![Vector::ZERO; spheres.len()],
    }
}

impl Run {
    /// One step, as the stepper's stages: every force at x(n) (the coupling on beads and
    /// spheres, the soft pair, the spheres' drag), Rapier's step, the kernel's fused step.
    fn step(&mut self) {
        let n = self.bodies.len();
        let sites: Vec<_> = (0..n).map(|i| self.rigid.statics()[i].body(&self.bodies.state(i))).collect();
        self.gel_force.iter_mut().for_each(|f| *f = Vector::ZERO);
        self.coupling.accumulate(&self.store, &sites, &mut self.gel_force, self.periods);
        for c in &self.coupling.contacts {
            self.store.add_force_3d(c.bead as usize, (-c.force_on_cylinder).to_array());
        }
        let mut total = self.gel_force.clone();
        soft_pairs(&sites, &mut total, None, 2.0, self.periods);
        for (i, f) in total.into_iter().enumerate() {
            let drag = self.bodies.state(i).vel * (-self.damping * sites[i].mass);
            self.rigid.set_force(&mut self.bodies, i, f + drag, Vector::ZERO);
        }
        self.rigid.step(&mut self.bodies);
        let report = self.kernel.step_3d(&mut self.store, &self.leapfrog, [0.0; 3], false);
        self.coupling.note_displacement(report.max_displacement);
    }

    fn steps(&mut self, n: usize) {
        (0..n).for_each(|_| self.step());
    }

    /// Each top-layer bead's displacement from its built position.
    fn surface(&self) -> Vec<(usize, [f64; 3])> {
        self.top_layer
            .iter()
            .map(|&i| {
                let (now, built) = (self.store.state_3d(i)[0], self.store.reference_3d(i));
                (i, [now[0] - built[0], now[1] - built[1], now[2] - built[2]])
            })
            .collect()
    }
}

#[test]
fn a_lone_sphere_settles_where_the_lammps_reference_does() {
    // LAMMPS: |vy| < 1e-7 from t = 4 on, 1e-13 from t = 7; t = 20 leaves the slowest of this
    // run's modes (decay time ~ 1 / damping per unit of stiffness) settled far below the
    // tolerances that follow.
    let mut run = set_up("lone", true);
    run.steps(2000);
    let sphere = run.bodies.state(0);
    let weight = geometry()["weight"].as_f64().unwrap();
    assert!(sphere.vel.y.abs() < 1e-9, "the sphere is still moving: vy = {}", sphere.vel.y);
    // At rest the gel carries the weight; the gel's force is evaluated at the last step's x(n),
    // one step before the final state, a difference of order vy dt times the stiffness.
    let carried = run.gel_force[0].y;
    assert!((carried - weight).abs() < 1e-6 * weight, "gel force {carried} against weight {weight}");
    // LAMMPS settles at y = 15.515721548634 (summary.txt). The pair table's 2.8e-8 of the force
    // moves an equilibrium whose stiffness is ~13 W / d ~ 200 by ~1.3e-8: 1e-7 is 8 times that.
    let lammps_y = 15.515721548634;
    let y = sphere.pos.y;
    assert!((y - lammps_y).abs() < 1e-7, "settled at y = {y}, LAMMPS {lammps_y} (diff {:.3e})", y - lammps_y);
    // Every top-layer bead where LAMMPS's is: the dent is -4.8e-3 deep; the tables' share of it
    // (~3e-8 of the forces) and the two runs' residual motion stay below 1e-7 of a spacing.
    let reference = lammps_surface();
    let surface = run.surface();
    assert_eq!(reference.len(), surface.len(), "top-layer bead count");
    let mut largest = 0.0f64;
    for ((id, ours), (ref_id, theirs)) in surface.iter().zip(&reference) {
        assert_eq!(id, ref_id, "top-layer bead order");
        for k in 0..3 {
            largest = largest.max((ours[k] - theirs[k]).abs());
        }
    }
    let deepest = surface.iter().map(|(_, d)| d[1]).fold(f64::INFINITY, f64::min);
    assert!((deepest - -4.829e-3).abs() < 1e-6, "dent {deepest}, LAMMPS -4.829e-3");
    assert!(largest < 1e-7, "a top-layer bead differs from LAMMPS's by {largest:.3e}");
    // The measured differences as docs/validation.md prints them.
    let values: BTreeMap<String, f64> = [
        ("sphere3d.y_diff", (y - lammps_y).abs()),
        ("sphere3d.y", y),
        ("sphere3d.dent", deepest),
        ("sphere3d.surface_diff", largest),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    eprintln!("{values:?}");
    let lone = |k: &str| k.starts_with("sphere3d.") && !k.starts_with("sphere3d.pair_");
    markers::check(&values, &lone, "cargo test --release --test reference_3d");
}

/// Run 2 of the reference: two free spheres above hollows 10 a apart on a 35,880-bead slab
/// approach through the gel (and push apart through the soft pair); the gap and both heights
/// at every time unit to t = 30, against LAMMPS's. A dynamic comparison: the drift under a
/// steady force is exact in both integrators, the landing transient is not.
#[test]
fn a_free_pair_approaches_as_the_lammps_pair_does() {
    let reference = lammps_pair();
    let mut run = set_up("pair", false);
    let (w, d) = (run.periods[0].unwrap(), run.periods[1].unwrap());
    let (mut gap_diff, mut y_landing, mut y_settled) = ((0.0f64, 0.0), (0.0f64, 0.0), (0.0f64, 0.0));
    let mut last_gap = 0.0;
    for &(t, lammps_gap, lammps_y) in reference.iter().skip(1).take(30) {
        run.steps(100);
        let (a, b) = (run.bodies.state(0).pos, run.bodies.state(1).pos);
        let mut sep = b - a;
        sep.x -= w * (sep.x / w).round();
        sep.z -= d * (sep.z / d).round();
        let gap = sep.length() - 6.0;
        if (gap - lammps_gap).abs() > gap_diff.0 {
            gap_diff = ((gap - lammps_gap).abs(), t);
        }
        let y_diff = if t <= 5.0 { &mut y_landing } else { &mut y_settled };
        for (y, ly) in [a.y, b.y].into_iter().zip(lammps_y) {
            if (y - ly).abs() > y_diff.0 {
                *y_diff = ((y - ly).abs(), t);
            }
        }
        last_gap = gap;
    }
    let closed = reference[0].1 - last_gap;
    assert!(closed > 0.01, "the pair must approach measurably (closed by {closed})");
    // Tolerances:
    // - The gap: 1e-5, four times the measured 2.7e-6, against 1.5e-2 of approach: the rate at
    //   which the dents pull the pair is checked to 0.07 %. The steady drift is exact in both
    //   integrators; what differs is the landing's share (the heights, below) and the tables.
    // - Heights while landing (t <= 5: the spheres land at ~0.04 per time unit at t = 1):
    //   1e-3, five times the measured 2e-4. The spheres' drag is explicit here (Rapier's step
    //   with the last velocity) and implicit in velocity Verlet, so the landing's decay rate
    //   differs by O(zeta dt) = 10 %, as in 2D (docs/validation.md).
    // - Heights after it: 1e-6; what is left of the landing has decayed through the gel.
    assert!(gap_diff.0 < 1e-5, "gap differs from LAMMPS by {:.3e} at t = {}", gap_diff.0, gap_diff.1);
    assert!(y_landing.0 < 1e-3, "height differs from LAMMPS by {:.3e} at t = {}", y_landing.0, y_landing.1);
    assert!(y_settled.0 < 1e-6, "height differs from LAMMPS by {:.3e} at t = {}", y_settled.0, y_settled.1);
    let values: BTreeMap<String, f64> = [
        ("sphere3d.pair_closed", closed),
        ("sphere3d.pair_gap_diff", gap_diff.0),
        ("sphere3d.pair_y_landing_diff", y_landing.0),
        ("sphere3d.pair_y_settled_diff", y_settled.0),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    eprintln!("{values:?}");
    markers::check(&values, &|k| k.starts_with("sphere3d.pair_"), "cargo test --release --test reference_3d");
}
