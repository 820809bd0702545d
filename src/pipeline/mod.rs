//! The coupled simulation and its step, a short pipeline of named stages:
//!
//! 1. `gel_forces`      bond (and cohesion, gravity) forces on the beads at x(n);
//! 2. `coupling_forces` the (sigma/r)^12 gel-cylinder forces at x(n), equal and opposite;
//! 3. `cylinder_forces` gel + contact + friction forces handed to Rapier as user forces;
//! 4. `rigid_step`      one Rapier step of dt (contacts, weight, cylinder motion);
//! 5. `gel_step`        the damped leap-frog of the beads with F(n).
//!
//! Coupling order and accuracy: every force of step n is computed from positions at step n,
//! on both sides, before either side moves (synchronous coupling: neither sees the other's
//! future), so the exchange itself is exact in momentum and second order in dt. The beads
//! integrate with the centred damped leap-frog (second order). Rapier integrates the cylinders
//! with symplectic Euler, which is the leap-frog in kick-drift form, so positions are second
//! order too; the drag -zeta v uses Rapier's stored velocity v(n-1/2), an explicit damping
//! whose error against the centred form is O(zeta dt / m) in the transient decay rate (10 %
//! at the defaults, over a transient of 1/zeta = 0.1 time units) and zero in the steady drift.

mod run;

pub use run::{Observation, Observer, RunReport, StopReason};

use rapier2d_f64::math::Vector;

use crate::compute::{cluster_labels, OutcomeTracker};
use crate::dynamics::friction::{self, FrictionInput, FrictionModel};
use crate::dynamics::{CylinderState, RigidSetup, RigidWorld};
use crate::error::{InputError, Problem, RunError};

use crate::force::bond::{rest_length, BondTerm};
use crate::force::cohesion::CohesionTerm;
use crate::force::coupling::{Coupling, Site};
use crate::force::{soft_contact, BodyForce, GelForce};
use crate::gel::{lattice, Gel};
use crate::integrate::{leapfrog_step, max_mode_rate};
use crate::scenario::{ContactModel, Scenario};

/// Energies of the last force evaluation, by term.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Energies {
    pub gel: f64,
    pub coupling: f64,
    pub cylinder_contact: f64,
}

/// What the gel-only relaxation before loading did.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Relaxation {
    pub steps: u64,
    pub residual_force: f64,
    pub converged: bool,
}

pub struct Simulation {
    pub scenario: Scenario,
    pub gel: Gel,
    gel_terms: Vec<Box<dyn GelForce>>,
    pub coupling: Coupling,
    pub rigid: RigidWorld,
    /// One friction model per cylinder (per-cylinder overrides; a model may hold state).
    friction: Vec<Box<dyn FrictionModel>>,
    /// Per cylinder, this step: sites for the coupling, the gel's force, the friction force.
    sites: Vec<Site>,
    pub gel_force: Vec<Vector>,
    pub friction_force: Vec<Vector>,
    pub friction_torque: Vec<f64>,
    /// Power of friction on each cylinder, bead reactions included (always <= 0).
    pub friction_power: Vec<f64>,
    /// Whether static friction holds each cylinder this step (`FrictionOutput::held`).
    pub held: Vec<bool>,
    /// The fraction of static friction each held cylinder uses this step (`FrictionOutput::static_use`).
    pub static_use: Vec<Option<f64>>,
    /// Load-weighted distance from each centre to the beads it touches (the rolling radius).
    pub contact_radius: Vec<Option<f64>>,
    pub states: Vec<CylinderState>,
    reactions: Vec<(u32, Vector)>,
    pub energies: Energies,
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    /// The stability bound the scenario's dt was checked against.
    pub dt_bound: f64,
    pub relaxation: Relaxation,
    released: bool,
    pub outcome: OutcomeTracker,
    /// Largest bead speed of the last leap-frog step (infinite before the first).
    pub gel_speed: f64,
    /// x range of the beads: a cylinder centre outside it has left the gel.
    gel_span: (f64, f64),
}

