//! The 2D limit of the 3D engine (docs/validation.md, "The 2D limit"): a rod as long as a
//! z-periodic slab is deep is an infinite rod, and the slab under it a gel loaded the same in
//! every x-y cross-section, as the paper's 2D model assumes. The rod settles on an FCC slab of
//! the 2D gel's bond law, width and depth, loaded per row of the top layer as the 2D cylinder
//! loads the 2D gel's top row; the 2D run of the same gel is the other side of the comparison.
//!
//! What must hold exactly (to rounding) is the 2D limit itself: the dent is the same in every
//! row along z, and the rod feels no force along its axis. What is measured (and
//! printed in docs/validation.md from this run) is how far the FCC slab's response is from the
//! 2D triangular cross-section's: the two lattices are not the same solid (an FCC slab is
//! stiffer per row, its layers 0.816 a apart against the 2D rows' 0.866 a), so the sink and
//! the dent differ by a factor of order one, and the test records it rather than hides it.

mod common;

use std::collections::BTreeMap;

use cheerios::dynamics::{BodyParams, Dim3, Shape};
use cheerios::gel::fcc::build_fcc;
use cheerios::gel::Walls;
use cheerios::pipeline::{Simulation, SlabSimulationParams};
use common::markers;

/// The 2D gel: periodic, 60 wide and 20 deep, the default bond law; one cylinder of R = 3,
/// held in x, soft contact (so the 3D rod's periodic ghosts never touch it in Rapier).
const SCENARIO: &str = r#"
[gel]
width = 60.0
depth = 20.0
walls = "periodic"

[cylinders]
count = 1
radius = 3.0
density = 0.35
contact = "soft"

[run]
duration = 40.0
"#;

/// Time to settle: the slowest mode of a 20-deep gel decays in a few time units at b = 10;
/// 40 leaves both runs at rest to below 1e-9 of the dent.
const SETTLE: f64 = 40.0;

/// Each top-layer (or top-row) bead's |x - x_body| and its vertical displacement.
fn dent_profile(
    beads: impl Iterator<Item = ([f64; 3], [f64; 3])>,
    x_body: f64,
    width: f64,
) -> Vec<(f64, f64)> {
    beads
        .map(|(now, built)| {
            let mut dx = built[0] - x_body;
            dx -= width * (dx / width).round();
            (dx.abs(), now[1] - built[1])
        })
        .collect()
}

