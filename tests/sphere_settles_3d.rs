//! A lone sphere settles on the FCC slab, against the independent LAMMPS run of the same model
//! (`assets/reference/lammps-3d`, run 1: 23,920 beads periodic in x and z, the sphere's x and z
//! held above the central hollow). The 3D pieces are stepped together here as the stepper's
//! four stages step them in 2D: the coupling's forces at x(n) on beads and sphere, the sphere's
//! drag and user force, one Rapier step, the kernel's fused bonds and leap-frog.
//!
//! The two programs integrate differently (velocity Verlet in LAMMPS; the damped leap-frog
//! and Rapier's symplectic Euler here), but a settled state is a static equilibrium, which no
//! integrator changes: what is compared is where the sphere and every top-layer bead come to
//! rest. What separates the two is LAMMPS's tables (2.8e-8 of the pair force, 6.9e-9 of the
//! bond force, assets/reference/README.md) and how far each run has settled.

mod common;

use std::collections::BTreeMap;

use cheerios::dynamics::rigid3::{RigidPipeline, RigidSetup};
use cheerios::dynamics::{BodyParams, ContactModel, ContactParams, Shape};
use cheerios::force::bond::rest_length;
use cheerios::force::coupling::Coupling;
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

struct Settled {
    y: f64,
    vy: f64,
    gel_force_y: f64,
    surface: Vec<(usize, [f64; 3])>,
}

/// Run 1 of the reference to `t_end`: its slab, sphere, weight, damping and dt.
fn settle(t_end: f64) -> Settled {
    let g = geometry();
    let r = &g["scenarios"]["lone"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let (k, radius, weight, damping, dt) = (2000.0, 3.0, f(&g["weight"]), 10.0, 0.01);
    let a = rest_length(k, 1.0, 1.0).unwrap();
    assert!((a - f(&g["r0"])).abs() < 1e-15, "the bond's rest length is the reference's");
    let (w, d) = (f(&r["W"]), f(&r["D"]));
    let slab = build_fcc(a, w, f(&r["H"]), d, Walls::Periodic, Walls::Periodic).unwrap();
    let mut store = BeadStore::from_fcc(&slab, a);
    let bonds = BondParams { stiffness: k, bond_length: 1.0, lj_length: 1.0 };
    let mut kernel = LatticeKernel::fcc(&slab, bonds, KernelOptions::default()).unwrap();
    let leapfrog = Leapfrog::new(1.0, damping, dt);

    let start: Vec<f64> = r["sphere"].as_array().unwrap().iter().map(f).collect();
    let sphere = BodyParams {
        shape: Shape::Sphere,
        x: start[0],
        z: start[2],
        height: start[1] - slab.top_y,
        angle: 0.0,
        radius,
        weight,
        mass: 1.0,
        sigma: 2.0 * radius,
        cutoff: 4.0 * radius,
    };
    // One substep: Rapier's step is then the symplectic Euler the drag is written for.
    let contact = ContactParams {
        model: ContactModel::Soft,
        friction: 0.0,
        soft_cutoff_factor: 2.0,
        solver_iterations: 1,
    };
    let setup = RigidSetup {
        bodies: std::slice::from_ref(&sphere),
        contact: &contact,
        surface_y: slab.top_y,
        dt,
        hold: true,
        periods: [Some(w), Some(d)],
    };
    let mut rigid = RigidPipeline::new(&setup);
    let mut bodies = rigid.bodies(&setup);
    let mut coupling = Coupling::<Vector>::default();
    let mut gel_force = [Vector::ZERO];
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        let state = bodies.state(0);
        gel_force[0] = Vector::ZERO;
        coupling.accumulate(&store, &[rigid.statics()[0].body(&state)], &mut gel_force, [Some(w), Some(d)]);
        for c in &coupling.contacts {
            store.add_force_3d(c.bead as usize, (-c.force_on_cylinder).to_array());
        }
        let drag = state.vel * (-damping * sphere.mass);
        rigid.set_force(&mut bodies, 0, gel_force[0] + drag, Vector::ZERO);
        rigid.step(&mut bodies);
        let report = kernel.step_3d(&mut store, &leapfrog, [0.0; 3], false);
        coupling.note_displacement(report.max_displacement);
    }
    let state = bodies.state(0);
    let surface = slab
        .pos
        .iter()
        .enumerate()
        .filter(|(_, p)| (p[1] - slab.top_y).abs() < 1e-9)
        .map(|(i, _)| {
            let (now, built) = (store.state_3d(i)[0], store.reference_3d(i));
            (i, [now[0] - built[0], now[1] - built[1], now[2] - built[2]])
        })
        .collect();
    Settled { y: state.pos.y, vy: state.vel.y, gel_force_y: gel_force[0].y, surface }
}

#[test]
fn a_lone_sphere_settles_where_the_lammps_reference_does() {
    // LAMMPS: |vy| < 1e-7 from t = 4 on, 1e-13 from t = 7; t = 20 leaves the slowest of this
    // run's modes (decay time ~ 1 / damping per unit of stiffness) settled far below the
    // tolerances that follow.
    let s = settle(20.0);
    let g = geometry();
    let weight = g["weight"].as_f64().unwrap();
    assert!(s.vy.abs() < 1e-9, "the sphere is still moving: vy = {}", s.vy);
    // At rest the gel carries the weight; the gel's force is evaluated at the last step's x(n),
    // one step before the final state, a difference of order vy dt times the stiffness.
    assert!(
        (s.gel_force_y - weight).abs() < 1e-6 * weight,
        "gel force {} against weight {weight}",
        s.gel_force_y
    );
    // LAMMPS settles at y = 15.515721548634 (summary.txt). The pair table's 2.8e-8 of the force
    // moves an equilibrium whose stiffness is ~13 W / d ~ 200 by ~1.3e-8: 1e-7 is 8 times that.
    let lammps_y = 15.515721548634;
    assert!(
        (s.y - lammps_y).abs() < 1e-7,
        "settled at y = {}, LAMMPS {lammps_y} (diff {:.3e})",
        s.y,
        s.y - lammps_y
    );
    // Every top-layer bead where LAMMPS's is: the dent is -4.8e-3 deep; the tables' share of it
    // (~3e-8 of the forces) and the two runs' residual motion stay below 1e-7 of a spacing.
    let reference = lammps_surface();
    assert_eq!(reference.len(), s.surface.len(), "top-layer bead count");
    let mut largest = 0.0f64;
    for ((id, ours), (ref_id, theirs)) in s.surface.iter().zip(&reference) {
        assert_eq!(id, ref_id, "top-layer bead order");
        for k in 0..3 {
            largest = largest.max((ours[k] - theirs[k]).abs());
        }
    }
    let deepest = s.surface.iter().map(|(_, d)| d[1]).fold(f64::INFINITY, f64::min);
    assert!((deepest - -4.829e-3).abs() < 1e-6, "dent {deepest}, LAMMPS -4.829e-3");
    assert!(largest < 1e-7, "a top-layer bead differs from LAMMPS's by {largest:.3e}");
    // The measured differences as docs/validation.md prints them.
    let values: BTreeMap<String, f64> = [
        ("sphere3d.y_diff", (s.y - lammps_y).abs()),
        ("sphere3d.y", s.y),
        ("sphere3d.dent", deepest),
        ("sphere3d.surface_diff", largest),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    eprintln!("{values:?}");
    markers::check(&values, &|k| k.starts_with("sphere3d."), "cargo test --release --test sphere_settles_3d");
}
