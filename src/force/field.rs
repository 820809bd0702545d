//! Every force term of a simulation, built from its parameters in one place (`ForceField::new`)
//! and evaluated by the step and by the minimiser alike: the bonds (the structured lattice
//! kernel, `crate::kernel`), other gel terms among the beads (cohesion), gravity on the beads,
//! the gel-cylinder coupling between beads and cylinders, and the cylinder-side terms.
//!
//! The two uses differ only where they must (`Mode`, after LAMMPS's `min_post_force`):
//! - in the dynamics, `compute` adds every term but the bonds into the beads' force
//!   accumulator, and `advance_gel` sweeps the bonds and the leap-frog in one pass (the
//!   bonds' forces of step n are computed from x(n) in that sweep, before anything moves).
//!   Rapier applies each cylinder's weight through its gravity, so the field leaves it out;
//! - in minimisation, `compute` also evaluates the bonds into `bead_forces` (every bead's
//!   total force) and adds each weight as a dead load with its energy W y.
//!
//! Friction is not a force term: it acts on velocities, and the step applies it after the
//! field (docs/architecture.md).

use rapier2d_f64::math::Vector;
use rapier3d_f64::math::Vector as Vector3;
use serde::Serialize;

use super::bond::BondTerm;
use super::coupling::{Contact, Coupling};
use super::soft_contact::SoftContact;
use super::terms::{GelTerms, TermBuild};
use super::{Body, CylinderForce, GelForce};
use crate::gel::fcc::FccSlab;
use crate::gel::lattice::Lattice;
use crate::gel::store::BeadStore;
use crate::gel::{BeadView, Gel};
use crate::geometry::SpaceVector;
use crate::integrate::{leapfrog_step, ArrayBeads};
use crate::kernel::{
    BondParams, KernelError, KernelOptions, LatticeKernel, Leapfrog, SimdPath, StepReport, ThreadTrial,
};

/// What the force field is built from: the bond law, the beads' mass and damping, the optional
/// gel terms, and the soft cylinder-cylinder pair if cylinders touch by it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldParams {
    /// Spring constant K of every bond.
    pub stiffness: f64,
    /// L of the bond energy: spring rest length and the r^-6 scale.
    pub bond_length: f64,
    /// Mass of a bead.
    pub bead_mass: f64,
    /// Viscous damping b of every bead.
    pub damping: f64,
    /// The optional gel terms (cohesion, gravity: `force::terms`).
    pub terms: GelTerms,
    /// Cutoff factor (of the summed radii) of the soft (2R/r)^12 cylinder pair, if it is on.
    pub soft_contact_cutoff: Option<f64>,
}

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
    /// The names of the terms among beads (`gel`), as they were set.
    #[serde(skip)]
    gel_terms: Vec<&'static str>,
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

    /// The sum of the gel terms' energies (bonds, cohesion, gravity: every term among beads).
    pub fn gel(&self) -> f64 {
        self.entries.iter().filter(|(n, _)| self.gel_terms.contains(n)).map(|e| e.1).sum()
    }

    /// Sets the energy of a term among beads.
    fn set_gel(&mut self, name: &'static str, energy: f64) {
        if !self.gel_terms.contains(&name) {
            self.gel_terms.push(name);
        }
        self.set(name, energy);
    }

    fn set(&mut self, name: &'static str, energy: f64) {
        match self.entries.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 = energy,
            None => self.entries.push((name, energy)),
        }
    }
}

/// The forces the field puts on each body (`V` the dimension's vector; 2D by default).
#[derive(Debug, Clone, Default)]
pub struct CylinderForces<V: SpaceVector = Vector> {
    /// The gel's push on each body (the coupling).
    pub gel: Vec<V>,
    /// The body-side terms (soft contact, ...).
    pub terms: Vec<V>,
    /// Everything the field applies: `gel + terms`, and in `Mode::Minimisation` minus the
    /// weight as well.
    pub total: Vec<V>,
    /// The torque of all of it about each body's centre (a rod's; zero for cylinders and
    /// spheres, whose forces all act through the centre).
    pub torque: Vec<V::Angular>,
}

