//! Every force term of a simulation, built from its parameters in one place (`ForceField::new`)
//! and evaluated in one call (`ForceField::compute`) by the step and by the minimiser alike:
//! gel terms among the beads, the gel-cylinder coupling between beads and cylinders, and the
//! cylinder-side terms. The two uses differ only where they must (`Mode`, after LAMMPS's
//! `min_post_force`): in the dynamics Rapier applies each cylinder's weight through its
//! gravity, so the field leaves it out; the minimiser has no Rapier step, so the field adds
//! the weight as a dead load with its energy W y. Friction is not a force term: it acts on
//! velocities, and the step applies it after the field (docs/architecture.md).

use rapier2d_f64::math::Vector;
use serde::Serialize;

use super::bond::BondTerm;
use super::cohesion::CohesionTerm;
use super::coupling::{Contact, Coupling};
use super::gravity::GelGravity;
use super::soft_contact::SoftContact;
use super::{Body, CylinderForce, GelForce};
use crate::gel::Gel;
use crate::pipeline::params::{ContactModel, ContactParams, GelParams};

/// What the field is evaluated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A time step: the weight is Rapier's.
    Dynamics,
    /// Energy minimisation: the weight is a dead load of the field.
    Minimisation,
}

/// The energy of each term at the last evaluation, by name, in evaluation order.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Energies {
    entries: Vec<(&'static str, f64)>,
}

impl Energies {
    /// The energy of the term called `name` (0 when there is no such term).
    pub fn get(&self, name: &str) -> f64 {
        self.entries.iter().find(|(n, _)| *n == name).map_or(0.0, |e| e.1)
    }

    /// Every term's energy, in evaluation order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.entries.iter().copied()
    }

    /// The sum of every term's energy.
    pub fn total(&self) -> f64 {
        self.entries.iter().map(|e| e.1).sum()
    }

    /// The sum of the gel terms' energies (bonds, cohesion, gravity).
    pub fn gel(&self) -> f64 {
        self.entries.iter().filter(|(n, _)| GEL_TERMS.contains(n)).map(|e| e.1).sum()
    }

    fn set(&mut self, name: &'static str, energy: f64) {
        match self.entries.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 = energy,
            None => self.entries.push((name, energy)),
        }
    }
}

const GEL_TERMS: [&str; 3] = ["bond", "cohesion", "gel gravity"];

/// The forces the field puts on each cylinder.
#[derive(Debug, Clone, Default)]
pub struct CylinderForces {
    /// The gel's push on each cylinder (the coupling).
    pub gel: Vec<Vector>,
    /// The cylinder-side terms (soft contact, ...).
    pub terms: Vec<Vector>,
    /// Everything the field applies: `gel + terms`, and in `Mode::Minimisation` minus the
    /// weight as well.
    pub total: Vec<Vector>,
}

/// A term whose energy came out non-finite: its name and the energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFinite {
    /// The term's name.
    pub term: &'static str,
    /// Its energy.
    pub energy: f64,
}

/// The force terms of one simulation.
pub struct ForceField {
    gel_terms: Vec<Box<dyn GelForce>>,
    coupling: Coupling,
    cylinder_terms: Vec<Box<dyn CylinderForce>>,
    energies: Energies,
}

impl ForceField {
    /// Every term the parameters ask for: the bonds of the lattice, cohesion and gel gravity
    /// if they are on, the coupling, and soft contact with `contact = "soft"`.
    pub fn new(gel: &GelParams, bonds: BondTerm, contact: &ContactParams, beads: &Gel) -> ForceField {
        let mut gel_terms: Vec<Box<dyn GelForce>> = Vec::new();
        let cohesion = gel
            .cohesion_cutoff
            .map(|rc| CohesionTerm::new(gel.bond_length, rc, &bonds.pairs, beads.period()));
        gel_terms.push(Box::new(bonds));
        if let Some(term) = cohesion {
            gel_terms.push(Box::new(term));
        }
        if gel.gravity != 0.0 {
            gel_terms.push(Box::new(GelGravity(Vector::new(0.0, -gel.bead_mass * gel.gravity))));
        }
        let mut cylinder_terms: Vec<Box<dyn CylinderForce>> = Vec::new();
        if contact.model == ContactModel::Soft {
            cylinder_terms.push(Box::new(SoftContact {
                cutoff_factor: contact.soft_cutoff_factor,
                period: beads.period(),
            }));
        }
        ForceField { gel_terms, coupling: Coupling::default(), cylinder_terms, energies: Energies::default() }
    }

    /// Every force at the current positions: the gel terms and the coupling into the beads'
    /// force (which starts from zero), the coupling and the cylinder-side terms into `out`.
    /// The first term whose energy is not finite is returned as an error.
    pub fn compute(
        &mut self,
        gel: &mut Gel,
        bodies: &[Body],
        out: &mut CylinderForces,
        mode: Mode,
    ) -> Result<(), NonFinite> {
        gel.force.iter_mut().for_each(|f| *f = Vector::ZERO);
        let mut broken = None;
        for term in &mut self.gel_terms {
            let e = term.accumulate(&gel.pos, &mut gel.force);
            if !e.is_finite() && broken.is_none() {
                broken = Some(NonFinite { term: term.name(), energy: e });
            }
            self.energies.set(term.name(), e);
        }
        let n = bodies.len();
        for v in [&mut out.gel, &mut out.terms, &mut out.total] {
            v.clear();
            v.resize(n, Vector::ZERO);
        }
        let coupling = self.coupling.accumulate(&gel.pos, &mut gel.force, bodies, &mut out.gel, gel.period);
        self.energies.set("coupling", coupling);
        if broken.is_none() && !coupling.is_finite() {
            broken = Some(NonFinite { term: "gel-cylinder coupling", energy: coupling });
        }
        for term in &mut self.cylinder_terms {
            let e = term.accumulate(bodies, &mut out.terms);
            self.energies.set(term.name(), e);
        }
        for (i, body) in bodies.iter().enumerate() {
            out.total[i] = match mode {
                Mode::Dynamics => out.gel[i] + out.terms[i],
                Mode::Minimisation => out.gel[i] + out.terms[i] - Vector::new(0.0, body.weight),
            };
        }
        if mode == Mode::Minimisation {
            self.energies.set("weight", bodies.iter().map(|b| b.weight * b.pos.y).sum());
        }
        broken.map_or(Ok(()), Err)
    }

    /// The energies of the last `compute`.
    pub fn energies(&self) -> &Energies {
        &self.energies
    }

    /// The beads within each cylinder's cutoff at the last `compute`, with their forces on it,
    /// grouped by cylinder in cylinder order.
    pub fn contacts(&self) -> &[Contact] {
        &self.coupling.contacts
    }

    /// The sum of every term's bound on omega_max^2 (`integrate::stability`), with the
    /// cylinders loaded on the gel.
    pub fn max_mode_rate(&self, gel: &Gel, bodies: &[Body]) -> f64 {
        let gel_part: f64 = self.gel_terms.iter().map(|t| t.max_mode_rate(gel)).sum();
        let cylinder_part: f64 = self.cylinder_terms.iter().map(|t| t.max_mode_rate(bodies)).sum();
        gel_part + Coupling::max_mode_rate(bodies, gel.mass) + cylinder_part
    }
}
