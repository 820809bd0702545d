//! `SimulationBuilder`: a simulation made from its parameters in explicit steps, each of which
//! can be called (and inspected) on its own: build the lattice, check the time step, relax the
//! gel, place the cylinders. A step called before the one it needs runs that one first.

use rapier2d_f64::math::Vector;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::params::{GelParams, SimulationParams};
use super::simulation::Simulation;
use super::state::{Clock, Relaxation, State};
use super::stepper::{Stepper, StepperParts};
use crate::compute::OutcomeTracker;
use crate::dynamics::friction::FrictionMemory;
use crate::dynamics::{BodiesOf, Cylinder, Dimension, RigidPipeline, RigidSetup, RigidWorld};
use crate::force::bond::lattice_bond_rate;
use crate::force::bond::rest_length;
use crate::force::field::FieldVector;
use crate::force::stability::time_step_bound;
use crate::force::{Body, BondPath, CylinderForces, ForceField, Mode};
use crate::gel::lattice::{self, Lattice};
use crate::gel::Gel;
use crate::kernel::{auto_threads, KernelOptions, SimdPath};

/// Why a simulation cannot be built from its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The bond has no stable rest length: the -(L/r)^6 term collapses it.
    #[error(
        "K = {stiffness} is too soft for L = {bond_length}: the -(L/r)^6 term then has no stable rest \
         length and bonds collapse (K L^2 must exceed about 120)"
    )]
    NoRestLength {
        /// K.
        stiffness: f64,
        /// L.
        bond_length: f64,
    },
    /// dt is above the stability bound of the stiffest terms.
    #[error(
        "dt = {dt} is above the leap-frog stability bound {} of this gel and its bodies \
         (2 / omega_max, omega_max^2 = {}, the sum of every force term's bound; K = {}, \
         bead mass {}): use dt <= {}",
        crate::util::decimals(*.bound, 5),
        crate::util::decimals(*.rate, 1),
        crate::util::number(*.stiffness),
        crate::util::number(*.bead_mass),
        crate::util::decimals(0.9 * .bound, 4)
    )]
    TimeStep {
        /// The time step asked for.
        dt: f64,
        /// The bound, 2 / omega_max.
        bound: f64,
        /// omega_max^2, the sum of every force term's bound.
        rate: f64,
        /// K.
        stiffness: f64,
        /// Mass of a bead.
        bead_mass: f64,
    },
    /// The structured kernel does not cover this lattice.
    #[error("{0}")]
    Lattice(String),
    /// A 3D slab or body the engine cannot build (what, and why).
    #[error("{0}")]
    Slab(String),
    /// The stability bound is not a finite positive number.
    #[error(
        "the stability bound is not finite: 2 / omega_max = {bound:e} (omega_max^2 = {rate:e}); the \
         parameters are not physical"
    )]
    NoBound {
        /// The bound, 2 / omega_max.
        bound: f64,
        /// omega_max^2.
        rate: f64,
    },
    /// The caller's cancel flag was raised (`SimulationBuilder::cancel_on`: Ctrl-C in Python).
    #[error("the build was cancelled (the cancel flag was raised: Ctrl-C)")]
    Cancelled,
}

impl Simulation {
    /// Builds the simulation in the builder's four steps.
    pub fn new(params: SimulationParams) -> Result<Simulation, BuildError> {
        SimulationBuilder::new(params).build()
    }
}

/// A simulation under construction.
pub struct SimulationBuilder {
    params: SimulationParams,
    /// The kernel's threads (None: `kernel::auto_threads` of the gel's size).
    threads: Option<usize>,
    gel: Option<Gel>,
    field: Option<ForceField>,
    /// The bonds' path (None: the structured kernel where it covers the lattice).
    bond_path: Option<BondPath>,
    /// The structured kernel's SIMD path (None: `CHEERIOS_SIMD`, else the CPU's best).
    simd: Option<SimdPath>,
    /// The built lattice, until the time-step check has bounded its bond network (then
    /// dropped: the structured kernel holds the topology implicitly).
    lattice: Option<Lattice>,
    dt_bound: Option<f64>,
    relaxation: Option<Relaxation>,
    /// Raised from outside to stop the build between two of its parts (`cancel_on`).
    cancel: Option<Arc<AtomicBool>>,
}

/// Relaxation steps between two looks at the cancel flag (a 7M-bead gel takes ~0.1 s a step).
const CANCEL_EVERY: u64 = 16;

impl SimulationBuilder {
    /// Starts from the parameters; nothing is built yet.
    pub fn new(params: SimulationParams) -> Self {
        Self {
            params,
            threads: None,
            bond_path: None,
            simd: None,
            gel: None,
            field: None,
            lattice: None,
            dt_bound: None,
            relaxation: None,
            cancel: None,
        }
    }

