//! The one place a scenario becomes the engine's parameters, and the engine's build errors
//! become messages that name the scenario's fields.

use super::{Scenario, Walls};
use crate::dynamics::{ContactParams, CylinderParams, Dim3};
use crate::error::{InputError, Problem};
use crate::pipeline::params::{GelParams, RunPlan, SimulationParams};
use crate::pipeline::{BuildError, Simulation, SimulationBuilder, SlabSimulationParams};

impl Scenario {
    /// The engine's parameters, converted once from the typed scenario. It must be valid
    /// (`Scenario::load` validates it; after changing one in code, call `validate`).
    pub fn simulation_params(&self) -> Result<SimulationParams, InputError> {
        if self.is_3d() {
            return Err(self.invalid(
                "dimensions",
                "this is a 3D scenario: it builds with Scenario::slab_simulation; `cheerios check`, `run`, \
                 `resume` and `sweep` take it, the relaxation (`relax`) takes 2D scenarios so far"
                    .into(),
            ));
        }
        let c = &self.cylinders;
        let cylinders = self
            .cylinder_specs()
            .into_iter()
            .map(|s| {
                let friction = s.friction.friction();
                CylinderParams {
                    x: s.x,
                    height: s.height,
                    radius: s.radius,
                    weight: s.weight,
                    mass: s.mass,
                    sigma: s.sigma,
                    cutoff: s.cutoff,
                    friction,
                }
            })
            .collect();
        Ok(SimulationParams {
            gel: self.gel_params(),
            cylinders,
            contact: self.contact_params(),
            dt: self.run.dt,
            release_time: c.release_time,
            cluster_gap: self.cluster_gap(),
            rest_speed: self.run.rest_speed,
        })
    }

    /// Body-body contact, as `[cylinders]` and `[run]` set it (both dimensions).
    fn contact_params(&self) -> ContactParams {
        let c = &self.cylinders;
        ContactParams {
            model: c.contact,
            friction: c.contact_friction,
            soft_cutoff_factor: c.cutoff_factor,
            solver_iterations: self.run.solver_iterations,
        }
    }

    /// The gel's parameters (in 3D, `walls` is then the walls in x: `slab_params`).
    pub(super) fn gel_params(&self) -> GelParams {
        let g = &self.gel;
        GelParams {
            lattice: g.lattice,
            walls: g.walls,
            stiffness: g.stiffness,
            bond_length: g.bond_length,
            width: g.width,
            depth: g.depth,
            prestressed: g.prestressed,
            damping: g.damping,
            bead_mass: g.bead_mass,
            terms: g.terms.clone(),
            relax_tolerance: g.relax_tolerance,
            relax_max_steps: g.relax_max_steps,
        }
    }

    /// How long the scenario runs, when it stops, and when its output is written.
    pub fn run_plan(&self) -> RunPlan {
        RunPlan {
            duration: self.run.duration,
            stop_when: self.run.stop_when,
            output_interval: self.output.interval,
            frame_interval: self.frame_interval(),
        }
    }

    /// A builder at the scenario's parameters (for the steps one at a time: `check` stops after
    /// the time-step check).
    pub fn builder(&self) -> Result<SimulationBuilder, InputError> {
        Ok(SimulationBuilder::new(self.simulation_params()?))
    }

    /// The simulation of this scenario, every build step done; a build error names the field
    /// it comes from.
    pub fn simulation(&self) -> Result<Simulation, InputError> {
        self.simulation_on(None)
    }

    /// `simulation` on `threads` kernel threads (None: `kernel::auto_threads`; the bits do not depend on it).
    pub fn simulation_on(&self, threads: Option<usize>) -> Result<Simulation, InputError> {
        self.simulation_with(threads, None)
    }

    /// `simulation_on` that stops early with `BuildError::Cancelled` (as an `InputError` on
    /// the field `build`) when `cancel` is raised (`SimulationBuilder::cancel_on`).
    pub fn simulation_with(
        &self,
        threads: Option<usize>,
        cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    ) -> Result<Simulation, InputError> {
        let mut builder = self.builder()?;
        if let Some(t) = threads {
            builder = builder.threads(t);
        }
        if let Some(flag) = cancel {
            builder = builder.cancel_on(flag);
        }
        builder.build().map_err(|e| self.build_error(e))
    }

    /// The field a build error is about, with the engine's message.
    pub fn build_error(&self, e: BuildError) -> InputError {
        let field = match e {
            BuildError::NoRestLength { .. } => "gel.stiffness",
            BuildError::Lattice(_) => "gel.width",
            BuildError::Slab(_) => "bodies",
            BuildError::TimeStep { .. } | BuildError::NoBound { .. } => "run.dt",
            BuildError::Cancelled => "build",
        };
        InputError::Invalid {
            path: self.origin.clone(),
            problems: vec![Problem { field: field.into(), message: e.to_string() }],
        }
    }

    /// Whether the gel's walls are periodic.
    pub fn periodic(&self) -> bool {
        self.gel.walls == Walls::Periodic
    }
}

/// A 3D scenario's parameters and simulation (`dimensions = 3`).
impl Scenario {
    /// The engine's parameters of a 3D scenario (`Scenario::load` validated it).
    pub fn slab_params(&self) -> SlabSimulationParams {
        let base = self.gel_params();
        let (walls_x, walls_z) = self.slab_walls();
        let c = &self.cylinders;
        SlabSimulationParams {
            gel: crate::pipeline::GelParams { walls: walls_x, ..base },
            length: self.gel.length.unwrap_or(0.0),
            walls_z,
            bodies: self.body_specs().into_iter().map(|b| b.params).collect(),
            contact: self.contact_params(),
            dt: self.run.dt,
            release_time: c.release_time,
            cluster_gap: self.cluster_gap(),
            rest_speed: self.run.rest_speed,
        }
    }

    /// The 3D simulation of this scenario (`Simulation::new_3d`); a build error names the
    /// field it comes from.
    pub fn slab_simulation(&self) -> Result<Simulation<Dim3>, InputError> {
        if !self.is_3d() {
            return Err(self.invalid("dimensions", "a 2D scenario builds with Scenario::simulation".into()));
        }
        Simulation::new_3d(self.slab_params()).map_err(|e| self.build_error(e))
    }

    /// A one-problem `InputError` of this scenario.
    pub(super) fn invalid(&self, field: &str, message: String) -> InputError {
        InputError::Invalid {
            path: self.origin.clone(),
            problems: vec![Problem { field: field.into(), message }],
        }
    }
}
