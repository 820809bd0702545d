//! The soft body-body pair in 3D (`force::soft_contact::soft_pairs`): between spheres by their
//! centres, between rods by the closest points of their axis segments, with the torque each
//! force makes about its body's centre. Forces and torques against central differences of the
//! energy, Newton's third law for forces and moments, and the segment distance against a
//! brute-force search over both segments.

use cheerios::force::soft_contact::{closest_points, soft_pairs};
use cheerios::force::Body;
use cheerios::util::SplitMix64;
use rapier3d_f64::math::Vector;

fn body(pos: Vector, half_axis: Vector, radius: f64) -> Body<Vector> {
    Body { pos, half_axis, radius, mass: 1.0, weight: 1.0, sigma: 2.0 * radius, cutoff: 4.0 * radius }
}

/// Two rods crossing at an angle, a rod end-on to another, a sphere by a rod's side, a sphere
/// pair: every kind of closest pair (interior-interior, end-interior, point-segment, points).
fn bodies() -> Vec<Body<Vector>> {
    vec![
        body(Vector::new(0.0, 0.0, 0.0), Vector::new(3.0, 0.0, 0.4), 1.0),
        body(Vector::new(1.0, 2.6, 0.5), Vector::new(0.3, 0.2, 2.5), 1.0),
        body(Vector::new(9.0, 0.4, 0.0), Vector::new(2.0, 0.0, 0.0), 1.0),
        body(Vector::new(13.5, 0.0, 0.8), Vector::new(0.0, 0.3, 2.0), 1.2),
        body(Vector::new(9.5, 2.4, 1.0), Vector::ZERO, 0.8),
        body(Vector::new(15.0, 3.0, 4.0), Vector::ZERO, 1.0),
        body(Vector::new(17.2, 3.5, 4.6), Vector::ZERO, 1.0),
    ]
}

fn evaluate(bodies: &[Body<Vector>]) -> (f64, Vec<Vector>, Vec<Vector>) {
    let mut force = vec![Vector::ZERO; bodies.len()];
    let mut torque = vec![Vector::ZERO; bodies.len()];
    let e = soft_pairs(bodies, &mut force, Some(&mut torque), 2.0, [None, None]);
    (e, force, torque)
}

fn rotate(v: Vector, n: Vector, angle: f64) -> Vector {
    v * angle.cos() + n.cross(v) * angle.sin() + n * (n.dot(v) * (1.0 - angle.cos()))
}

/// Central differences with h = 1e-6 on energies of order 1e-3 to 10: 1e-5 relative with a
/// 1e-7 floor is far above their error (h^2 U''' and 1e-16 U / h) and below any wrong lever.
fn close(name: &str, analytic: f64, fd: f64) {
    let tol = 1e-5 * analytic.abs().max(fd.abs()) + 1e-7;
    assert!((analytic - fd).abs() < tol, "{name}: analytic {analytic} vs finite difference {fd}");
}

#[test]
fn soft_forces_and_torques_are_minus_the_energy_gradient() {
    const H: f64 = 1e-6;
    let b = bodies();
    let (e, force, torque) = evaluate(&b);
    assert!(e > 0.0);
    for i in 0..b.len() {
        let moved = |f: &dyn Fn(&mut Body<Vector>)| {
            let mut s = b.clone();
            f(&mut s[i]);
            evaluate(&s).0
        };
        for (axis, &analytic) in force[i].to_array().iter().enumerate() {
            let up = moved(&|s| s.pos[axis] += H);
            let down = moved(&|s| s.pos[axis] -= H);
            close(&format!("body {i} axis {axis}"), analytic, -(up - down) / (2.0 * H));
        }
        for n in [Vector::X, Vector::Y, Vector::Z] {
            let up = moved(&|s| s.half_axis = rotate(b[i].half_axis, n, H));
            let down = moved(&|s| s.half_axis = rotate(b[i].half_axis, n, -H));
            close(&format!("body {i} torque about {n:?}"), torque[i].dot(n), -(up - down) / (2.0 * H));
        }
    }
    assert!(force.iter().filter(|f| f.length() > 1e-3).count() >= 6, "most bodies must feel the pair");
    assert!(torque[0].length() > 1e-3 && torque[1].length() > 1e-3, "crossing rods turn each other");
    let total: Vector = force.iter().copied().sum();
    let moment: Vector =
        b.iter().zip(force.iter().zip(&torque)).map(|(s, (f, t))| s.pos.cross(*f) + *t).sum();
    let scale: f64 = force.iter().map(|f| f.length()).sum();
    assert!(total.length() < 1e-12 * scale && moment.length() < 1e-11 * scale, "{total:?} {moment:?}");
}

/// The closest points of two segments against a search over a fine grid of both parameters:
/// the exact distance can only be below the grid's (by at most its spacing times the
/// segments' lengths), never above it.
#[test]
fn closest_points_of_two_segments_are_the_closest() {
    let mut rng = SplitMix64::new(1);
    let mut next = move || rng.next_f64() - 0.5;
    for case in 0..200 {
        let v = |next: &mut dyn FnMut() -> f64, s: f64| Vector::new(next() * s, next() * s, next() * s);
        let (u1, u2) = (v(&mut next, 6.0), if case % 5 == 0 { Vector::ZERO } else { v(&mut next, 6.0) });
        let d = v(&mut next, 8.0);
        let (p1, p2) = closest_points(u1, d, u2);
        let exact = (p2 - p1).length();
        let n = 400;
        let mut grid = f64::INFINITY;
        for i in 0..=n {
            let a = u1 * (2.0 * i as f64 / n as f64 - 1.0);
            for j in 0..=n {
                grid = grid.min((d + u2 * (2.0 * j as f64 / n as f64 - 1.0) - a).length());
            }
        }
        let step = 2.0 * (u1.length() + u2.length()) / n as f64;
        assert!(exact <= grid + 1e-12 && grid - exact <= step, "case {case}: exact {exact}, grid {grid}");
    }
}
