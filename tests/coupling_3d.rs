//! The gel-body coupling in 3D: a sphere (point axis) and rods (axis segments, tilted and
//! turned) among random beads. Forces on beads and bodies and the rods' torques are checked
//! against central differences of the one energy, the forces and torques against Newton's third
//! law (momentum and angular momentum), and the near lists against a brute-force search written
//! here (its own parametrisation of the segment) as beads jiggle and the rods move and turn
//! across periodic seams.

use cheerios::force::coupling::Coupling;
use cheerios::force::Body;
use cheerios::util::SplitMix64;
use rapier3d_f64::math::Vector;

fn body(pos: Vector, half_axis: Vector) -> Body<Vector> {
    Body { pos, half_axis, radius: 1.0, mass: 2.0, weight: 1.0, sigma: 2.0, cutoff: 4.0 }
}

/// The bodies: a sphere, a rod along a tilted direction, a rod lying in the plane at 30 degrees.
fn bodies() -> Vec<Body<Vector>> {
    let a = 30f64.to_radians();
    vec![
        body(Vector::new(3.0, 5.5, 2.5), Vector::ZERO),
        body(Vector::new(8.0, 5.2, 6.0), Vector::new(2.0, 0.4, 1.0)),
        body(Vector::new(14.0, 5.6, 4.0), Vector::new(2.5 * a.cos(), 0.0, 2.5 * a.sin())),
    ]
}

/// Distance from `p` to the segment from `a` to `b`, by its own parametrisation.
fn segment_distance(p: Vector, a: Vector, b: Vector) -> f64 {
    let e = b - a;
    let t =
        if e.length_squared() == 0.0 { 0.0 } else { ((p - a).dot(e) / e.length_squared()).clamp(0.0, 1.0) };
    (p - (a + e * t)).length()
}

fn fold(d: f64, period: Option<f64>) -> f64 {
    match period {
        Some(p) => d - p * (d / p).round(),
        None => d,
    }
}

/// Beads in a box under the bodies, none closer than 1.3 sigma to an axis (where r^-12 would
/// dwarf the differences' resolution).
fn beads(seed: u64, n: usize) -> Vec<Vector> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let p = Vector::new(rng.next_f64() * 18.0, 1.0 + rng.next_f64() * 4.0, rng.next_f64() * 9.0);
        if bodies().iter().all(|b| segment_distance(p, b.pos - b.half_axis, b.pos + b.half_axis) > 2.6) {
            out.push(p);
        }
    }
    out
}

struct Evaluation {
    energy: f64,
    on_beads: Vec<Vector>,
    on_bodies: Vec<Vector>,
    torques: Vec<Vector>,
}

fn evaluate(beads: &[Vector], bodies: &[Body<Vector>]) -> Evaluation {
    let mut c = Coupling::<Vector>::default();
    let mut on_bodies = vec![Vector::ZERO; bodies.len()];
    let energy = c.accumulate(&beads.to_vec(), bodies, &mut on_bodies, [None, None]);
    let mut on_beads = vec![Vector::ZERO; beads.len()];
    for k in &c.contacts {
        on_beads[k.bead as usize] -= k.force_on_cylinder;
    }
    Evaluation { energy, on_beads, on_bodies, torques: c.torques.clone() }
}

/// Central differences with h = 1e-6: truncation ~ h^2 U''' (below 1e-9 of the forces here)
/// and rounding ~ 1e-16 U / h (1e-10 of U): 1e-5 relative with a 1e-6 floor is 1000 times both
/// and far below any wrong sign, factor or lever.
fn close(name: &str, analytic: f64, fd: f64) {
    let tol = 1e-5 * analytic.abs().max(fd.abs()) + 1e-6;
    assert!((analytic - fd).abs() < tol, "{name}: analytic {analytic} vs finite difference {fd}");
}

const H: f64 = 1e-6;

/// Rodrigues' rotation of `v` by `angle` about the unit vector `n`.
fn rotate(v: Vector, n: Vector, angle: f64) -> Vector {
    v * angle.cos() + n.cross(v) * angle.sin() + n * (n.dot(v) * (1.0 - angle.cos()))
}