/// A term whose energy came out non-finite: its name and the energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFinite {
    /// The term.
    pub term: &'static str,
    /// Its energy.
    pub energy: f64,
}

/// How the bonds and the leap-frog are computed. Both give the same physics; their bits differ
/// at rounding (each bead sums its bonds in another order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BondPath {
    /// The structured row sweep with the fused leap-frog (`crate::kernel`): the default.
    Structured,
    /// The bond list (`BondTerm`) and `integrate::leapfrog_step` on an id-ordered copy of the
    /// beads: the path for a lattice the sweep does not cover, and the benchmark's baseline.
    Generic,
}

/// The bonds on one of the two paths (one per simulation, so the size difference is moot).
#[allow(clippy::large_enum_variant)]
enum Bonds {
    Structured(LatticeKernel),
    Generic(Box<GenericBonds>),
}

impl Bonds {
    /// The lattice's bonds on `path`; with no path asked, the structured kernel where it
    /// covers the lattice, else the bond list.
    fn new(
        gel: &FieldParams,
        lattice: &Lattice,
        options: KernelOptions,
        path: Option<BondPath>,
    ) -> Result<Bonds, KernelError> {
        let params =
            BondParams { stiffness: gel.stiffness, bond_length: gel.bond_length, lj_length: gel.bond_length };
        let structured = match path {
            Some(BondPath::Generic) => None,
            Some(BondPath::Structured) => Some(LatticeKernel::new(lattice, params, options)?),
            // A lattice the sweep does not cover runs on the bond list; a SIMD path the CPU
            // lacks is still an error.
            None => match LatticeKernel::new(lattice, params, options) {
                Ok(kernel) => Some(kernel),
                Err(KernelError::Unsupported(_)) => None,
                Err(e) => return Err(e),
            },
        };
        Ok(match structured {
            Some(kernel) => Bonds::Structured(kernel),
            None => {
                let rest = lattice.bond_scale.iter().map(|s| s * gel.bond_length).collect();
                let term = BondTerm::new(
                    lattice.bonds.clone(),
                    rest,
                    gel.stiffness,
                    gel.bond_length,
                    lattice.info.period,
                    lattice.pos.len(),
                );
                let beads = ArrayBeads::from_lattice(lattice, gel.bead_mass, gel.damping);
                Bonds::Generic(Box::new(GenericBonds { term, beads }))
            }
        })
    }
}

/// The generic path's state: the bond list and the beads mirrored in id order.
struct GenericBonds {
    term: BondTerm,
    beads: ArrayBeads,
}

impl GenericBonds {
    /// Bond forces (plus the accumulator's, plus `body`) into `beads.force`; the bond energy.
    fn forces(&mut self, store: &mut BeadStore, body: Vector) -> f64 {
        store.export_to(&mut self.beads);
        let b = &mut self.beads;
        let energy = self.term.accumulate(&b.pos, &mut b.force);
        b.force.iter_mut().for_each(|f| *f += body);
        energy
    }
}

/// What the force field needs of a dimension beyond `SpaceVector`: how its beads are read and
/// pushed in the store, and the two places where the bonds' path is the dimension's (the 2D
/// gel has the generic bond list besides the structured kernel; the 3D slab has the kernel).
/// Implemented by Rapier's 2D and 3D vectors, below.
pub trait FieldVector: SpaceVector {
    /// The gel's periods in this dimension's box.
    fn periods(gel: &Gel) -> Self::Periods;
    /// The store's beads as this dimension reads them.
    fn beads(store: &BeadStore) -> &dyn BeadView<Self>;
    /// Adds `f` to bead `id`'s force accumulator.
    fn add_bead_force(store: &mut BeadStore, id: usize, f: Self);
    /// Bead `id`'s mobility per component (1 free, 0 held).
    fn mobility(store: &BeadStore, id: usize) -> Self;
    /// `Coupling::accumulate` on the store (statically dispatched: it is the coupling's loop).
    fn couple(
        coupling: &mut Coupling<Self>,
        store: &BeadStore,
        bodies: &[Body<Self>],
        out: &mut [Self],
        periods: Self::Periods,
    ) -> f64;
    /// The bonds and the leap-frog in one sweep (`ForceField::advance_gel`).
    fn bonds_step(field: &mut ForceField<Self>, gel: &mut Gel, energy: bool) -> StepReport;
    /// The bonds' forces at the current positions into `field.bead_forces` (every bead's
    /// total, the accumulator and the uniform force added); their energy.
    fn bonds_evaluate(field: &mut ForceField<Self>, gel: &mut Gel) -> f64;
}

