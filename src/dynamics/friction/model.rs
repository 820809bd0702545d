//! What every friction model shares: what it may look at (`FrictionInput`), what it returns
//! (`FrictionOutput`), what it may carry between steps (`FrictionMemory`), the law itself
//! (`FrictionModel`) and its parameters (`FrictionParams`, with their checks).

use rapier2d_f64::math::Vector;

use crate::dynamics::CylinderState;
use crate::force::coupling::Contact;
use crate::gel::BeadView;
use crate::geometry::separation;
use crate::plugin::{KeyProblem, PluginParams};

/// What a friction model may look at.
pub struct FrictionInput<'a> {
    /// The cylinder's state at the start of this step.
    pub state: &'a CylinderState,
    /// The cylinder's mass.
    pub mass: f64,
    /// The cylinder's radius R.
    pub radius: f64,
    /// Sum of the gel's (normal) forces on the cylinder this step.
    pub gel_force: Vector,
    /// Every other force this step, weight included (what friction has to hold): the gel's,
    /// soft contact, and the Rapier contact force of the previous step (contacts are solved
    /// inside Rapier's step, so friction sees them one step late, as it sees the velocity).
    pub driving_force: Vector,
    /// Beads within the cylinder's cutoff, with their forces on it.
    pub contacts: &'a [Contact],
    /// The beads (by `Contact::bead`): positions, and velocities (the leap-frog's v(n - 1/2)).
    pub beads: &'a dyn BeadView,
    /// Period of the gel in x, if its walls are periodic (for bead-to-centre vectors).
    pub period: Option<f64>,
    /// The time step.
    pub dt: f64,
}

impl FrictionInput<'_> {
    /// The normal load N: the gel's push on the cylinder along the surface normal (y).
    pub fn normal_load(&self) -> f64 {
        self.gel_force.y.max(0.0)
    }

    /// Vector from the cylinder's centre to a bead.
    pub fn arm(&self, bead: u32) -> Vector {
        separation(self.state.pos, self.beads.bead_position(bead as usize), self.period)
    }

    /// A bead's velocity.
    pub fn bead_velocity(&self, bead: u32) -> Vector {
        self.beads.bead_velocity(bead as usize)
    }
}

/// Force and torque on the cylinder.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrictionOutput {
    /// Friction force on the cylinder.
    pub force: Vector,
    /// Friction torque on the cylinder (counter-clockwise positive).
    pub torque: f64,
    /// Static friction holds: the cylinder's tangential (x) velocity is set to zero before the
    /// step. The impulse that does it removes kinetic energy and is within mu_s N dt; `force`
    /// then acts on a cylinder at rest in x, so its tangential power is zero.
    pub stick: bool,
    /// Static friction holds the cylinder: the tangential force needed to keep it at rest is
    /// within mu_s N. Only models with a static coefficient ever set it; an arrest is a state
    /// in which it holds for every cylinder.
    pub held: bool,
    /// The static friction force available, mu_s N (0 for models without static friction).
    pub static_limit: f64,
}

impl FrictionOutput {
    /// The fraction of static friction a held cylinder uses (1 at the point of slipping).
    pub fn static_use(&self) -> Option<f64> {
        (self.held && self.static_limit > 0.0).then(|| self.force.x.abs() / self.static_limit)
    }

    /// The power this output exerts on a cylinder moving with `state` (stick accounted for).
    pub fn power(&self, state: &CylinderState) -> f64 {
        let vx = if self.stick { 0.0 } else { state.vel.x };
        self.force.x * vx + self.force.y * state.vel.y + self.torque * state.omega
    }
}

/// What a friction model carries from one step to the next for one cylinder (none of the
/// models so far keeps anything: each one's output depends on this step's input alone).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrictionMemory(pub Vec<f64>);

/// A friction law between one cylinder and the gel (one instance per cylinder).
pub trait FrictionModel: Send {
    /// The model's TOML name (`viscous`, `coulomb`, ...).
    fn name(&self) -> &'static str;
    /// Friction on one cylinder; reactions on beads (if any) go to `bead_reactions`. A model
    /// is a law, rebuilt from its parameters: whatever it must carry from step to step it
    /// keeps in `memory`, which is part of the simulation's state (checkpoints hold it).
    fn apply(
        &self,
        input: &FrictionInput,
        memory: &mut FrictionMemory,
        bead_reactions: &mut Vec<(u32, Vector)>,
    ) -> FrictionOutput;
    /// The steady tangential speed of a cylinder pushed along the surface by a constant force
    /// `force` (> 0) under the normal load `load`, if the model has a drift law (drag models);
    /// None for models without one (static friction: a cylinder either sticks or accelerates).
    /// The predicted time to contact of a run that has not coalesced integrates it.
    fn drift_speed(&self, _force: f64, _load: f64) -> Option<f64> {
        None
    }
}

/// The parameters of one model, defined in the model's own file with their defaults, their
/// documentation and their checks: a `[friction]` table with `model = "<name>"` reads them.
pub trait FrictionParams: PluginParams + 'static {
    /// The model's TOML name (`model = "<NAME>"`), written here once.
    const NAME: &'static str;
    /// Whether the model can exert a torque (the cylinder's rotation is then a degree of
    /// freedom; without any torque it is locked).
    const EXERTS_TORQUE: bool = false;
    /// Range checks of every key, and stability checks when the model is the one `selected`.
    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>);
    /// The model these parameters make.
    fn build(&self) -> Box<dyn FrictionModel>;
}

/// What the checks of a model may need: the cylinder it acts on and the time step.
#[derive(Debug, Clone, Copy)]
pub struct FrictionContext {
    /// The cylinder's mass.
    pub mass: f64,
    /// The cylinder's radius R.
    pub radius: f64,
    /// The gel-cylinder length scale sigma (where the touching beads sit).
    pub sigma: f64,
    /// The time step.
    pub dt: f64,
}

impl FrictionContext {
    /// Moment of inertia of the disk, m R^2 / 2.
    pub fn inertia(&self) -> f64 {
        0.5 * self.mass * self.radius * self.radius
    }
}

/// Load-weighted mean distance from a cylinder's centre to the beads it touches: the radius
/// it rolls on (close to sigma = 2R at the default load, not R: the (sigma/r)^12 wall holds
/// the beads there; 5.96 for R = 3 in docs/friction.md).
/// An observable, computed when asked for (at output times), not every step.
pub(crate) fn contact_radius(
    centre: Vector,
    contacts: &[Contact],
    beads: &dyn BeadView,
    period: Option<f64>,
) -> Option<f64> {
    let (mut load, mut moment) = (0.0, 0.0);
    for c in contacts {
        let f = c.force_on_cylinder.length();
        load += f;
        moment += f * separation(centre, beads.bead_position(c.bead as usize), period).length();
    }
    (load > 0.0).then(|| moment / load)
}

/// Normal damping shared by the tangential laws: -zeta v_y.
pub(super) fn normal_damping(input: &FrictionInput, zeta: f64) -> f64 {
    -zeta * input.state.vel.y
}