#[test]
fn forces_and_rod_torques_are_minus_the_energy_gradient() {
    let beads = beads(5, 900);
    let sites = bodies();
    let e = evaluate(&beads, &sites);
    assert!(e.energy > 0.0 && e.on_beads.iter().filter(|f| f.length() > 1e-3).count() > 50);
    let mut p = beads.clone();
    for i in (0..beads.len()).filter(|&i| e.on_beads[i].length() > 1e-3).take(60) {
        for axis in 0..3 {
            p[i][axis] = beads[i][axis] + H;
            let up = evaluate(&p, &sites).energy;
            p[i][axis] = beads[i][axis] - H;
            let down = evaluate(&p, &sites).energy;
            p[i] = beads[i];
            close(&format!("bead {i} axis {axis}"), e.on_beads[i][axis], -(up - down) / (2.0 * H));
        }
    }
    for (b, site) in sites.iter().enumerate() {
        let moved = |f: &dyn Fn(&mut Body<Vector>)| {
            let mut s = sites.clone();
            f(&mut s[b]);
            evaluate(&beads, &s).energy
        };
        for axis in 0..3 {
            let up = moved(&|s| s.pos[axis] += H);
            let down = moved(&|s| s.pos[axis] -= H);
            close(&format!("body {b} axis {axis}"), e.on_bodies[b][axis], -(up - down) / (2.0 * H));
        }
        // Turning the body by theta about n changes the energy by -torque . n theta.
        for n in [Vector::X, Vector::Y, Vector::Z, Vector::new(1.0, -2.0, 0.5).normalize()] {
            let up = moved(&|s| s.half_axis = rotate(site.half_axis, n, H));
            let down = moved(&|s| s.half_axis = rotate(site.half_axis, n, -H));
            close(&format!("body {b} torque about {n:?}"), e.torques[b].dot(n), -(up - down) / (2.0 * H));
        }
    }
    assert_eq!(e.torques[0], Vector::ZERO, "a sphere feels no torque");
    assert!(e.torques[1].length() > 1e-3 && e.torques[2].length() > 1e-3, "the rods must be turned");
}

/// Newton's third law for forces and for moments: the beads' forces and the bodies' cancel, and
/// so do their moments about the origin (the bodies' forces act at their axes' closest points,
/// which the torques about the centres carry). Sums of ~1e3 terms of size ~1e2 round to ~1e-11
/// of the largest: 1e-11 of the sum of magnitudes is a margin of ~10.
#[test]
fn forces_and_moments_balance() {
    let beads = beads(9, 1200);
    let sites = bodies();
    let e = evaluate(&beads, &sites);
    let force: Vector = e.on_beads.iter().chain(&e.on_bodies).copied().sum();
    let scale: f64 = e.on_beads.iter().map(|f| f.length()).sum();
    assert!(force.length() < 1e-11 * scale, "forces sum to {force:?} (scale {scale})");
    let mut moment = Vector::ZERO;
    let mut moment_scale = 0.0;
    for (p, f) in beads.iter().zip(&e.on_beads) {
        moment += p.cross(*f);
        moment_scale += p.cross(*f).length();
    }
    for (s, (f, t)) in sites.iter().zip(e.on_bodies.iter().zip(&e.torques)) {
        moment += s.pos.cross(*f) + *t;
    }
    assert!(moment.length() < 1e-11 * moment_scale, "moments sum to {moment:?} (scale {moment_scale})");
}

/// Beads jiggle, the rods travel several skins across both seams of a periodic box and turn, and
/// at every step each body's contacts are exactly the beads within its cutoff of its axis by
/// brute force: a list kept one step too long (a turn not counted in the travel) or a rebuild
/// that misses a bead shows up as a missing contact.
#[test]
fn near_lists_match_brute_force_as_rods_move_and_turn() {
    // Periods above twice the reach of a rod's axis (half its length plus the cutoff), so that
    // the nearest image of the centre is the nearest of every point of the axis.
    let (px, pz) = (24.0, 20.0);
    let mut rng = SplitMix64::new(3);
    let mut beads: Vec<Vector> = (0..3000)
        .map(|_| Vector::new(rng.next_f64() * px, rng.next_f64() * 5.0, rng.next_f64() * pz))
        .collect();
    let mut sites = bodies();
    let mut coupling = Coupling::<Vector>::default();
    let mut force = vec![Vector::ZERO; sites.len()];
    for step in 0..300 {
        coupling.accumulate(&beads, &sites, &mut force, [Some(px), Some(pz)]);
        let got: Vec<(u32, u32)> = coupling.contacts.iter().map(|c| (c.cylinder, c.bead)).collect();
        let mut brute = Vec::new();
        for (b, s) in sites.iter().enumerate() {
            for (j, p) in beads.iter().enumerate() {
                let d = *p - s.pos;
                let image = Vector::new(fold(d.x, Some(px)), d.y, fold(d.z, Some(pz)));
                if segment_distance(image, -s.half_axis, s.half_axis) < s.cutoff {
                    brute.push((b as u32, j as u32));
                }
            }
        }
        assert_eq!(got, brute, "step {step}");
        let largest = 0.02;
        for p in &mut beads {
            let d = Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5)
                .normalize_or_zero();
            *p += d * (largest * rng.next_f64());
        }
        coupling.note_displacement(largest);
        sites[1].pos += Vector::new(0.07, 0.0, 0.05);
        sites[1].half_axis = rotate(sites[1].half_axis, Vector::Y, 0.02);
        sites[2].half_axis = rotate(sites[2].half_axis, Vector::new(0.0, 0.6, 0.8), -0.03);
        sites[2].pos -= Vector::new(0.04, 0.0, 0.06);
        for s in &mut sites {
            s.pos.x = s.pos.x.rem_euclid(px);
            s.pos.z = s.pos.z.rem_euclid(pz);
        }
    }
}