/// The force terms of one simulation (`V` the dimension's vector; 2D by default).
pub struct ForceField<V: FieldVector = Vector> {
    /// The bonds, swept with the leap-frog (or, in 2D, the generic path).
    bonds: Bonds,
    leapfrog: Leapfrog,
    /// Uniform force on every bead (gel gravity; zero without it): the sum of `uniform`.
    body: V,
    /// The terms that are uniform forces, with their energies' names and their force per bead.
    uniform: Vec<(&'static str, V)>,
    /// Gel terms other than the bonds (cohesion), 2D only: generic, on the positions gathered
    /// into `scratch_pos`, their forces summed in `scratch_force` and added to the accumulator.
    gel_terms: Vec<Box<dyn GelForce>>,
    scratch_pos: Vec<Vector>,
    scratch_force: Vec<Vector>,
    coupling: Coupling<V>,
    cylinder_terms: Vec<Box<dyn CylinderForce<V>>>,
    /// Every bead's total force, after a `compute` in `Mode::Minimisation`.
    bead_forces: Vec<V>,
    energies: Energies,
}

impl ForceField<Vector> {
    /// Every term the parameters ask for: the lattice's bonds (the structured kernel with
    /// `options`, or the generic path: `path`), cohesion and gel gravity if they are on, the coupling, and soft
    /// contact with `contact = "soft"`.
    pub fn new(
        gel: &FieldParams,
        lattice: &Lattice,
        beads: &Gel,
        dt: f64,
        options: KernelOptions,
        path: Option<BondPath>,
    ) -> Result<ForceField, KernelError> {
        let bonds = Bonds::new(gel, lattice, options, path)?;
        let at = TermBuild { lattice, bond_length: gel.bond_length, bead_mass: gel.bead_mass };
        Ok(ForceField::assemble(gel, bonds, gel.terms.build(&at), beads, dt))
    }
}

impl ForceField<Vector3> {
    /// Every term of a 3D slab: its bonds on the structured FCC kernel, gel gravity if it is
    /// on, the coupling, and soft contact with `contact = "soft"`. Cohesion (a term among the
    /// beads) has no 3D version yet and is refused.
    pub fn new_fcc(
        gel: &FieldParams,
        slab: &FccSlab,
        beads: &Gel,
        dt: f64,
        options: KernelOptions,
    ) -> Result<ForceField<Vector3>, KernelError> {
        let params =
            BondParams { stiffness: gel.stiffness, bond_length: gel.bond_length, lj_length: gel.bond_length };
        let kernel = LatticeKernel::fcc(slab, params, options)?;
        if gel.terms.any_among_beads() {
            return Err(KernelError::Unsupported(
                "gel terms among beads (cohesion) are 2D only so far".into(),
            ));
        }
        Ok(ForceField::assemble(gel, Bonds::Structured(kernel), Vec::new(), beads, dt))
    }
}

impl<V: FieldVector> ForceField<V> {
    /// The field around its bonds: the uniform forces, the gel terms, the coupling and the
    /// body-side terms the parameters ask for.
    fn assemble(
        gel: &FieldParams,
        bonds: Bonds,
        gel_terms: Vec<Box<dyn GelForce>>,
        beads: &Gel,
        dt: f64,
    ) -> ForceField<V> {
        let uniform: Vec<(&'static str, V)> = gel
            .terms
            .uniform_forces(gel.bead_mass)
            .into_iter()
            .map(|(name, f)| (name, V::from_xyz([f.x, f.y, 0.0])))
            .collect();
        // The sum of the uniform forces, starting from the first (so a lone zero gravity gives
        // the bits it always gave).
        let body = uniform.iter().map(|&(_, f)| f).reduce(|a, b| a + b).unwrap_or(V::ZERO);
        let mut cylinder_terms: Vec<Box<dyn CylinderForce<V>>> = Vec::new();
        if let Some(cutoff_factor) = gel.soft_contact_cutoff {
            cylinder_terms.push(Box::new(SoftContact::<V> { cutoff_factor, period: V::periods(beads) }));
        }
        ForceField {
            bonds,
            leapfrog: Leapfrog::new(gel.bead_mass, gel.damping, dt),
            body,
            uniform,
            gel_terms,
            scratch_pos: Vec::new(),
            scratch_force: Vec::new(),
            coupling: Coupling::default(),
            cylinder_terms,
            bead_forces: Vec::new(),
            energies: Energies::default(),
        }
    }

    /// Every force at the current positions but the bonds' (in `Mode::Dynamics`; they come in
    /// `advance_gel`): the other gel terms and the coupling into the beads' accumulator, the
    /// coupling and the cylinder-side terms into `out`. In `Mode::Minimisation` the bonds are
    /// evaluated too and every bead's total force is left in `bead_forces`. The first term
    /// whose energy is not finite is returned as an error.
    pub fn compute(
        &mut self,
        gel: &mut Gel,
        bodies: &[Body<V>],
        out: &mut CylinderForces<V>,
        mode: Mode,
    ) -> Result<(), NonFinite> {
        let mut broken = self.gel_term_forces(gel);
        let coupling = self.cylinder_forces(gel, bodies, out, mode);
        if broken.is_none() && !coupling.is_finite() {
            broken = Some(NonFinite { term: "gel-cylinder coupling", energy: coupling });
        }
        if mode == Mode::Minimisation {
            let bonds = self.minimisation_terms(gel, bodies);
            if broken.is_none() && !bonds.is_finite() {
                broken = Some(NonFinite { term: "bond", energy: bonds });
            }
        }
        broken.map_or(Ok(()), Err)
    }

    /// The gel terms other than the bonds (cohesion) into the beads' accumulator; the first
    /// whose energy is not finite.
    #[inline]
    fn gel_term_forces(&mut self, gel: &mut Gel) -> Option<NonFinite> {
        let mut broken = None;
        if !self.gel_terms.is_empty() {
            self.scratch_pos.clear();
            self.scratch_pos.extend(gel.positions());
            self.scratch_force.clear();
            self.scratch_force.resize(self.scratch_pos.len(), Vector::ZERO);
            for term in &mut self.gel_terms {
                let e = term.accumulate(&self.scratch_pos, &mut self.scratch_force);
                if !e.is_finite() && broken.is_none() {
                    broken = Some(NonFinite { term: term.name(), energy: e });
                }
                self.energies.set_gel(term.name(), e);
            }
            gel.store.add_forces(&self.scratch_force);
        }
        broken
    }

    /// The coupling (on the beads' accumulator and into `out.gel`), the cylinder-side terms
    /// (into `out.terms`) and their sum for `mode` (into `out.total`); the coupling energy.
    #[inline]
    fn cylinder_forces(
        &mut self,
        gel: &mut Gel,
        bodies: &[Body<V>],
        out: &mut CylinderForces<V>,
        mode: Mode,
    ) -> f64 {
        let n = bodies.len();
        for v in [&mut out.gel, &mut out.terms, &mut out.total] {
            v.clear();
            v.resize(n, V::ZERO);
        }
        let periods = V::periods(gel);
        let coupling = V::couple(&mut self.coupling, &gel.store, bodies, &mut out.gel, periods);
        for c in &self.coupling.contacts {
            V::add_bead_force(&mut gel.store, c.bead as usize, -c.force_on_cylinder);
        }
        out.torque.clear();
        out.torque.extend_from_slice(&self.coupling.torques);
        self.energies.set("coupling", coupling);
        for term in &mut self.cylinder_terms {
            let e = term.accumulate(bodies, &mut out.terms, &mut out.torque);
            self.energies.set(term.name(), e);
        }
        for (i, body) in bodies.iter().enumerate() {
            out.total[i] = match mode {
                Mode::Dynamics => out.gel[i] + out.terms[i],
                Mode::Minimisation => out.gel[i] + out.terms[i] - V::from_xyz([0.0, body.weight, 0.0]),
            };
        }
        coupling
    }

    /// Minimisation only: the bonds into `bead_forces` (every bead's total force), the
    /// energies of the uniform forces and of the weights as dead loads; the bond energy.
    fn minimisation_terms(&mut self, gel: &mut Gel, bodies: &[Body<V>]) -> f64 {
        self.bead_forces.resize(gel.len(), V::ZERO);
        let bonds = V::bonds_evaluate(self, gel);
        self.energies.set_gel("bond", bonds);
        let beads = V::beads(&gel.store);
        for &(name, f) in &self.uniform {
            if f != V::ZERO {
                let work: f64 = (0..gel.len()).map(|i| f.dot(beads.bead_position(i))).sum();
                self.energies.set_gel(name, -work);
            }
        }
        self.energies.set("weight", bodies.iter().map(|b| b.weight * b.pos.y()).sum());
        bonds
    }

    /// The bonds and the leap-frog, in one sweep: the bonds' forces at x(n), plus the forces
    /// `compute` (and friction) added, plus gravity, move the beads to x(n+1). `energy` asks
    /// for the bond energy at x(n) (it goes into `energies`).
    pub fn advance_gel(&mut self, gel: &mut Gel, energy: bool) -> StepReport {
        let report = V::bonds_step(self, gel, energy);
        self.coupling.note_displacement(report.max_displacement);
        if let Some(e) = report.energy {
            self.energies.set_gel("bond", e);
        }
        report
    }

    /// Every bead's total force at the last `compute` in `Mode::Minimisation`, in id order.
    pub fn bead_forces(&self) -> &[V] {
        &self.bead_forces
    }

    /// The beads were moved by hand (the minimiser, set-up): spatial queries start afresh.
    pub fn beads_moved(&mut self) {
        self.coupling.invalidate();
    }

    /// Runs the kernel on `threads` threads from now on (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) {
        if let Bonds::Structured(kernel) = &mut self.bonds {
            kernel.set_threads(threads);
        }
    }

