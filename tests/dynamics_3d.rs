//! The 3D bodies in Rapier (`dynamics::rigid3`): a rod lies at its angle, a force and a torque
//! move a sphere and turn a rod by symplectic Euler with the capsule's own inertia, with one
//! substep or Rapier's four (the inertia from its formula here, not Rapier's), a tilt spring
//! keeps its amplitude, two spheres pressed together across a
//! periodic seam touch there with equal and opposite contact forces, the hold stops horizontal
//! motion, and the state survives a round trip through a checkpoint's bytes bit for bit.

use std::f64::consts::PI;

use cheerios::dynamics::rigid3::{lying_at, RigidBodies, RigidPipeline, RigidSetup};
use cheerios::dynamics::{BodyParams, ContactModel, ContactParams, Shape};
use rapier3d_f64::math::Vector;

fn params(shape: Shape, x: f64, z: f64, angle: f64) -> BodyParams {
    BodyParams {
        shape,
        x,
        z,
        height: 0.0,
        angle,
        radius: 1.0,
        weight: 3.0,
        mass: 2.0,
        sigma: 2.0,
        cutoff: 4.0,
        friction: Default::default(),
    }
}

/// With `substeps` Rapier substeps per step (Rapier's default is 4).
fn contact(model: ContactModel, substeps: usize) -> ContactParams {
    ContactParams { model, friction: 0.0, soft_cutoff_factor: 2.0, solver_iterations: substeps }
}

struct World {
    pipeline: RigidPipeline,
    bodies: RigidBodies,
}

fn world(bodies: &[BodyParams], model: ContactModel, periods: [Option<f64>; 2], hold: bool) -> World {
    world_with(bodies, model, periods, hold, 1)
}

fn world_with(
    bodies: &[BodyParams],
    model: ContactModel,
    periods: [Option<f64>; 2],
    hold: bool,
    substeps: usize,
) -> World {
    let contact = contact(model, substeps);
    let setup = RigidSetup { bodies, contact: &contact, surface_y: 5.0, dt: 0.01, hold, periods };
    let pipeline = RigidPipeline::new(&setup);
    let bodies = pipeline.bodies(&setup);
    World { pipeline, bodies }
}

impl World {
    /// `n` steps with each body's weight held up by its user force, plus `force` and `torque`.
    fn run(&mut self, n: usize, force: &dyn Fn(usize) -> Vector, torque: Vector) {
        for _ in 0..n {
            for i in 0..self.bodies.len() {
                let lift = Vector::new(0.0, self.pipeline.statics()[i].weight, 0.0);
                self.pipeline.set_force(&mut self.bodies, i, lift + force(i), torque);
            }
            self.pipeline.step(&mut self.bodies);
        }
    }

    fn half_axis(&self, i: usize) -> Vector {
        self.pipeline.statics()[i].body(&self.bodies.state(i)).half_axis
    }
}

#[test]
fn a_rod_lies_along_its_angle_in_the_horizontal_plane() {
    for degrees in [0.0, 30.0, 90.0, 135.0, -60.0] {
        let a = f64::to_radians(degrees);
        let w = world(
            &[params(Shape::Rod { length: 6.0 }, 10.0, 10.0, a)],
            ContactModel::Rapier,
            [None, None],
            false,
        );
        let u = w.half_axis(0);
        let expected = Vector::new(3.0 * a.cos(), 0.0, 3.0 * a.sin());
        // One quaternion rotation of an exact vector: a few ulps of its length.
        assert!((u - expected).length() < 1e-14, "{degrees} deg: half axis {u:?}, expected {expected:?}");
    }
    assert_eq!(lying_at(0.0) * Vector::X, Vector::X);
}

/// Symplectic Euler from rest under a constant acceleration a: after n steps of dt the
/// displacement is a dt^2 n (n + 1) / 2 (velocity first, then position, each step).
fn euler_distance(a: f64, dt: f64, n: usize) -> f64 {
    a * dt * dt * (n * (n + 1)) as f64 / 2.0
}

/// A capsule's moment of inertia about an axis through its centre across its segment: the
/// cylinder's m (L^2/12 + R^2/4) and, for each hemisphere, m (2R^2/5 + h^2 + 3hR/4) (its own
/// 83/320 m R^2 moved from its centroid, 3R/8 beyond the segment's end h = L/2).
fn capsule_transverse_inertia(mass: f64, radius: f64, length: f64) -> f64 {
    let (r, h) = (radius, 0.5 * length);
    let (cylinder, hemispheres) = (PI * r * r * length, 4.0 / 3.0 * PI * r * r * r);
    let density = mass / (cylinder + hemispheres);
    let (mc, mh) = (density * cylinder, 0.5 * density * hemispheres);
    mc * (length * length / 12.0 + r * r / 4.0) + 2.0 * mh * (0.4 * r * r + h * h + 0.75 * h * r)
}