    /// Stops the build with `BuildError::Cancelled` when `flag` is raised: it is looked at
    /// between the build's parts (the lattice, the beads, the force field, the time-step
    /// bound, the cylinders) and every few steps of the gel's relaxation. The library knows no
    /// signals; a front raises the flag (Python on Ctrl-C).
    pub fn cancel_on(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    fn check_cancel(cancel: &Option<Arc<AtomicBool>>) -> Result<(), BuildError> {
        match cancel {
            Some(f) if f.load(Ordering::Relaxed) => Err(BuildError::Cancelled),
            _ => Ok(()),
        }
    }

    /// The gel kernel's threads (default: `kernel::auto_threads`: one on a small gel, else
    /// whichever of one and every core the run's own steps time faster). Results do not depend on it; a sweep that
    /// runs one simulation per core gives each one thread.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads.max(1));
        if let Some(f) = self.field.as_mut() {
            f.set_threads(threads.max(1));
        }
        self
    }

    /// Forces the bonds onto one path (`BondPath::Generic` is the benchmark's baseline); by
    /// default the structured kernel, or the bond list on a lattice it does not cover. Call
    /// before the lattice is built.
    pub fn bond_path(mut self, path: BondPath) -> Self {
        self.bond_path = Some(path);
        self
    }

    /// Forces the structured kernel's instruction set (every path gives the same bits; an
    /// error at `build_lattice` if the CPU lacks it). Call before the lattice is built.
    pub fn simd(mut self, path: SimdPath) -> Self {
        self.simd = Some(path);
        self
    }

    fn kernel_options(&self, beads: usize) -> KernelOptions {
        match self.threads {
            Some(threads) => KernelOptions { threads, simd: self.simd, ..Default::default() },
            None => auto_threads(beads, self.simd),
        }
    }

    /// Step 1: the lattice (at the stress-free spacing r0, or at L when pre-stressed), its
    /// beads and the force field.
    pub fn build_lattice(mut self) -> Result<Self, BuildError> {
        if self.gel.is_some() {
            return Ok(self);
        }
        let g = &self.params.gel;
        let l = g.bond_length;
        let r0 = rest_length(g.stiffness, l, l)
            .ok_or(BuildError::NoRestLength { stiffness: g.stiffness, bond_length: l })?;
        let spacing = if g.prestressed { l } else { r0 };
        Self::check_cancel(&self.cancel)?;
        let built = lattice::build(g.lattice, spacing, g.width, g.depth, g.walls);
        Self::check_cancel(&self.cancel)?;
        let gel = Gel::from_lattice(&built, g.bead_mass, g.damping);
        Self::check_cancel(&self.cancel)?;
        let field = ForceField::new(
            &g.field(&self.params.contact),
            &built,
            &gel,
            self.params.dt,
            self.kernel_options(gel.len()),
            self.bond_path,
        )
        .map_err(|e| BuildError::Lattice(e.to_string()))?;
        self.field = Some(field);
        self.gel = Some(gel);
        self.lattice = Some(built);
        Ok(self)
    }

    /// Step 2: dt against the leap-frog's bound, 2 / omega_max with omega_max^2 the sum of
    /// every term's bound (the cylinders counted as loaded on the gel).
    pub fn check_time_step(mut self) -> Result<Self, BuildError> {
        self = self.build_lattice()?;
        if self.dt_bound.is_some() {
            return Ok(self);
        }
        Self::check_cancel(&self.cancel)?;
        let gel = self.gel.as_ref().expect("built");
        let bodies: Vec<Body> =
            self.params.cylinders.iter().map(|c| Cylinder::from(c).body(Vector::new(c.x, 0.0))).collect();
        let built = self.lattice.take().expect("built");
        let bond_rate = lattice_bond_rate(gel, built, self.params.gel.stiffness, self.params.gel.bond_length);
        let rate = self.field.as_ref().expect("built").max_mode_rate(gel, bond_rate, &bodies);
        self.dt_bound = Some(bounded_dt(rate, self.params.dt, &self.params.gel)?);
        Ok(self)
    }

    /// Step 3: relaxes the gel alone (no cylinders) with its damped dynamics until the largest
    /// force on a mobile bead is below the tolerance; the result becomes the unloaded
    /// reference. A stress-free lattice is already there and takes no step.
    pub fn relax_gel(mut self) -> Result<Self, BuildError> {
        self = self.check_time_step()?;
        if self.relaxation.is_some() {
            return Ok(self);
        }
        let (tolerance, max_steps) = (self.params.gel.relax_tolerance, self.params.gel.relax_max_steps);
        let gel = self.gel.as_mut().expect("built");
        let field = self.field.as_mut().expect("built");
        self.relaxation = Some(relax_alone(field, gel, (tolerance, max_steps), &self.cancel)?);
        Ok(self)
    }