/// The decay length of the dent: minus the inverse least-squares slope of ln |xi| against
/// |dx| over `window`.
fn decay_length(profile: &[(f64, f64)], window: (f64, f64)) -> f64 {
    let pts: Vec<(f64, f64)> = profile
        .iter()
        .filter(|p| p.0 >= window.0 && p.0 <= window.1 && p.1 < 0.0)
        .map(|p| (p.0, (-p.1).ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    -sxx / sxy
}

/// The mean displacement of the beads at |dx| within half a spacing of `distance`.
fn at(profile: &[(f64, f64)], distance: f64, spacing: f64) -> f64 {
    let near: Vec<f64> =
        profile.iter().filter(|p| (p.0 - distance).abs() <= 0.5 * spacing).map(|p| p.1).collect();
    near.iter().sum::<f64>() / near.len() as f64
}

#[test]
fn a_rod_across_a_periodic_slab_is_the_2d_model() {
    let scenario = common::scenario(SCENARIO);
    let mut p2 = scenario.simulation_params().unwrap();
    p2.release_time = f64::INFINITY;
    let cylinder = p2.cylinders[0].clone();
    let dt = p2.dt;
    let steps = (SETTLE / dt).round() as usize;
    let mut flat = Simulation::new(p2.clone()).unwrap();
    (0..steps).for_each(|_| flat.step().unwrap());

    // The slab: the same gel, two FCC periods (four rows of the top layer) along z.
    let a = flat.gel().lattice().spacing;
    let length = 2.0 * 3f64.sqrt() * a;
    let period = build_fcc(a, p2.gel.width, p2.gel.depth, length, Walls::Periodic, Walls::Periodic)
        .unwrap()
        .period_z
        .unwrap();
    let rows = (period / (0.5 * 3f64.sqrt() * a)).round();
    let rod = BodyParams {
        shape: Shape::Rod { length: period },
        x: cylinder.x,
        z: 0.5 * period,
        height: cylinder.height,
        angle: std::f64::consts::FRAC_PI_2,
        radius: cylinder.radius,
        // The 2D cylinder's weight on each row of the top layer.
        weight: cylinder.weight * rows,
        mass: cylinder.mass * rows,
        sigma: cylinder.sigma,
        cutoff: cylinder.cutoff,
        friction: cylinder.friction.clone(),
    };
    let p3 = SlabSimulationParams {
        gel: p2.gel.clone(),
        length: period,
        walls_z: Walls::Periodic,
        bodies: vec![rod],
        contact: p2.contact,
        dt,
        release_time: f64::INFINITY,
        cluster_gap: p2.cluster_gap,
        rest_speed: p2.rest_speed,
    };
    let mut slab: Simulation<Dim3> = Simulation::new_3d(p3).unwrap();
    (0..steps).for_each(|_| slab.step().unwrap());

    // The 2D limit itself. Along z the rod is uniform: every top-layer row carries the same
    // dent at the same x. The rows are offset by a/2 in x (and the layer below by a/3), so
    // beads at the same x are compared within a row pair: rows k and k + 2 sit at the same x.
    let gel = slab.gel();
    let top: Vec<usize> = gel.surface().to_vec();
    let per_row = top.len() / rows as usize;
    let mut spread = 0.0f64;
    for i in 0..per_row {
        let (a0, a2) = (top[i], top[i + 2 * per_row]);
        spread = spread.max((gel.position_3d(a0)[1] - gel.position_3d(a2)[1]).abs());
    }
    let profile3 = dent_profile(
        top.iter().map(|&i| (gel.position_3d(i), gel.reference_position_3d(i))),
        cylinder.x,
        p2.gel.width,
    );
    let dent3 = profile3.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    // Equal to rounding: the rows are images of each other under the period. Positions of ~20
    // carry ulps of 3.6e-15, so 1e-12 is a few hundred of them after thousands of steps; a
    // coupling that saw the axis's ends or counted a bead twice would differ by O(dent) = 1e-2.
    assert!(spread < 1e-12, "the dent differs between rows by {spread:e}");
    // No force along the axis: each bead's push is perpendicular to the infinite axis. (The
    // torque about a horizontal axis is not a property of an infinite rod: the moment of its
    // load about the centre depends on where the period is cut, so such a rod is held against
    // turning, as the 2D cylinder is; docs/model.md.)
    let record = slab.records()[0];
    let (axial, load) = (record.field_force.z.abs(), record.field_force.y);
    assert!(axial < 1e-12 * load, "axial force {axial:e} against the load {load}");

    // The comparison with the 2D gel.
    let flat_gel = flat.gel();
    let profile2 = dent_profile(
        flat_gel.surface().iter().map(|&i| (flat_gel.position_3d(i), flat_gel.reference_position_3d(i))),
        cylinder.x,
        p2.gel.width,
    );
    let dent2 = profile2.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let surface2 = flat_gel.lattice().top_y;
    let surface3 = gel.lattice().top_y;
    let height2 = flat.records()[0].state.pos.y - surface2;
    let height3 = slab.records()[0].state.pos.y - surface3;
    // Beyond the contact (|dx| > sigma) and short of where the periodic images' dents bring
    // the profile through zero (|dx| ~ 22 on this 60-wide gel).
    let window = (6.0, 16.0);
    let (decay2, decay3) = (decay_length(&profile2, window), decay_length(&profile3, window));
    let far = 15.0;
    let (tail2, tail3) = (at(&profile2, far, a), at(&profile3, far, a));
    // Both gels carry the same load per row at rest: the gel's push equals the weight.
    let carried = (load - rod_weight(&slab)).abs() / load;
    assert!(carried < 1e-6, "the slab carries {load}, the rod weighs {}", rod_weight(&slab));
    // The FCC slab is the stiffer solid per row: it sinks less, and its dent is shallower.
    assert!(dent3 > dent2 && dent3 < 0.0, "dent 3D {dent3}, 2D {dent2}");
    let values: BTreeMap<String, f64> = [
        ("limit2d.dent_2d", dent2),
        ("limit2d.dent_3d", dent3),
        ("limit2d.dent_ratio", dent3 / dent2),
        ("limit2d.height_2d", height2),
        ("limit2d.height_3d", height3),
        ("limit2d.decay_2d", decay2),
        ("limit2d.decay_3d", decay3),
        ("limit2d.tail_ratio", tail3 / tail2),
        ("limit2d.row_spread", spread),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    eprintln!("{values:?}");

    markers::check(&values, &|k| k.starts_with("limit2d."), "cargo test --release --test two_d_limit");
}

fn rod_weight(sim: &Simulation<Dim3>) -> f64 {
    sim.stepper().bodies()[0].weight
}
