//! Each friction model against its analytic behaviour, on one Rapier cylinder with no gel:
//! a constant "gel" force holds its weight (normal load N = weight) and a constant tangential
//! drive F pushes it, through the engine's own friction stage (`dynamics::apply_friction`, with
//! the driving force `RigidPipeline::driving_force` gives), exactly as the step hands them over.

use cheerios::dynamics::friction::{
    stribeck_force, Coulomb, Friction, FrictionConfig, FrictionInput, FrictionMemory, FrictionModel,
    FrictionParams, Interface, Power, Stribeck, Viscous,
};
use cheerios::dynamics::{apply_friction, CylinderState, Dim2, RigidBodies, RigidPipeline, RigidSetup};
use cheerios::dynamics::{ContactModel, ContactParams, CylinderParams};
use cheerios::force::coupling::Contact;
use rapier2d_f64::math::Vector;

const DT: f64 = 0.01;

/// One cylinder of mass 1, radius 3, weight `weight`, far from anything.
struct Rig {
    pipeline: RigidPipeline,
    bodies: RigidBodies,
    memory: FrictionMemory,
    model: Box<dyn FrictionModel>,
    weight: f64,
    /// Tangential drive and external torque.
    drive: f64,
    torque: f64,
    /// A single bead `bed_depth` below the centre carrying the whole load (interface tests).
    bed_depth: Option<f64>,
    reactions: Vec<(u32, Vector)>,
}

impl Rig {
    fn new(friction: Friction, weight: f64, drive: f64) -> Rig {
        let cylinder = CylinderParams {
            x: 50.0,
            height: 10.0,
            radius: 3.0,
            weight,
            mass: 1.0,
            sigma: 6.0,
            cutoff: 12.0,
            friction: friction.clone(),
        };
        let contact = ContactParams {
            model: ContactModel::Rapier,
            friction: 0.0,
            soft_cutoff_factor: 2.0,
            solver_iterations: 4,
        };
        let cylinders = [cylinder];
        let setup = RigidSetup {
            cylinders: &cylinders,
            contact: &contact,
            surface_y: 0.0,
            dt: DT,
            hold_x: false,
            period: None,
        };
        let pipeline = RigidPipeline::new(&setup);
        Rig {
            bodies: pipeline.bodies(&setup),
            pipeline,
            memory: FrictionMemory::default(),
            model: friction.build(),
            weight,
            drive,
            torque: 0.0,
            bed_depth: None,
            reactions: Vec::new(),
        }
    }

    fn state(&self) -> CylinderState {
        self.bodies.state(0)
    }

    fn set_velocity(&mut self, v: f64) {
        let mut s = self.state();
        s.vel.x = v;
        self.bodies.set_state(0, s);
    }

    /// One step; returns the friction's power (stick and bead reactions accounted for).
    fn step(&mut self) -> f64 {
        let state = self.state();
        let gel_force = Vector::new(self.drive, self.weight);
        let bead_pos =
            self.bed_depth.map(|d| state.pos - Vector::new(0.0, d)).into_iter().collect::<Vec<_>>();
        let contacts: Vec<Contact> = self
            .bed_depth
            .map(|_| Contact { cylinder: 0, bead: 0, force_on_cylinder: Vector::new(0.0, self.weight) })
            .into_iter()
            .collect();
        let input = FrictionInput {
            pos: state.pos,
            vel: state.vel,
            omega: state.omega,
            mass: 1.0,
            radius: 3.0,
            gel_force,
            driving_force: self.pipeline.driving_force(&self.bodies, 0, gel_force),
            contacts: &contacts,
            beads: &(&bead_pos[..], &[Vector::ZERO][..]),
            periods: None,
            dt: DT,
        };
        let (model, memory) = (self.model.as_ref(), &mut self.memory);
        let out = apply_friction::<Dim2>(
            &mut self.pipeline,
            &mut self.bodies,
            0,
            model,
            memory,
            &input,
            (gel_force, 0.0),
            &mut self.reactions,
        );
        if self.torque != 0.0 {
            // An external torque on top (rolling-resistance test): set the user force again.
            self.pipeline.set_force(&mut self.bodies, 0, gel_force + out.force, out.torque + self.torque);
        }
        self.pipeline.step(&mut self.bodies);
        // Beads here are at rest, so reactions do no work.
        out.power(state.vel, state.omega)
    }