    /// Step 4: the cylinders in Rapier, at rest, each centre its height above the relaxed
    /// surface; the simulation is ready to step.
    pub fn place_cylinders(self) -> Result<Simulation, BuildError> {
        let mut b = self.relax_gel()?;
        Self::check_cancel(&b.cancel)?;
        let p = b.params;
        let gel = b.gel.take().expect("built");
        b.lattice = None;
        let top = gel.surface_top();
        let hold = p.release_time > 0.0;
        let setup = RigidSetup {
            cylinders: &p.cylinders,
            contact: &p.contact,
            surface_y: top,
            dt: p.dt,
            hold_x: hold,
            period: gel.period,
        };
        let rigid = RigidPipeline::new(&setup);
        let bodies = rigid.bodies(&setup);
        let stepper = Stepper::new(StepperParts {
            field: b.field.take().expect("built"),
            friction: p.cylinders.iter().map(|c| c.friction.build()).collect(),
            dt: p.dt,
            dt_bound: b.dt_bound.expect("checked"),
            release_time: p.release_time,
            cluster_gap: p.cluster_gap,
            gel_span: gel.spans(),
            rigid,
        });
        Ok(Simulation::assemble(stepper, bodies, gel, b.relaxation.expect("relaxed"), (hold, p.rest_speed)))
    }

    /// Takes the gel-only relaxation as already done (`relaxation` its record): resuming from
    /// a checkpoint, whose beads (and unloaded reference) replace the lattice's afterwards,
    /// skips step 3 instead of repeating it.
    pub fn relaxed_before(mut self, relaxation: Relaxation) -> Self {
        self.relaxation = Some(relaxation);
        self
    }

    /// All four steps.
    pub fn build(self) -> Result<Simulation, BuildError> {
        self.place_cylinders()
    }

    /// The gel, once step 1 has run.
    pub fn gel(&self) -> Option<&Gel> {
        self.gel.as_ref()
    }

    /// The stability bound dt was checked against, once step 2 has run.
    pub fn dt_bound(&self) -> Option<f64> {
        self.dt_bound
    }

    /// The parameters being built.
    pub fn params(&self) -> &SimulationParams {
        &self.params
    }
}

/// Step 2's verdict in either dimension: the leap-frog's bound 2 / omega_max for omega_max^2 =
/// `rate` (every term's bound summed), if it is finite and `dt` is within it.
pub(super) fn bounded_dt(rate: f64, dt: f64, gel: &GelParams) -> Result<f64, BuildError> {
    let bound = time_step_bound(rate);
    if !(bound.is_finite() && bound > 0.0) {
        return Err(BuildError::NoBound { bound, rate });
    }
    if dt > bound {
        return Err(BuildError::TimeStep {
            dt,
            bound,
            rate,
            stiffness: gel.stiffness,
            bead_mass: gel.bead_mass,
        });
    }
    Ok(bound)
}

/// Step 3 of either dimension: relaxes the gel alone (no bodies) with its damped dynamics until
/// the largest force on a mobile bead is below `tolerance` or `max_steps` have run; the result
/// becomes the unloaded reference. A stress-free lattice is already there and takes no step.
pub(super) fn relax_alone<V: FieldVector>(
    field: &mut ForceField<V>,
    gel: &mut Gel,
    (tolerance, max_steps): (f64, u64),
    cancel: &Option<Arc<AtomicBool>>,
) -> Result<Relaxation, BuildError> {
    let mut none = CylinderForces::default();
    let mut steps = 0;
    loop {
        if steps % CANCEL_EVERY == 0 {
            SimulationBuilder::check_cancel(cancel)?;
        }
        // Every bead's force now (a non-finite one shows in the residual, which ends the loop).
        let _ = field.compute(gel, &[], &mut none, Mode::Minimisation);
        let residual = field
            .bead_forces()
            .iter()
            .enumerate()
            .map(|(i, f)| (*f * V::mobility(&gel.store, i)).length_squared().sqrt())
            .fold(0.0, f64::max);
        if residual < tolerance || steps >= max_steps || !residual.is_finite() {
            gel.store.zero_velocities();
            gel.store.set_reference_to_positions();
            return Ok(Relaxation { steps, residual_force: residual, converged: residual < tolerance });
        }
        let _ = field.compute(gel, &[], &mut none, Mode::Dynamics);
        field.advance_gel(gel, false);
        steps += 1;
    }
}

impl<D: Dimension> Simulation<D> {
    /// Step 4's last part, in either dimension: the state at step 0 around the built gel and
    /// bodies (`hold`: the bodies' horizontal motion held until the stepper's release time),
    /// and the stepper's records of it.
    pub(super) fn assemble(
        stepper: Stepper<D>,
        bodies: BodiesOf<D>,
        gel: Gel,
        relaxation: Relaxation,
        (hold, rest_speed): (bool, f64),
    ) -> Simulation<D> {
        let n = stepper.records.len();
        let state = State {
            clock: Clock { step: 0, dt: stepper.dt, run_origin: None },
            released: !hold,
            outcome: OutcomeTracker::new(rest_speed),
            friction: vec![FrictionMemory::default(); n],
            gel_speed: f64::INFINITY,
            relaxation,
            bodies,
            gel,
        };
        let mut sim = Simulation { state, stepper };
        for (i, r) in sim.stepper.records.iter_mut().enumerate() {
            r.state = D::World::read_state(&sim.state.bodies, i);
        }
        sim
    }
}