/// With one substep Rapier's integrator is symplectic Euler; with its default 4 the engine's
/// kick shift (`world::Stepping::kick_shift`) must make it the same step, where Rapier's own
/// substeps alone move a body by a dt² n(n+1)/2 - 3/8 a dt² n (3e-3 of it off here).
#[test]
fn forces_move_a_sphere_and_torques_turn_a_rod_by_their_inertia() {
    for substeps in [1, 4] {
        push_and_turn(substeps);
    }
}

fn push_and_turn(substeps: usize) {
    let (length, a0, n) = (6.0, 0.3, 200);
    let mut w = world_with(
        &[params(Shape::Sphere, 4.0, 4.0, 0.0), params(Shape::Rod { length }, 12.0, 12.0, a0)],
        ContactModel::Soft,
        [None, None],
        false,
        substeps,
    );
    let push = Vector::new(0.5, 0.0, -0.25);
    let tau = 0.2;
    w.run(n, &|i| if i == 0 { push } else { Vector::ZERO }, Vector::new(0.0, tau, 0.0));
    let moved = w.bodies.state(0).pos - Vector::new(4.0, 5.0, 4.0);
    let expected = push * euler_distance(1.0 / 2.0, 0.01, n);
    // 200 steps of sums of exact-ish terms: 1e-12 of a displacement of order 1.
    assert!(
        (moved - expected).length() < 1e-12,
        "{substeps} substeps: sphere moved {moved:?}, expected {expected:?}"
    );
    // The torque on the sphere (its rotation locked, no friction) must not turn it.
    assert_eq!(w.bodies.state(0).omega, Vector::ZERO);
    let u = w.half_axis(1);
    let angle = u.z.atan2(u.x);
    let alpha = tau / capsule_transverse_inertia(2.0, 1.0, length);
    let turned = euler_distance(alpha, 0.01, n);
    // A turn about +y carries x towards -z. Rapier's quaternion update is not the exact
    // exponential: 7e-9 of the turn was measured; 1e-6 of it still tells an inertia without the
    // caps' 3R/8 offset (9 % off here) or a wrong axis.
    assert!(
        (angle - (a0 - turned)).abs() < 1e-6 * turned,
        "{substeps} substeps: rod at {angle}, expected {} (turned {turned})",
        a0 - turned
    );
    assert!(turned > 0.02, "the test must turn the rod measurably");
    assert!(
        u.y.abs() < 1e-12 && (u.length() - 0.5 * length).abs() < 1e-12,
        "the rod stays a horizontal segment"
    );
}

/// A tilt spring on a free rod (the gel's restoring torque, without the gel's damping),
/// w = 20, over 50 periods at Rapier's default 4 substeps: the symplectic step keeps the
/// amplitude within its modified energy's bound (a relative swing of about w dt / 2 = 10 %;
/// 15 % allowed), where Rapier's substepped kick alone grows it by exp(3/16 w² dt t) = e^23
/// (a free rod on the gel at the default mass tilted out of the slab by t = 41 that way).
#[test]
fn a_rods_tilt_spring_keeps_its_amplitude() {
    let (length, theta0, omega) = (6.0, 1e-3, 20.0);
    let mut w = world_with(
        &[params(Shape::Rod { length }, 0.0, 0.0, 0.0)],
        ContactModel::Soft,
        [None, None],
        false,
        4,
    );
    let inertia = capsule_transverse_inertia(2.0, 1.0, length);
    let mut s = w.bodies.state(0);
    s.rotation = rapier3d_f64::math::Rotation::from_rotation_z(theta0);
    w.bodies.set_state(0, s);
    let period = (std::f64::consts::TAU / omega / 0.01).round() as usize;
    let lift = Vector::new(0.0, w.pipeline.statics()[0].weight, 0.0);
    let mut peak = vec![0.0f64; 50];
    for step in 0..50 * period {
        let q = w.bodies.state(0).rotation;
        let tilt = 2.0 * q.z.atan2(q.w);
        w.pipeline.set_force(&mut w.bodies, 0, lift, Vector::new(0.0, 0.0, -inertia * omega * omega * tilt));
        w.pipeline.step(&mut w.bodies);
        peak[step / period] = peak[step / period].max(tilt.abs());
    }
    for (i, p) in peak.iter().enumerate() {
        assert!((p / theta0 - 1.0).abs() < 0.15, "period {i}: amplitude {p:.3e} against {theta0:.0e}");
    }
}