    fn run(&mut self, steps: usize) -> f64 {
        (0..steps).map(|_| self.step()).fold(f64::NEG_INFINITY, f64::max)
    }
}

fn model(m: FrictionConfig) -> Friction {
    Friction { model: m, rolling: 0.0 }
}

/// Relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn viscous_drifts_at_force_over_zeta() {
    let mut rig = Rig::new(model(FrictionConfig::Viscous(Viscous::default())), 10.0, 0.5);
    let max_power = rig.run(2000);
    // The explicit drag's fixed point is exactly F / zeta; 2000 steps are 200 relaxation
    // times (m / zeta = 0.1), so only rounding is left.
    assert!(rel(rig.state().vel.x, 0.05) < 1e-10, "drift {}", rig.state().vel.x);
    assert!(max_power <= 0.0);
}

#[test]
fn power_law_drifts_at_the_root_of_c_v_to_the_n() {
    for (n, c) in [(0.5, 2.0), (2.0, 20.0), (1.0, 10.0)] {
        let cfg = model(FrictionConfig::Power(Power { coefficient: c, exponent: n, ..Power::default() }));
        let mut rig = Rig::new(cfg, 10.0, 0.5);
        let max_power = rig.run(5000);
        let expected = (0.5 / c).powf(1.0 / n);
        // The step map v -> v + dt (F - c v^n) / m has its fixed point at the analytic drift,
        // and contracts (rate c n v^(n-1) dt < 1 here), so rounding is all that is left.
        assert!(rel(rig.state().vel.x, expected) < 1e-9, "n = {n}: {} vs {expected}", rig.state().vel.x);
        assert!(max_power <= 0.0, "n = {n}: power {max_power}");
    }
}

#[test]
fn power_law_with_n_one_is_viscous_step_for_step() {
    let cfg = model(FrictionConfig::Power(Power { coefficient: 10.0, exponent: 1.0, ..Power::default() }));
    let viscous = model(FrictionConfig::Viscous(Viscous::default()));
    let (mut a, mut b) = (Rig::new(cfg, 10.0, 0.3), Rig::new(viscous, 10.0, 0.3));
    for _ in 0..500 {
        a.step();
        b.step();
        assert_eq!(a.state().pos, b.state().pos);
    }
}

fn coulomb(mu_static: f64, mu_kinetic: f64) -> Friction {
    model(FrictionConfig::Coulomb(Coulomb { mu_static, mu_kinetic, ..Coulomb::default() }))
}

#[test]
fn coulomb_sticks_exactly_below_the_static_threshold() {
    // N = 10, mu_s N = 1: a drive of 0.999 must not move the cylinder at all.
    let mut rig = Rig::new(coulomb(0.1, 0.05), 10.0, 0.999);
    let x0 = rig.state().pos.x;
    let max_power = rig.run(1000);
    assert_eq!(rig.state().pos.x, x0, "a stuck cylinder moved");
    assert_eq!(rig.state().vel.x, 0.0);
    assert!(max_power <= 0.0);
}

#[test]
fn coulomb_slides_above_the_threshold_with_kinetic_friction() {
    // Drive 1.001 > mu_s N = 1: it breaks away and accelerates at (F - mu_k N) / m = 0.501.
    let mut rig = Rig::new(coulomb(0.1, 0.05), 10.0, 1.001);
    let max_power = rig.run(1000);
    let t = 1000.0 * DT;
    // Constant force: the velocity after k steps is k dt a, exact up to rounding.
    assert!(rel(rig.state().vel.x, 0.501 * t) < 1e-9, "v = {}", rig.state().vel.x);
    assert!(max_power <= 0.0, "power {max_power}");
}