    /// The structured kernel's threads now (1 on the generic path, whose rayon pool is the
    /// caller's).
    pub fn threads(&self) -> usize {
        match &self.bonds {
            Bonds::Structured(kernel) => kernel.threads(),
            Bonds::Generic(_) => 1,
        }
    }

    /// The kernel's last thread trial, when the engine chooses its threads.
    pub fn thread_trial(&self) -> Option<ThreadTrial> {
        match &self.bonds {
            Bonds::Structured(kernel) => kernel.thread_trial(),
            Bonds::Generic(_) => None,
        }
    }

    /// The structured kernel's SIMD path and its bond evaluations per step in lanes (None on
    /// the generic path): what the divider bound of `cheerios bench` is computed from.
    pub fn kernel_divider_load(&self) -> Option<(SimdPath, usize)> {
        match &self.bonds {
            Bonds::Structured(kernel) => Some((kernel.simd(), kernel.bond_lanes_per_step())),
            Bonds::Generic(_) => None,
        }
    }

    /// The path's name, with the structured kernel's SIMD path (`structured avx2`).
    pub fn bond_path_name(&self) -> String {
        match &self.bonds {
            Bonds::Structured(kernel) => format!("structured {}", kernel.simd().name()),
            Bonds::Generic(_) => "generic".into(),
        }
    }

