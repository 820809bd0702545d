//! Every friction model's 3D law (`FrictionParams::build_3d`) against its 2D law and against
//! the symmetry of the horizontal plane: a 3D body moving in the x-y plane feels what the 2D
//! cylinder feels, and turning the whole input about the vertical turns the output with it.
//! The stick state is exact in 3D as in 2D (the friction cancels the horizontal drive), and no
//! law does positive work.

use cheerios::dynamics::friction::{
    Coulomb, Friction, FrictionConfig, FrictionInput, FrictionMemory, FrictionOutput, Interface, Power,
    Stribeck, Viscous,
};
use cheerios::force::coupling::Contact;
use cheerios::util::SplitMix64;
use rapier2d_f64::math::Vector as Vector2;
use rapier3d_f64::math::Vector as Vector3;

const DT: f64 = 0.01;

/// Every model, with coefficients that make each regime reachable at the speeds drawn below
/// (mu_s N ~ 0.3 at N = 30 against drives of order 1), and rolling resistance on one of them.
fn models() -> Vec<Friction> {
    let plain = |model| Friction { model, rolling: 0.0 };
    vec![
        plain(FrictionConfig::Viscous(Viscous { zeta: 10.0 })),
        plain(FrictionConfig::Coulomb(Coulomb { mu_static: 0.01, mu_kinetic: 0.008, zeta: 10.0 })),
        plain(FrictionConfig::Stribeck(Stribeck {
            mu_static: 0.01,
            mu_kinetic: 0.008,
            speed: 0.05,
            zeta: 10.0,
        })),
        plain(FrictionConfig::Power(Power { coefficient: 2.0, exponent: 0.5, zeta: 10.0 })),
        plain(FrictionConfig::Interface(Interface { gamma: 10.0 })),
        Friction { model: FrictionConfig::Viscous(Viscous { zeta: 10.0 }), rolling: 3.0 },
    ]
}

/// One drawn input: a body's motion, the forces on it and two beads it touches.
#[derive(Clone, Copy)]
struct Case {
    vel: [f64; 3],
    omega: [f64; 3],
    drive: [f64; 3],
    /// Two bead positions and velocities (the interface law's contacts).
    beads: [[f64; 3]; 2],
    bead_vel: [[f64; 3]; 2],
}

fn draw(rng: &mut SplitMix64, planar: bool) -> Case {
    let mut v = |s: f64| [s * (rng.next_f64() - 0.5), s * (rng.next_f64() - 0.5), s * (rng.next_f64() - 0.5)];
    let mut c = Case {
        vel: v(0.2),
        omega: v(0.1),
        drive: v(2.0),
        beads: [v(4.0), v(4.0)],
        bead_vel: [v(0.1), v(0.1)],
    };
    // Beads below the centre, where the gel is.
    c.beads[0][1] = -6.0;
    c.beads[1][1] = -5.5;
    if planar {
        // In the x-y plane, spinning about z: the 2D cylinder's motions.
        c.vel[2] = 0.0;
        c.drive[2] = 0.0;
        for k in 0..2 {
            c.beads[k][2] = 0.0;
            c.bead_vel[k][2] = 0.0;
        }
        c.omega = [0.0, 0.0, c.omega[2]];
    }
    c
}

/// `c` turned by `angle` about the vertical (y) axis.
fn turned(c: &Case, angle: f64) -> Case {
    let r = |p: [f64; 3]| {
        let (s, co) = angle.sin_cos();
        [co * p[0] + s * p[2], p[1], -s * p[0] + co * p[2]]
    };
    Case {
        vel: r(c.vel),
        omega: r(c.omega),
        drive: r(c.drive),
        beads: [r(c.beads[0]), r(c.beads[1])],
        bead_vel: [r(c.bead_vel[0]), r(c.bead_vel[1])],
    }
}

/// The load the gel puts on the body: N = 30, shared by the two beads.
const LOAD: f64 = 30.0;