#[test]
fn coulomb_stops_a_sliding_cylinder_and_keeps_it_stuck() {
    // Drive 0.3 < mu_k N = 0.5: a cylinder sliding at 1 decelerates at 0.2, stops at t = 5,
    // and then sticks (0.3 < mu_s N) with its velocity exactly zero.
    let mut rig = Rig::new(coulomb(0.1, 0.05), 10.0, 0.3);
    rig.set_velocity(1.0);
    let max_power = rig.run(490);
    assert!(rel(rig.state().vel.x, 0.02) < 1e-9, "v(4.9) = {}", rig.state().vel.x);
    rig.run(20);
    let x = rig.state().pos.x;
    assert_eq!(rig.state().vel.x, 0.0);
    // Distance travelled: v0^2 / (2 a) = 2.5, to within one step of travel (v dt < 0.01).
    assert!((x - 50.0 - 2.5).abs() < 0.01, "stopped at {x}");
    rig.run(1000);
    assert_eq!(rig.state().pos.x, x);
    assert!(max_power <= 0.0);
}

fn stribeck(zeta: f64) -> Friction {
    model(FrictionConfig::Stribeck(Stribeck { mu_static: 0.1, mu_kinetic: 0.05, speed: 0.01, zeta }))
}

#[test]
fn stribeck_curve_runs_from_static_to_kinetic_plus_viscous() {
    let f = |v| stribeck_force(0.1, 0.05, 0.01, 2.0, 10.0, v);
    assert!((f(0.0) - 1.0).abs() < 1e-15, "F(0) = mu_s N");
    // At v = v_s the Coulomb part is mu_k + (mu_s - mu_k)/e.
    assert!((f(0.01) - (0.5 + 0.5 / std::f64::consts::E + 0.02)).abs() < 1e-15);
    // Far above v_s only mu_k N + zeta v is left (exp(-100) ~ 4e-44).
    assert!((f(0.1) - (0.5 + 0.2)).abs() < 1e-15);
}

#[test]
fn stribeck_slides_at_the_speed_where_drive_meets_the_curve() {
    // zeta = 50 keeps the curve rising at v = v_s (dF/dv = zeta - 2 (mu_s - mu_k) N / (e v_s)
    // = 50 - 36.8 > 0), so that speed is a stable steady state; the drive that holds it:
    let drive = stribeck_force(0.1, 0.05, 0.01, 50.0, 10.0, 0.01);
    assert!(drive > 1.0, "above mu_s N, so it breaks away from rest");
    let mut rig = Rig::new(stribeck(50.0), 10.0, drive);
    let max_power = rig.run(3000);
    // Fixed point of a contracting step map (rate 13.2 dt = 0.13 per step): rounding only.
    assert!(rel(rig.state().vel.x, 0.01) < 1e-9, "v = {}", rig.state().vel.x);
    assert!(max_power <= 0.0);
    // ...and below mu_s N it never starts.
    let mut rig = Rig::new(stribeck(50.0), 10.0, 0.999);
    rig.run(1000);
    assert_eq!(rig.state().vel.x, 0.0);
}

#[test]
fn interface_friction_rolls_without_slipping() {
    // A disk (m = 1, I = m R^2 / 2 = 4.5) on one still bead a depth d below its centre, pushed
    // by F at the centre. The slip s = v + omega d relaxes to F / (gamma (1 + m d^2 / I)) and
    // the disk then rolls with a = F / (m + I / d^2): its slip ratio s / v falls towards 0.
    let (f, d, gamma, inertia) = (0.1, 5.4, 10.0, 4.5);
    let cfg = model(FrictionConfig::Interface(Interface { gamma }));
    let mut rig = Rig::new(cfg, 10.0, f);
    rig.bed_depth = Some(d);
    let max_power = rig.run(500);
    let v0 = rig.state().vel.x;
    rig.run(500);
    let s = rig.state();
    let accel = (s.vel.x - v0) / (500.0 * DT);
    // The slip's step map contracts at 1 - gamma (1/m + d^2/I) dt = 0.25 per step: after 500
    // steps only rounding is left in the slip and in the acceleration it sets.
    assert!(rel(accel, f / (1.0 + inertia / (d * d))) < 1e-9, "a = {accel}");
    let slip = s.vel.x + s.omega * d;
    assert!(rel(slip, f / (gamma * (1.0 + d * d / inertia))) < 1e-9, "slip = {slip}");
    assert!(slip / s.vel.x < 0.02, "slip ratio {}", slip / s.vel.x);
    assert!(max_power <= 0.0);
    // The bead gets exactly minus the force on the cylinder.
    let (bead, reaction) = rig.reactions[0];
    assert_eq!(bead, 0);
    assert!(reaction.x > 0.0 && reaction.y == 0.0);
}