    /// The energies of the last evaluation of each term (the bonds' at the last step that
    /// asked for it, or the last minimisation).
    pub fn energies(&self) -> &Energies {
        &self.energies
    }

    /// The beads within each cylinder's cutoff at the last `compute`, with their forces on it,
    /// grouped by cylinder in cylinder order.
    pub fn contacts(&self) -> &[Contact<V>] {
        &self.coupling.contacts
    }

    /// The sum of every term's bound on omega_max^2 (`force::stability`), with the
    /// cylinders loaded on the gel; `bond_part` is the lattice's bond network's share (the
    /// structured kernel holds no bond list to estimate it from).
    pub fn max_mode_rate(&self, gel: &Gel, bond_part: f64, bodies: &[Body<V>]) -> f64 {
        let gel_part: f64 = self.gel_terms.iter().map(|t| t.max_mode_rate(gel)).sum();
        let cylinder_part: f64 = self.cylinder_terms.iter().map(|t| t.max_mode_rate(bodies)).sum();
        bond_part + gel_part + Coupling::max_mode_rate(bodies, gel.mass) + cylinder_part
    }
}

impl FieldVector for Vector {
    fn periods(gel: &Gel) -> Option<f64> {
        gel.period
    }
    fn beads(store: &BeadStore) -> &dyn BeadView<Vector> {
        store
    }
    #[inline]
    fn add_bead_force(store: &mut BeadStore, id: usize, f: Vector) {
        store.add_force(id, f);
    }
    fn mobility(store: &BeadStore, id: usize) -> Vector {
        store.mobility(id)
    }
    #[inline]
    fn couple(
        coupling: &mut Coupling<Vector>,
        store: &BeadStore,
        bodies: &[Body<Vector>],
        out: &mut [Vector],
        periods: Option<f64>,
    ) -> f64 {
        coupling.accumulate(store, bodies, out, periods)
    }
    fn bonds_step(field: &mut ForceField<Vector>, gel: &mut Gel, energy: bool) -> StepReport {
        match &mut field.bonds {
            Bonds::Structured(kernel) => kernel.step(&mut gel.store, &field.leapfrog, field.body, energy),
            Bonds::Generic(g) => {
                let e = g.forces(&mut gel.store, field.body);
                let (max_displacement, bead) = leapfrog_step(&mut g.beads, field.leapfrog.dt);
                gel.store.import_from(&g.beads);
                StepReport { max_displacement, bead, energy: energy.then_some(e) }
            }
        }
    }
    fn bonds_evaluate(field: &mut ForceField<Vector>, gel: &mut Gel) -> f64 {
        match &mut field.bonds {
            Bonds::Structured(kernel) => kernel.evaluate(&mut gel.store, field.body, &mut field.bead_forces),
            Bonds::Generic(g) => {
                let e = g.forces(&mut gel.store, field.body);
                field.bead_forces.copy_from_slice(&g.beads.force);
                e
            }
        }
    }
}

/// The 3D slab's bonds are always the structured kernel's (`ForceField::new_fcc` builds no
/// other path).
impl FieldVector for Vector3 {
    fn periods(gel: &Gel) -> [Option<f64>; 2] {
        gel.periods_3d()
    }
    fn beads(store: &BeadStore) -> &dyn BeadView<Vector3> {
        store
    }
    #[inline]
    fn add_bead_force(store: &mut BeadStore, id: usize, f: Vector3) {
        store.add_force_3d(id, f.to_array());
    }
    fn mobility(store: &BeadStore, id: usize) -> Vector3 {
        Vector3::from_array(store.mobility_3d(id))
    }
    #[inline]
    fn couple(
        coupling: &mut Coupling<Vector3>,
        store: &BeadStore,
        bodies: &[Body<Vector3>],
        out: &mut [Vector3],
        periods: [Option<f64>; 2],
    ) -> f64 {
        coupling.accumulate(store, bodies, out, periods)
    }
    fn bonds_step(field: &mut ForceField<Vector3>, gel: &mut Gel, energy: bool) -> StepReport {
        let Bonds::Structured(kernel) = &mut field.bonds else {
            unreachable!("a 3D field has no generic path")
        };
        kernel.step_3d(&mut gel.store, &field.leapfrog, field.body.to_array(), energy)
    }
    fn bonds_evaluate(field: &mut ForceField<Vector3>, gel: &mut Gel) -> f64 {
        let Bonds::Structured(kernel) = &mut field.bonds else {
            unreachable!("a 3D field has no generic path")
        };
        let mut forces = vec![[0.0; 3]; gel.len()];
        let e = kernel.evaluate_3d(&mut gel.store, field.body.to_array(), &mut forces);
        field.bead_forces.iter_mut().zip(forces).for_each(|(f, g)| *f = Vector3::from_array(g));
        e
    }
}
