//! A 3D simulation, spheres and rods on an FCC slab, built from `SlabSimulationParams` in the
//! steps of `SimulationBuilder` (docs/model.md, "Three dimensions"): the slab at the bond's
//! rest length with its beads and force field, dt against the FCC lattice's band edge and
//! every other term's bound, the gel-only relaxation (none for the stress-free slab: its
//! residual is measured and recorded), the bodies in Rapier. Its state and stepper are the
//! engine's own, `State<Dim3>` and `Stepper<Dim3>`.

use rapier3d_f64::math::Vector;

use super::builder::{bounded_dt, relax_alone, BuildError};
use super::params::SlabSimulationParams;
use super::simulation::Simulation;
use super::stepper::{Stepper, StepperParts};
use crate::dynamics::rigid3::{lying_at, BodyState, RigidPipeline, RigidSetup, StaticBody};
use crate::dynamics::Dim3;
use crate::force::bond::rest_length;
use crate::force::stability::fcc_band_edge_rate;
use crate::force::{Body, ForceField};
use crate::gel::fcc::build_fcc;
use crate::gel::{Gel, LatticeKind};
use crate::kernel::auto_threads;

impl Simulation<Dim3> {
    /// Builds a 3D simulation (see the module doc); the kernel runs on `kernel::auto_threads`
    /// of the slab's size (`set_threads` changes it; results do not depend on it).
    pub fn new_3d(p: SlabSimulationParams) -> Result<Simulation<Dim3>, BuildError> {
        let g = &p.gel;
        let l = g.bond_length;
        let a = rest_length(g.stiffness, l, l)
            .ok_or(BuildError::NoRestLength { stiffness: g.stiffness, bond_length: l })?;
        if g.lattice != LatticeKind::Triangular || g.prestressed {
            return Err(BuildError::Slab(
                "a 3D slab is FCC with close-packed (triangular) layers, built stress-free: gel.lattice must be \
                 triangular and gel.prestressed false"
                    .into(),
            ));
        }
        let slab = build_fcc(a, g.width, g.depth, p.length, g.walls, p.walls_z)
            .map_err(|e| BuildError::Slab(e.to_string()))?;
        let mut gel = Gel::from_fcc(&slab, a, g.bead_mass, g.damping);
        let options = auto_threads(gel.len(), None);
        let mut field = ForceField::new_fcc(&g.field(&p.contact), &slab, &gel, p.dt, options)
            .map_err(|e| BuildError::Slab(e.to_string()))?;
        drop(slab);
        let bound = check_time_step(&p, &field, &gel, a)?;
        let relaxation = relax_alone(&mut field, &mut gel, (g.relax_tolerance, g.relax_max_steps), &None)?;
        let mut friction = Vec::with_capacity(p.bodies.len());
        for (i, b) in p.bodies.iter().enumerate() {
            friction.push(b.friction.build_3d().ok_or_else(|| {
                BuildError::Slab(format!(
                    "body {i}: friction model \"{}\" has no 3D law yet",
                    b.friction.model.name()
                ))
            })?);
        }
        let top = gel.surface_top();
        let hold = p.release_time > 0.0;
        let setup = RigidSetup {
            bodies: &p.bodies,
            contact: &p.contact,
            surface_y: top,
            dt: p.dt,
            hold,
            periods: gel.periods_3d(),
        };
        let rigid = RigidPipeline::new(&setup);
        let bodies = rigid.bodies(&setup);
        let stepper = Stepper::new(StepperParts {
            field,
            friction,
            dt: p.dt,
            dt_bound: bound,
            release_time: p.release_time,
            cluster_gap: p.cluster_gap,
            gel_span: gel.spans(),
            rigid,
        });
        Ok(Simulation::assemble(stepper, bodies, gel, relaxation, (hold, p.rest_speed)))
    }

    /// The bodies' static properties (shape, radius, mass, weight, sigma, cutoff), in id order.
    pub fn bodies(&self) -> &[StaticBody] {
        self.stepper.rigid.statics()
    }

    /// Every body's state in Rapier now (centre, rotation, velocities), in id order.
    pub fn body_states(&self) -> Vec<BodyState> {
        let mut out = Vec::with_capacity(self.body_count());
        self.state.bodies.states_into(&mut out);
        out
    }
}

/// dt against the leap-frog's bound, 2 / omega_max, with omega_max^2 the FCC band edge's plus
/// every other term's bound (the bodies counted as loaded on the slab); the bound.
fn check_time_step(
    p: &SlabSimulationParams,
    field: &ForceField<Vector>,
    gel: &Gel,
    a: f64,
) -> Result<f64, BuildError> {
    let g = &p.gel;
    let bodies: Vec<Body<Vector>> = p
        .bodies
        .iter()
        .map(|b| {
            let at = BodyState {
                pos: Vector::new(b.x, 0.0, b.z),
                rotation: lying_at(b.angle),
                ..Default::default()
            };
            StaticBody::from(b).body(&at)
        })
        .collect();
    let bond_rate = fcc_band_edge_rate(g.stiffness, g.bond_length, a, g.bead_mass);
    bounded_dt(field.max_mode_rate(gel, bond_rate, &bodies), p.dt, g)
}