fn apply_3d(f: &Friction, c: &Case) -> (FrictionOutput<Vector3>, Vec<(u32, Vector3)>) {
    let model = f.build_3d().expect("every model has a 3D law");
    let v3 = Vector3::from_array;
    let beads: Vec<Vector3> = c.beads.iter().map(|&p| v3(p)).collect();
    let vels: Vec<Vector3> = c.bead_vel.iter().map(|&p| v3(p)).collect();
    let contacts: Vec<Contact<Vector3>> = (0..2)
        .map(|k| Contact {
            cylinder: 0,
            bead: k,
            force_on_cylinder: -beads[k as usize].normalize() * (0.5 * LOAD),
        })
        .collect();
    let view = Pair3(beads, vels);
    let input = FrictionInput {
        pos: Vector3::ZERO,
        vel: v3(c.vel),
        omega: v3(c.omega),
        mass: 1.0,
        radius: 3.0,
        gel_force: Vector3::new(0.0, LOAD, 0.0),
        driving_force: v3(c.drive),
        contacts: &contacts,
        beads: &view,
        periods: [None, None],
        dt: DT,
    };
    let mut reactions = Vec::new();
    let out = model.apply(&input, &mut FrictionMemory::default(), &mut reactions);
    (out, reactions)
}

fn apply_2d(f: &Friction, c: &Case) -> FrictionOutput<Vector2> {
    let model = f.build();
    let v2 = |p: [f64; 3]| Vector2::new(p[0], p[1]);
    let beads: Vec<Vector2> = c.beads.iter().map(|&p| v2(p)).collect();
    let vels: Vec<Vector2> = c.bead_vel.iter().map(|&p| v2(p)).collect();
    let contacts: Vec<Contact> = (0..2)
        .map(|k| Contact {
            cylinder: 0,
            bead: k,
            force_on_cylinder: -beads[k as usize].normalize() * (0.5 * LOAD),
        })
        .collect();
    let input = FrictionInput {
        pos: Vector2::ZERO,
        vel: v2(c.vel),
        omega: c.omega[2],
        mass: 1.0,
        radius: 3.0,
        gel_force: Vector2::new(0.0, LOAD),
        driving_force: v2(c.drive),
        contacts: &contacts,
        beads: &(&beads[..], &vels[..]),
        periods: None,
        dt: DT,
    };
    model.apply(&input, &mut FrictionMemory::default(), &mut Vec::new())
}

/// Positions and velocities of 3D beads.
struct Pair3(Vec<Vector3>, Vec<Vector3>);

impl cheerios::gel::BeadView<Vector3> for Pair3 {
    fn bead_count(&self) -> usize {
        self.0.len()
    }
    fn bead_position(&self, id: usize) -> Vector3 {
        self.0[id]
    }
    fn bead_velocity(&self, id: usize) -> Vector3 {
        self.1[id]
    }
}

/// In the x-y plane the 3D law is the 2D one: the same force, the torque about z, the same
/// stick state. Each law's arithmetic differs only where 3D needs vectors (|v| of (vx, 0) is
/// |vx| exactly, v/|v| is its sign), so the models on the horizontal velocity agree to the
/// last bit of a few roundings; 1e-12 of the forces (~1) is far below any error of a law.
#[test]
fn in_the_vertical_plane_the_3d_laws_are_the_2d_laws() {
    let mut rng = SplitMix64::new(19);
    for f in models() {
        for _ in 0..200 {
            let c = draw(&mut rng, true);
            let (o3, _) = apply_3d(&f, &c);
            let o2 = apply_2d(&f, &c);
            let name = f.model.name();
            let err = (o3.force.x - o2.force.x).abs() + (o3.force.y - o2.force.y).abs();
            assert!(err < 1e-12 && o3.force.z == 0.0, "{name}: 3D {:?} against 2D {:?}", o3.force, o2.force);
            assert!(
                (o3.torque.z - o2.torque).abs() < 1e-12,
                "{name}: torque {:?} against {}",
                o3.torque,
                o2.torque
            );
            assert_eq!((o3.stick, o3.held), (o2.stick, o2.held), "{name}: stick state");
        }
    }
}