impl Simulation {
    /// Builds the gel, relaxes it alone if it is not built stress-free, checks dt, and places
    /// the cylinders. The scenario must already be validated (`Scenario::load` does it).
    pub fn new(scenario: &Scenario) -> Result<Simulation, InputError> {
        let g = &scenario.gel;
        let l = g.bond_length;
        let r0 = rest_length(g.stiffness, l, l)
            .ok_or_else(|| invalid(scenario, "gel.stiffness", "no stable bond length".into()))?;
        let spacing = if g.prestressed { l } else { r0 };
        let built = lattice::build(g.lattice, spacing, g.width, g.depth, g.walls);
        let bonds = BondTerm::new(
            built.bonds.clone(),
            built.bond_scale.iter().map(|s| s * l).collect(),
            g.stiffness,
            l,
            built.info.period,
            built.pos.len(),
        );
        let gel = Gel::from_lattice(built, g.bead_mass, g.damping, g.gravity);
        let dt = scenario.run.dt;

        // Stability: the power-iteration estimate converges from below, so keep a 5 % margin.
        let rate = max_mode_rate(&gel, &bonds, 300) * 1.05;
        let dt_bound = 2.0 / rate.sqrt();
        if dt > dt_bound {
            return Err(invalid(
                scenario,
                "run.dt",
                format!(
                    "dt = {dt} is above the leap-frog stability bound {dt_bound:.5} of this gel \
                     (2 / omega_max, omega_max^2 = {rate:.1} with K = {}, bead mass {}): use dt <= {:.4}",
                    g.stiffness,
                    g.bead_mass,
                    0.9 * dt_bound
                ),
            ));
        }

        let cohesion =
            g.cohesion.then(|| CohesionTerm::new(l, g.cohesion_cutoff * l, &bonds.pairs, gel.period));
        let mut gel_terms: Vec<Box<dyn GelForce>> = vec![Box::new(bonds)];
        if let Some(term) = cohesion {
            gel_terms.push(Box::new(term));
        }
        if g.gravity != 0.0 {
            gel_terms.push(Box::new(BodyForce(gel.body_force)));
        }

        let specs = scenario.cylinder_specs();
        let c = &scenario.cylinders;
        let hold = c.release_time > 0.0;
        let friction: Vec<Box<dyn FrictionModel>> =
            specs.iter().map(|s| friction::build(&s.friction)).collect();
        let rotation = friction.iter().any(|f| f.exerts_torque())
            || (c.contact == ContactModel::Rapier && c.contact_friction > 0.0);
        let mut sim = Simulation {
            scenario: scenario.clone(),
            gel_terms,
            coupling: Coupling::default(),
            rigid: RigidWorld::new(RigidSetup {
                specs: &specs,
                surface_y: gel.lattice.top_y,
                sigma_factor: c.sigma_factor,
                cutoff_factor: c.cutoff_factor,
                contact: c.contact,
                contact_friction: c.contact_friction,
                dt,
                solver_iterations: scenario.run.solver_iterations,
                hold_x: hold,
                period: gel.period,
                rotation,
            }),
            friction,
            sites: Vec::new(),
            gel_force: vec![Vector::ZERO; specs.len()],
            friction_force: vec![Vector::ZERO; specs.len()],
            friction_torque: vec![0.0; specs.len()],
            friction_power: vec![0.0; specs.len()],
            held: vec![false; specs.len()],
            static_use: vec![None; specs.len()],
            contact_radius: vec![None; specs.len()],
            states: Vec::new(),
            reactions: Vec::new(),
            energies: Energies::default(),
            time: 0.0,
            step: 0,
            dt,
            dt_bound,
            relaxation: Relaxation { steps: 0, residual_force: 0.0, converged: true },
            released: !hold,
            outcome: OutcomeTracker::new(scenario.run.rest_speed),
            gel_speed: f64::INFINITY,
            gel_span: gel
                .pos
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.x), hi.max(p.x))),
            gel,
        };
        sim.relaxation = sim.relax_gel(g.relax_tolerance, g.relax_max_steps);
        // The cylinders start above the relaxed surface.
        let top = sim.gel.surface.iter().map(|&i| sim.gel.pos[i].y).fold(f64::NEG_INFINITY, f64::max);
        for (i, spec) in specs.iter().enumerate() {
            let mut s = sim.rigid.state(i);
            s.pos.y = top + spec.height;
            sim.rigid.set_state(i, s);
        }
        sim.states = sim.rigid.states();
        Ok(sim)
    }

    /// Relaxes the gel alone (no cylinders) with its damped dynamics until the largest force on
    /// a mobile bead is below `tolerance`; the result becomes the unloaded reference. A
    /// stress-free lattice is already there and takes no step.
    pub fn relax_gel(&mut self, tolerance: f64, max_steps: u64) -> Relaxation {
        let mut steps = 0;
        loop {
            self.gel_forces();
            let residual = self.gel.max_free_force();
            if residual < tolerance || steps >= max_steps || !residual.is_finite() {
                self.gel.vel.iter_mut().for_each(|v| *v = Vector::ZERO);
                self.gel.reference = self.gel.pos.clone();
                return Relaxation { steps, residual_force: residual, converged: residual < tolerance };
            }
            leapfrog_step(&mut self.gel, self.dt);
            steps += 1;
        }
    }

    /// Advances by one step: the five stages, then the finiteness check.
    pub fn step(&mut self) -> Result<(), RunError> {
        self.compute_forces()?;
        self.advance()
    }

    /// Stages 1-3: every force of this step, from the positions of this step.
    pub fn compute_forces(&mut self) -> Result<(), RunError> {
        if !self.released && self.time >= self.scenario.cylinders.release_time {
            self.rigid.release();
            self.released = true;
        }
        if let Some(term) = self.gel_forces() {
            self.check_energy(term, f64::NAN)?;
        }
        self.coupling_forces();
        self.check_energy("gel-cylinder coupling", self.energies.coupling)?;
        self.cylinder_forces();
        Ok(())
    }

    /// Stages 4-5: move the cylinders (Rapier) and the beads (leap-frog) with those forces.
    pub fn advance(&mut self) -> Result<(), RunError> {
        self.rigid_step();
        self.gel_step()?;
        self.step += 1;
        self.time = self.step as f64 * self.dt;
        self.check_state()
    }

    /// Returns the name of the first term whose energy is not finite, if any.
    fn gel_forces(&mut self) -> Option<&'static str> {
        self.gel.force.iter_mut().for_each(|f| *f = Vector::ZERO);
        let mut energy = 0.0;
        let mut broken = None;
        for term in &mut self.gel_terms {
            let e = term.accumulate(&self.gel.pos, &mut self.gel.force);
            if !e.is_finite() && broken.is_none() {
                broken = Some(term.name());
            }
            energy += e;
        }
        self.energies.gel = energy;
        broken
    }

    fn coupling_forces(&mut self) {
        self.states = self.rigid.states();
        self.sites.clear();
        self.sites.extend(self.rigid.cylinders.iter().zip(&self.states).map(|(c, s)| Site {
            pos: s.pos,
            sigma: c.sigma,
            cutoff: c.cutoff,
        }));
        self.gel_force.iter_mut().for_each(|f| *f = Vector::ZERO);
        self.energies.coupling = self.coupling.accumulate(
            &self.gel.pos,
            &mut self.gel.force,
            &self.sites,
            &mut self.gel_force,
            self.gel.period,
        );
    }

    fn cylinder_forces(&mut self) {
        let n = self.rigid.len();
        let mut contact_force = vec![Vector::ZERO; n];
        self.energies.cylinder_contact = 0.0;
        if self.scenario.cylinders.contact == ContactModel::Soft {
            let pos: Vec<Vector> = self.states.iter().map(|s| s.pos).collect();
            let radius: Vec<f64> = self.rigid.cylinders.iter().map(|c| c.radius).collect();
            self.energies.cylinder_contact = soft_contact::accumulate(
                &pos,
                &radius,
                self.scenario.cylinders.cutoff_factor,
                self.gel.period,
                &mut contact_force,
            );
        }
        let mut first = 0;
        for (i, &contact) in contact_force.iter().enumerate() {
            let count =
                self.coupling.contacts[first..].iter().take_while(|c| c.cylinder as usize == i).count();
            let cyl = &self.rigid.cylinders[i];
            let input = FrictionInput {
                state: &self.states[i],
                mass: cyl.mass,
                radius: cyl.radius,
                gel_force: self.gel_force[i],
                driving_force: self.gel_force[i] + contact + self.rigid.contact_force(i)
                    - Vector::new(0.0, cyl.weight),
                contacts: &self.coupling.contacts[first..first + count],
                bead_pos: &self.gel.pos,
                bead_vel: &self.gel.vel,
                period: self.gel.period,
                dt: self.dt,
            };
            first += count;
            self.reactions.clear();
            let out = self.friction[i].apply(&input, &mut self.reactions);
            self.contact_radius[i] = friction::contact_radius(&input);
            let mut power = out.power(&self.states[i]);
            for &(bead, f) in &self.reactions {
                power += f.dot(self.gel.vel[bead as usize]);
                self.gel.force[bead as usize] += f;
            }
            self.friction_power[i] = power;
            self.friction_force[i] = out.force;
            self.friction_torque[i] = out.torque;
            self.held[i] = out.held;
            self.static_use[i] = out.static_use();
            if out.stick {
                self.rigid.stop_x(i);
            }
            self.rigid.set_force(i, self.gel_force[i] + contact + out.force, out.torque);
        }
    }

    /// Slip ratio of cylinder i: (v_x + omega r_c) / v_x, r_c its contact radius; 0 when it
    /// rolls without slipping, 1 when it slides without turning. None at rest or off the gel.
    pub fn slip_ratio(&self, i: usize) -> Option<f64> {
        let s = self.states[i];
        let r = self.contact_radius[i]?;
        (s.vel.x.abs() > 1e-12).then(|| (s.vel.x + s.omega * r) / s.vel.x)
    }

    fn rigid_step(&mut self) {
        self.rigid.step();
    }

    /// The leap-frog; a bead that jumps by half a spacing in one step means the integration has
    /// gone unstable, and the run stops there rather than fling beads across the domain.
    fn gel_step(&mut self) -> Result<(), RunError> {
        let (moved, bead) = leapfrog_step(&mut self.gel, self.dt);
        self.gel_speed = moved / self.dt;
        if moved.is_nan() || moved > 0.5 * self.gel.lattice.spacing {
            return Err(RunError::Unstable {
                step: self.step,
                time: self.time,
                particle: format!(
                    "bead {bead} at ({:.4}, {:.4})",
                    self.gel.pos[bead].x, self.gel.pos[bead].y
                ),
                term: "leap-frog".into(),
                detail: format!(
                    ": it moved {moved:.3e} in one step (more than half a lattice spacing), so the run is \
                     unstable; try a smaller run.dt or lighter cylinders"
                ),
            });
        }
        Ok(())
    }

    fn check_energy(&self, term: &str, energy: f64) -> Result<(), RunError> {
        if energy.is_finite() {
            return Ok(());
        }
        let bead = (0..self.gel.len())
            .find(|&i| !(self.gel.force[i].is_finite() && self.gel.pos[i].is_finite()))
            .map(|i| format!("bead {i} at ({:.4}, {:.4})", self.gel.pos[i].x, self.gel.pos[i].y))
            .unwrap_or_else(|| "a bead".into());
        Err(RunError::Unstable {
            step: self.step,
            time: self.time,
            particle: bead,
            term: term.into(),
            detail: format!(" (energy {energy}); the state is unstable: try a smaller run.dt"),
        })
    }

    fn check_state(&self) -> Result<(), RunError> {
        let err = |particle: String, term: &str| RunError::Unstable {
            step: self.step,
            time: self.time,
            particle,
            term: term.into(),
            detail: "; the state is unstable: try a smaller run.dt".into(),
        };
        // Beads need no pass here: `gel_step` already stopped on any non-finite or runaway
        // velocity, the only way a position can go bad.
        for i in 0..self.rigid.len() {
            let s = self.rigid.state(i);
            if !(s.pos.is_finite() && s.vel.is_finite() && s.angle.is_finite() && s.omega.is_finite()) {
                return Err(err(format!("cylinder {i}"), "Rapier step"));
            }
            // Off the gel (past a side wall, or below the dish) nothing holds a cylinder: it
            // would fall for ever and turn the run's outcome into nonsense.
            let (lo, hi) = self.gel_span;
            if self.gel.period.is_none() && !(lo..=hi).contains(&s.pos.x) || s.pos.y < 0.0 {
                return Err(RunError::LeftGel {
                    step: self.step,
                    time: self.time,
                    cylinder: i,
                    x: s.pos.x,
                    y: s.pos.y,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }

    pub fn radii(&self) -> Vec<f64> {
        self.rigid.cylinders.iter().map(|c| c.radius).collect()
    }

    /// Cluster label of each cylinder now.
    pub fn clusters(&self) -> Vec<usize> {
        self.clusters_of(&self.rigid.states())
    }

    /// Cluster labels of the given cylinder states (the run loop passes this step's `states`,
    /// read once in the coupling stage, instead of reading Rapier again).
    pub(crate) fn clusters_of(&self, states: &[CylinderState]) -> Vec<usize> {
        let pos: Vec<Vector> = states.iter().map(|s| s.pos).collect();
        cluster_labels(&pos, &self.radii(), self.scenario.cluster_gap(), self.gel.period)
    }

    pub fn released(&self) -> bool {
        self.released
    }

    /// Bead-steps of work per step (for throughput figures).
    pub fn beads(&self) -> usize {
        self.gel.len()
    }
}

fn invalid(scenario: &Scenario, field: &str, message: String) -> InputError {
    InputError::Invalid {
        path: scenario.origin.clone(),
        problems: vec![Problem { field: field.into(), message }],
    }
}
