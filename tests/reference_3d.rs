//! Spheres on the FCC slab against the independent LAMMPS runs of the same model
//! (`assets/reference/lammps-3d`; docs/validation.md, "Three dimensions"): run 1, a lone
//! sphere with x and z held, settles where LAMMPS's does, with every top-layer bead; run 2, a
//! free pair, approaches as LAMMPS's does. Both run on the engine's own 3D simulation
//! (`Simulation<Dim3>`: the stepper's four stages, the FCC kernel, Rapier's 3D world), built
//! from parameters as the reference's generator sets its runs up.
//!
//! The two programs integrate differently (velocity Verlet in LAMMPS; the damped leap-frog
//! and Rapier's symplectic Euler here). A settled state is a static equilibrium, which no
//! integrator changes; a steady drift is exact in both; a transient (the landing) is not.
//! What else separates the two is LAMMPS's tables (2.8e-8 of the pair force, 6.9e-9 of the
//! bond force, assets/reference/README.md).

mod common;

use std::collections::BTreeMap;

use cheerios::dynamics::friction::{Friction, FrictionConfig, Viscous};
use cheerios::dynamics::{BodyParams, ContactModel, ContactParams, Dim3, Shape};
use cheerios::force::bond::rest_length;
use cheerios::force::terms::GelTerms;
use cheerios::gel::{LatticeKind, Walls};
use cheerios::pipeline::{GelParams, Simulation, SlabSimulationParams};
use common::markers;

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

/// One of the reference's runs on the engine.
struct Run {
    sim: Simulation<Dim3>,
    periods: [f64; 2],
}

/// Run `name` ("lone" or "pair") of the reference: its slab, spheres, weight, damping and dt;
/// every sphere's x and z held for good if `hold`.
fn set_up(name: &str, hold: bool) -> Run {
    let g = geometry();
    let r = &g["scenarios"][name];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let (k, radius, weight, damping, dt) = (2000.0, 3.0, f(&g["weight"]), 10.0, 0.01);
    let a = rest_length(k, 1.0, 1.0).unwrap();
    assert!((a - f(&g["r0"])).abs() < 1e-15, "the bond's rest length is the reference's");
    let (w, d) = (f(&r["W"]), f(&r["D"]));
    let starts: Vec<Vec<f64>> = match name {
        "lone" => vec![r["sphere"].as_array().unwrap().iter().map(f).collect()],
        _ => r["spheres"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_array().unwrap().iter().map(f).collect())
            .collect(),
    };
    // Heights are measured from the reference's top layer (the engine's, checked below).
    let top_y = f(&r["y_top"]);
    // LAMMPS's drag on a sphere is -damping m v, on every component: viscous friction with
    // zeta = damping m (m = 1).
    let friction = Friction { model: FrictionConfig::Viscous(Viscous { zeta: damping }), rolling: 0.0 };
    let bodies = starts
        .iter()
        .map(|p| BodyParams {
            shape: Shape::Sphere,
            x: p[0],
            z: p[2],
            height: p[1] - top_y,
            angle: 0.0,
            radius,
            weight,
            mass: 1.0,
            sigma: 2.0 * radius,
            cutoff: 4.0 * radius,
            friction: friction.clone(),
        })
        .collect();
    let gel = GelParams {
        lattice: LatticeKind::Triangular,
        walls: Walls::Periodic,
        stiffness: k,
        bond_length: 1.0,
        width: w,
        depth: f(&r["H"]),
        prestressed: false,
        damping,
        bead_mass: 1.0,
        terms: GelTerms::default(),
        // The slab is built at the rest length: stress-free, it takes no relaxation step.
        relax_tolerance: 1e-6,
        relax_max_steps: 0,
    };
    // One substep: Rapier's step is then the symplectic Euler the drag is written for.
    let contact = ContactParams {
        model: ContactModel::Soft,
        friction: 0.0,
        soft_cutoff_factor: 2.0,
        solver_iterations: 1,
    };
    let params = SlabSimulationParams {
        gel,
        length: d,
        walls_z: Walls::Periodic,
        bodies,
        contact,
        dt,
        release_time: if hold { f64::INFINITY } else { 0.0 },
        cluster_gap: 0.5,
        rest_speed: 1e-6,
    };
    let sim = Simulation::new_3d(params).unwrap();
    assert_eq!(sim.relaxation().steps, 0, "the stress-free slab takes no relaxation step");
    let built_top = sim.gel().lattice().top_y;
    assert!((built_top - top_y).abs() < 1e-12, "top layer at {built_top}, the reference's at {top_y}");
    Run { sim, periods: [w, d] }
}

impl Run {
    fn steps(&mut self, n: usize) {
        (0..n).for_each(|_| self.sim.step().unwrap());
    }

    fn sphere(&self, i: usize) -> cheerios::dynamics::rigid3::BodyState {
        self.sim.state().bodies().state(i)
    }

    /// Each top-layer bead's displacement from its built position.
    fn surface(&self) -> Vec<(usize, [f64; 3])> {
        let gel = self.sim.gel();
        gel.surface()
            .iter()
            .map(|&i| {
                let (now, built) = (gel.position_3d(i), gel.reference_position_3d(i));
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
    let sphere = run.sphere(0);
    let weight = geometry()["weight"].as_f64().unwrap();
    assert!(sphere.vel.y.abs() < 1e-9, "the sphere is still moving: vy = {}", sphere.vel.y);
    // At rest the gel carries the weight; the gel's force is evaluated at the last step's x(n),
    // one step before the final state, a difference of order vy dt times the stiffness.
    let carried = run.sim.records()[0].gel_force.y;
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
    let [w, d] = run.periods;
    let (mut gap_diff, mut y_landing, mut y_settled) = ((0.0f64, 0.0), (0.0f64, 0.0), (0.0f64, 0.0));
    let mut last_gap = 0.0;
    for &(t, lammps_gap, lammps_y) in reference.iter().skip(1).take(30) {
        run.steps(100);
        let (a, b) = (run.sphere(0).pos, run.sphere(1).pos);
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