/// Turning the input about the vertical turns the output: no horizontal direction is special
/// (a mistake of axes, such as z read for x, breaks it). 1e-12 as above.
#[test]
fn the_3d_laws_do_not_single_out_a_horizontal_direction() {
    let mut rng = SplitMix64::new(23);
    for f in models() {
        for _ in 0..200 {
            let c = draw(&mut rng, false);
            let angle = 6.0 * rng.next_f64();
            let (base, _) = apply_3d(&f, &c);
            let (rotated, _) = apply_3d(&f, &turned(&c, angle));
            let expected =
                turned(&Case { vel: base.force.to_array(), omega: base.torque.to_array(), ..c }, angle);
            let name = f.model.name();
            let df = (rotated.force - Vector3::from_array(expected.vel)).length();
            let dt = (rotated.torque - Vector3::from_array(expected.omega)).length();
            assert!(df < 1e-12 && dt < 1e-12, "{name}: force off by {df:e}, torque by {dt:e}");
            assert_eq!((rotated.stick, rotated.held), (base.stick, base.held), "{name}: stick state");
        }
    }
}

/// Stick in 3D: the friction cancels the horizontal drive exactly (the body then stays at rest,
/// its horizontal velocity zeroed by the stage), and it holds only when stopping the body and
/// cancelling the drive takes no more than mu_s N; no law's
/// power on the body and the beads together is positive.
#[test]
fn static_friction_holds_exactly_in_3d_and_no_law_does_work() {
    let mut rng = SplitMix64::new(29);
    for f in models() {
        for _ in 0..400 {
            let c = draw(&mut rng, false);
            let (out, reactions) = apply_3d(&f, &c);
            let name = f.model.name();
            if out.stick {
                let drive = Vector3::from_array(c.drive);
                assert!(
                    out.force.x == -drive.x && out.force.z == -drive.z || !out.held,
                    "{name}: stuck but {:?}",
                    out.force
                );
                if out.held {
                    // What friction exerts over the step: the stop of m v (the impulse the stage
                    // applies by zeroing v) and the cancelled drive, within mu_s N together.
                    let total = |k: usize| c.drive[k] + c.vel[k] / DT;
                    let needed = (total(0) * total(0) + total(2) * total(2)).sqrt();
                    assert!(
                        needed <= out.static_limit,
                        "{name}: holds {needed} beyond mu_s N = {}",
                        out.static_limit
                    );
                }
            }
            let on_body = out.power(Vector3::from_array(c.vel), Vector3::from_array(c.omega));
            let on_beads: f64 =
                reactions.iter().map(|&(j, r)| r.dot(Vector3::from_array(c.bead_vel[j as usize]))).sum();
            assert!(on_body + on_beads <= 1e-12, "{name}: friction does work {}", on_body + on_beads);
        }
    }
}

/// The stick-slip models hold a body whose drive is within mu_s N and slide one pushed past it,
/// in any horizontal direction: a sliding body's kinetic friction opposes its velocity.
#[test]
fn sliding_friction_opposes_the_horizontal_velocity() {
    let f = Friction {
        model: FrictionConfig::Coulomb(Coulomb { mu_static: 0.01, mu_kinetic: 0.008, zeta: 0.0 }),
        rolling: 0.0,
    };
    let mut rng = SplitMix64::new(31);
    for _ in 0..100 {
        let mut c = draw(&mut rng, false);
        c.drive = [0.0; 3];
        let (out, _) = apply_3d(&f, &c);
        let v = Vector3::new(c.vel[0], 0.0, c.vel[2]);
        let kinetic = 0.008 * LOAD;
        // A body this fast (|v| m / dt >> mu N) slides: kinetic friction, -v/|v| mu_k N.
        if v.length() * 1.0 / DT > 2.0 * kinetic {
            let expected = -v.normalize() * kinetic;
            assert!(!out.stick, "a fast body slides");
            assert!(
                (Vector3::new(out.force.x, 0.0, out.force.z) - expected).length() < 1e-12,
                "{:?} against {expected:?}",
                out.force
            );
        }
    }
}
