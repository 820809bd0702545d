//! The 3D engine (`Simulation<Dim3>`) as a whole, on a small slab with spheres and a turning
//! rod under Coulomb friction: the same bits on one kernel thread and on two; a state taken,
//! encoded and restored into a freshly built simulation continues bit for bit; the forces the
//! step exchanges between beads and bodies balance, in force and in moment.

use cheerios::dynamics::Dim3;
use cheerios::pipeline::Simulation;
use cheerios::Scenario;
use rapier3d_f64::math::Vector;
use std::path::Path;

/// A 30 x 8 x 24 slab with pinned walls, two spheres and a rod at 30 degrees between them,
/// released at once so everything moves: sinking, sliding, the rod turning.
const SCENARIO: &str = r#"
dimensions = 3

[gel]
width = 30.0
depth = 8.0
length = 24.0
walls = "pinned"

[cylinders]
radius = 2.0

[friction]
model = "coulomb"

[[bodies]]
x = 9.0
z = 12.0

[[bodies]]
x = 21.0
z = 10.0

[[bodies]]
shape = "rod"
length = 4.0
angle = 30.0
x = 15.0
z = 17.0

[run]
duration = 1.0
"#;

fn build(threads: usize) -> Simulation<Dim3> {
    let s = Scenario::from_toml_str(SCENARIO, Path::new("engine.toml"), Some("engine"), &[]).unwrap();
    let mut sim = s.slab_simulation().unwrap();
    sim.set_threads(threads);
    sim
}

fn steps(sim: &mut Simulation<Dim3>, n: usize) {
    (0..n).for_each(|_| sim.step().unwrap());
}

/// The whole state's bytes, as a checkpoint holds them.
fn bytes(sim: &Simulation<Dim3>) -> Vec<u8> {
    postcard::to_allocvec(sim.state()).unwrap()
}

#[test]
fn one_thread_and_two_give_the_same_bits() {
    let (mut one, mut two) = (build(1), build(2));
    steps(&mut one, 300);
    steps(&mut two, 300);
    let rod = one.state().bodies().state(2);
    assert!(rod.omega.length() > 1e-6, "the rod must be turning for the test to mean something");
    assert!(bytes(&one) == bytes(&two), "the state differs between one kernel thread and two");
}

#[test]
fn a_restored_state_continues_bit_for_bit() {
    let mut straight = build(1);
    steps(&mut straight, 150);
    let encoded = bytes(&straight);
    steps(&mut straight, 150);
    let mut resumed = build(1);
    resumed.restore(postcard::from_bytes(&encoded).unwrap()).unwrap();
    steps(&mut resumed, 150);
    assert!(bytes(&straight) == bytes(&resumed), "the resumed run left the uninterrupted one");
    // A state of another slab is refused, not mixed in.
    let other = Scenario::from_toml_str(
        &SCENARIO.replace("length = 24.0", "length = 26.0"),
        Path::new("other.toml"),
        None,
        &[],
    )
    .unwrap();
    let mut wrong = other.slab_simulation().unwrap();
    assert!(wrong.restore(postcard::from_bytes(&encoded).unwrap()).is_err());
}

/// The coupling's forces on the beads (minus each contact's force on its body) and on the
/// bodies sum to zero, and so do their moments about the origin, with each body's force at
/// its centre plus its torque there: the exchange conserves momentum and angular momentum.
/// The walls are not periodic, so positions need no image. Relative 1e-12: sums of a few
/// hundred terms of order the load.
#[test]
fn beads_and_bodies_exchange_equal_and_opposite_forces_and_moments() {
    let mut sim = build(1);
    steps(&mut sim, 200);
    sim.compute_forces().unwrap();
    let (mut force, mut moment, mut scale) = (Vector::ZERO, Vector::ZERO, 0.0f64);
    for c in sim.contacts() {
        let on_bead = -c.force_on_cylinder;
        let at = Vector::from_array(sim.gel().position_3d(c.bead as usize));
        force += on_bead;
        moment += at.cross(on_bead);
        scale = scale.max(on_bead.length() * at.length());
    }
    for r in sim.records() {
        force += r.gel_force;
        moment += r.state.pos.cross(r.gel_force) + r.field_torque;
    }
    assert!(sim.contacts().len() > 100, "the bodies must be sunk into the slab");
    assert!(force.length() < 1e-12 * scale, "net force {force:?}");
    assert!(moment.length() < 1e-12 * scale, "net moment {moment:?} (scale {scale})");
}

/// A free rod at the default mass (1) on a periodic slab, as in `rods-turn.toml`: its tilt
/// about a horizontal axis is restored by the dent (w ~ 26) and damped only through the gel.
/// Rapier's 4 substeps alone feed that mode at 3/16 w² dt ~ 1.3 per time unit, which beat the
/// gel's damping: the tilt grew 3x per 2 time units and the rod left the slab at t = 41. With
/// the engine's exact kick it must stay a horizontal segment: its axis's height difference
/// over its length, |u_y| / |u|, stayed below 1e-4 to t = 40 when measured (the settling's
/// own sway); 1e-3 is 30 times smaller than the tilt the bug had reached by t = 30.
#[test]
fn a_free_rod_at_the_default_mass_stays_level() {
    let toml = r#"
dimensions = 3
[gel]
width = 40.0
depth = 6.0
length = 40.0
walls = "periodic"
[cylinders]
radius = 2.0
density = 0.15
[[bodies]]
shape = "rod"
length = 12.0
x = 20.0
z = 25.0
angle = 30.0
[friction]
zeta = 1.0
[run]
duration = 40.0
"#;
    let s = Scenario::from_toml_str(toml, Path::new("rod.toml"), Some("rod"), &[]).unwrap();
    let mut sim = s.slab_simulation().unwrap();
    let mut worst = 0.0f64;
    for step in 0..4000 {
        sim.step().unwrap();
        if step % 10 == 0 {
            let u = sim.body_states()[0].rotation * Vector::X;
            worst = worst.max(u.y.abs() / u.length());
        }
    }
    assert!(worst < 1e-3, "the rod tilted: |u_y| / |u| reached {worst:.3e}");
}