/// Two spheres pushed towards each other across the seam of a slab periodic in x and z: Rapier
/// sees them through the ghosts, so they come to rest touching across the seam (no deeper than
/// its contact tolerance), their momenta stay opposite, and each one's measured contact force
/// holds its push.
#[test]
fn spheres_touch_across_a_periodic_seam() {
    let (px, pz) = (20.0, 16.0);
    let spheres = [params(Shape::Sphere, 1.5, 15.0, 0.0), params(Shape::Sphere, 18.8, 0.6, 0.0)];
    let mut w = world(&spheres, ContactModel::Rapier, [Some(px), Some(pz)], false);
    // From 0 towards 1 across both seams: (-2.7, 0, +1.6) by the nearest image.
    let towards = Vector::new(-2.7, 0.0, 1.6).normalize();
    let push = |i: usize| if i == 0 { towards * 0.3 } else { towards * -0.3 };
    w.run(1500, &push, Vector::ZERO);
    let (a, b) = (w.bodies.state(0), w.bodies.state(1));
    let mut d = b.pos - a.pos;
    d.x -= px * (d.x / px).round();
    d.z -= pz * (d.z / pz).round();
    for s in [a, b] {
        assert!(
            (0.0..px).contains(&s.pos.x) && (0.0..pz).contains(&s.pos.z),
            "a centre left the box: {:?}",
            s.pos
        );
    }
    // Rapier's allowed linear error is 0.005 length units per unit length: 0.02 is 4 of it.
    assert!((d.length() - 2.0).abs() < 0.02, "spheres {} apart across the seam, expected 2", d.length());
    let momentum = (a.vel + b.vel) * 2.0;
    assert!(momentum.length() < 1e-9, "momentum {momentum:?}");
    for i in 0..2 {
        let held = w.bodies.contact_force(i) + push(i);
        assert!(
            held.length() < 1e-3,
            "body {i}: contact force {:?} against push {:?}",
            w.bodies.contact_force(i),
            push(i)
        );
    }
}

#[test]
fn the_hold_stops_horizontal_motion_until_release() {
    let rod = [params(Shape::Rod { length: 4.0 }, 10.0, 10.0, 0.5)];
    let mut w = world(&rod, ContactModel::Rapier, [None, None], true);
    let push = |_: usize| Vector::new(1.0, -0.5, 1.0);
    w.run(50, &push, Vector::new(0.1, 0.2, 0.3));
    let s = w.bodies.state(0);
    assert_eq!((s.pos.x, s.pos.z, s.omega), (10.0, 10.0, Vector::ZERO), "held: {s:?}");
    assert!(s.pos.y < 5.0, "the hold leaves the body free to sink");
    w.pipeline.release(&mut w.bodies);
    w.run(50, &push, Vector::ZERO);
    let s = w.bodies.state(0);
    assert!(s.pos.x > 10.0 && s.pos.z > 10.0, "released: {s:?}");
}

#[test]
fn a_checkpoints_bytes_restore_the_state_bit_for_bit() {
    let bodies = [params(Shape::Sphere, 3.0, 3.0, 0.0), params(Shape::Rod { length: 5.0 }, 6.5, 4.0, 1.0)];
    let mut w = world(&bodies, ContactModel::Rapier, [Some(12.0), Some(12.0)], false);
    let push = |i: usize| if i == 0 { Vector::new(0.4, 0.0, 0.1) } else { Vector::new(-0.4, 0.0, 0.0) };
    w.run(300, &push, Vector::new(0.0, 0.05, 0.0));
    let bytes = postcard::to_stdvec(&w.bodies).unwrap();
    let mut restored = world(&bodies, ContactModel::Rapier, [Some(12.0), Some(12.0)], false);
    restored.bodies = postcard::from_bytes(&bytes).unwrap();
    restored.pipeline.check(&restored.bodies).unwrap();
    w.run(300, &push, Vector::new(0.0, 0.05, 0.0));
    restored.run(300, &push, Vector::new(0.0, 0.05, 0.0));
    for i in 0..2 {
        assert_eq!(w.bodies.state(i), restored.bodies.state(i), "body {i}");
    }
    let other = world(&bodies[..1], ContactModel::Rapier, [None, None], false);
    assert!(
        other.pipeline.check(&restored.bodies).is_err(),
        "a checkpoint of two bodies for a scenario of one"
    );
}
