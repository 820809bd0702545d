//! What every friction model shares: what it may look at (`FrictionInput`), what it returns
//! (`FrictionOutput`), what it may carry between steps (`FrictionMemory`), the law itself
//! (`FrictionModel`) and its parameters (`FrictionParams`, with their checks).

use rapier2d_f64::math::Vector;
use rapier3d_f64::math::Vector as Vector3;

use crate::force::coupling::Contact;
use crate::gel::BeadView;
use crate::geometry::{separation, Horizontal, SpaceVector};
use crate::plugin::{KeyProblem, PluginParams};

/// What a friction model may look at (`V` the dimension's vector; 2D by default).
pub struct FrictionInput<'a, V: SpaceVector = Vector> {
    /// The body's centre at the start of this step.
    pub pos: V,
    /// Its velocity (Rapier's v(n - 1/2)).
    pub vel: V,
    /// Its angular velocity.
    pub omega: V::Angular,
    /// The body's mass.
    pub mass: f64,
    /// The body's radius R.
    pub radius: f64,
    /// Sum of the gel's (normal) forces on the body this step.
    pub gel_force: V,
    /// Every other force this step, weight included (what friction has to hold): the gel's,
    /// soft contact, and the Rapier contact force of the previous step (contacts are solved
    /// inside Rapier's step, so friction sees them one step late, as it sees the velocity).
    pub driving_force: V,
    /// Beads within the body's cutoff, with their forces on it.
    pub contacts: &'a [Contact<V>],
    /// The beads (by `Contact::bead`): positions, and velocities (the leap-frog's v(n - 1/2)).
    pub beads: &'a dyn BeadView<V>,
    /// The box's periods, if its walls are periodic (for bead-to-centre vectors).
    pub periods: V::Periods,
    /// The time step.
    pub dt: f64,
}

impl<V: SpaceVector> FrictionInput<'_, V> {
    /// The normal load N: the gel's push on the body along the surface normal (y).
    pub fn normal_load(&self) -> f64 {
        self.gel_force.y().max(0.0)
    }

    /// The tangential (horizontal) velocity: x in 2D, (x, z) in 3D.
    pub fn tangential_velocity(&self) -> V::Horizontal {
        self.vel.horizontal()
    }

    /// Vector from the body's centre to a bead.
    pub fn arm(&self, bead: u32) -> V {
        separation(self.pos, self.beads.bead_position(bead as usize), self.periods)
    }

    /// A bead's velocity.
    pub fn bead_velocity(&self, bead: u32) -> V {
        self.beads.bead_velocity(bead as usize)
    }
}

/// Force and torque on the body.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrictionOutput<V: SpaceVector = Vector> {
    /// Friction force on the body.
    pub force: V,
    /// Friction torque on the body (2D: counter-clockwise positive).
    pub torque: V::Angular,
    /// Static friction holds: the body's tangential (horizontal) velocity is set to zero
    /// before the step. The impulse that does it removes kinetic energy and is within mu_s N
    /// dt; `force` then acts on a body at rest along the surface, so its tangential power is
    /// zero.
    pub stick: bool,
    /// Static friction holds the body: the tangential force needed to keep it at rest is
    /// within mu_s N. Only models with a static coefficient ever set it; an arrest is a state
    /// in which it holds for every body.
    pub held: bool,
    /// The static friction force available, mu_s N (0 for models without static friction).
    pub static_limit: f64,
}

impl<V: SpaceVector> FrictionOutput<V> {
    /// The fraction of static friction a held body uses (1 at the point of slipping).
    pub fn static_use(&self) -> Option<f64> {
        (self.held && self.static_limit > 0.0).then(|| self.force.horizontal().norm() / self.static_limit)
    }

    /// The power this output exerts on a body moving with `vel` and `omega` (stick accounted
    /// for).
    pub fn power(&self, vel: V, omega: V::Angular) -> f64 {
        let v = if self.stick { V::from_parts(Horizontal::ZERO, vel.y()) } else { vel };
        self.force.dot(v) + V::angular_dot(self.torque, omega)
    }
}

/// What a friction model carries from one step to the next for one cylinder (none of the
/// models so far keeps anything: each one's output depends on this step's input alone).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrictionMemory(pub Vec<f64>);

/// A friction law between one body and the gel (one instance per body), in the dimension of
/// `V` (2D by default): a model acting on the horizontal velocity implements it for every
/// `V: SpaceVector`.
pub trait FrictionModel<V: SpaceVector = Vector>: Send {
    /// The model's TOML name (`viscous`, `coulomb`, ...).
    fn name(&self) -> &'static str;
    /// Friction on one cylinder; reactions on beads (if any) go to `bead_reactions`. A model
    /// is a law, rebuilt from its parameters: whatever it must carry from step to step it
    /// keeps in `memory`, which is part of the simulation's state (checkpoints hold it).
    fn apply(
        &self,
        input: &FrictionInput<V>,
        memory: &mut FrictionMemory,
        bead_reactions: &mut Vec<(u32, V)>,
    ) -> FrictionOutput<V>;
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
    /// The model in 3D, if it has a 3D law (None: a scenario in 3D is refused with it).
    fn build_3d(&self) -> Option<Box<dyn FrictionModel<Vector3>>>;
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
    /// The body's smallest moment of inertia: m R^2 / 2 for a 2D cylinder (a disk),
    /// `BodyParams::least_inertia` for a 3D body.
    pub inertia: f64,
}

impl FrictionContext {
    /// A 2D cylinder's: a disk of inertia m R^2 / 2.
    pub fn disk(mass: f64, radius: f64, sigma: f64, dt: f64) -> Self {
        FrictionContext { mass, radius, sigma, dt, inertia: 0.5 * mass * radius * radius }
    }
}

/// Load-weighted mean distance from a cylinder's centre to the beads it touches: the radius
/// it rolls on (close to sigma = 2R at the default load, not R: the (sigma/r)^12 wall holds
/// the beads there; 5.96 for R = 3 in docs/friction.md).
/// An observable, computed when asked for (at output times), not every step.
pub(crate) fn contact_radius<V: SpaceVector>(
    centre: V,
    contacts: &[Contact<V>],
    beads: &dyn BeadView<V>,
    periods: V::Periods,
) -> Option<f64> {
    let (mut load, mut moment) = (0.0, 0.0);
    for c in contacts {
        let f = c.force_on_cylinder.length_squared().sqrt();
        load += f;
        moment +=
            f * separation(centre, beads.bead_position(c.bead as usize), periods).length_squared().sqrt();
    }
    (load > 0.0).then(|| moment / load)
}

/// Normal damping shared by the tangential laws: -zeta v_y.
pub(super) fn normal_damping<V: SpaceVector>(input: &FrictionInput<V>, zeta: f64) -> f64 {
    -zeta * input.vel.y()
}