#[test]
fn rolling_resistance_spins_at_torque_over_coefficient() {
    let cfg = Friction { model: FrictionConfig::Viscous(Viscous::default()), rolling: 1.0 };
    let mut rig = Rig::new(cfg, 10.0, 0.0);
    rig.torque = 0.2;
    let max_power = rig.run(20_000);
    // Relaxation time I / c = 4.5; 200 time units are 44 of them (e^-44 ~ 1e-19).
    assert!(rel(rig.state().omega, 0.2) < 1e-9, "omega = {}", rig.state().omega);
    assert!(max_power <= 0.0);
}

#[test]
fn interface_reactions_conserve_momentum_and_angular_momentum() {
    // A spinning, sliding cylinder touching five moving beads around its lower half.
    let state =
        CylinderState { pos: Vector::new(10.0, 8.0), angle: 0.0, vel: Vector::new(0.3, -0.1), omega: -0.7 };
    let beads: Vec<Vector> =
        (0..5).map(|k| state.pos + 5.4 * Vector::from_angle(-0.4 - 0.6 * k as f64)).collect();
    let bead_vel: Vec<Vector> = (0..5).map(|k| Vector::new(0.01 * k as f64, -0.02)).collect();
    let contacts: Vec<Contact> = (0..5)
        .map(|k| Contact {
            cylinder: 0,
            bead: k,
            force_on_cylinder: (1.0 + k as f64) * (state.pos - beads[k as usize]),
        })
        .collect();
    let input = FrictionInput {
        pos: state.pos,
        vel: state.vel,
        omega: state.omega,
        mass: 1.0,
        radius: 3.0,
        gel_force: Vector::new(0.0, 30.0),
        driving_force: Vector::ZERO,
        contacts: &contacts,
        beads: &(&beads[..], &bead_vel[..]),
        periods: None,
        dt: DT,
    };
    let mut reactions = Vec::new();
    let out = FrictionParams::build(&Interface::default()).apply(
        &input,
        &mut FrictionMemory::default(),
        &mut reactions,
    );
    let on_beads: Vector = reactions.iter().map(|r| r.1).sum();
    // Newton's third law term by term: only rounding of O(1) sums is left.
    assert!((out.force + on_beads).length() < 1e-12, "net force {:?}", out.force + on_beads);
    // Angular momentum about the origin: r_c x F + torque + sum r_j x (-f_j) = 0.
    let net = state.pos.perp_dot(out.force)
        + out.torque
        + reactions.iter().map(|&(j, f)| beads[j as usize].perp_dot(f)).sum::<f64>();
    assert!(net.abs() < 1e-11, "net torque {net}");
    // Total power of the pairs is -sum gamma w s^2 < 0 for this sliding, spinning state.
    let power = out.power(state.vel, state.omega)
        + reactions.iter().map(|&(j, f)| f.dot(bead_vel[j as usize])).sum::<f64>();
    assert!(power < 0.0 && out.torque != 0.0, "power {power}, torque {}", out.torque);
}

#[test]
fn coulomb_without_friction_is_frictionless() {
    // mu_s = mu_k = 0: a cylinder launched against a constant drive must turn round exactly
    // as with no friction at all: v(t) = v0 + F t / m, step for step (no stop at v = 0).
    let mut rig = Rig::new(coulomb(0.0, 0.0), 10.0, -0.5);
    // 0.2023 is not a whole number of steps' worth of F dt / m, so v passes zero mid-step.
    rig.set_velocity(0.2023);
    rig.run(100);
    // 100 steps of dt = 0.01 at a = -0.5: v = 0.2023 - 0.5, up to rounding.
    assert!((rig.state().vel.x + 0.2977).abs() < 1e-12, "v = {}", rig.state().vel.x);
}
