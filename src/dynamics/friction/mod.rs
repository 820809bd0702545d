//! Friction between a cylinder and the gel: one trait, one file per model.
//!
//! A model sees one cylinder's state, the other forces on it this step and the beads it
//! touches, and returns a force and torque on the cylinder; it may also push back on beads
//! (equal and opposite reactions), so a model acting at the interface conserves momentum.
//! Each cylinder owns its model (per-cylinder overrides; stick state lives in the model).
//!
//! Adding a model is one new file and one registry line: the file defines the model's
//! parameter struct (its TOML keys, defaults, documentation and checks: `FrictionParams`) and
//! implements `FrictionModel` on it; the line in `friction_models!` below names it. The
//! `[friction]` table (`FrictionTable`) then accepts its keys, `model = "<name>"` selects it,
//! and the resolved scenario writes its defaults.
//!
//! Geometry: the gel's free surface is flat to within a few per cent of a lattice spacing, so
//! its tangent is x and its normal y; the normal load N is the y component of the gel's force
//! on the cylinder (never negative). Every model only removes energy: with the velocities it
//! is handed, the power F.v + torque omega (plus the beads' share for `interface`) is <= 0.

mod check;
mod rolling;
mod stick_slip;
mod table;

pub use rolling::Rolling;
pub use stribeck::stribeck_force;
pub use table::{FrictionKeys, FrictionTable};

use crate::plugin::{values_of, PluginParams};
use rapier2d_f64::math::Vector;

use super::CylinderState;
use crate::force::coupling::Contact;
use crate::gel::BeadView;
use crate::geometry::separation;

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

/// A friction law between one cylinder and the gel (one instance per cylinder; it may hold state).
pub trait FrictionModel: Send {
    /// The model's TOML name (`viscous`, `coulomb`, ...).
    fn name(&self) -> &'static str;
    /// Friction on one cylinder; reactions on beads (if any) go to `bead_reactions`.
    fn apply(&mut self, input: &FrictionInput, bead_reactions: &mut Vec<(u32, Vector)>) -> FrictionOutput;
    /// The steady tangential speed of a cylinder pushed along the surface by a constant force
    /// `force` (> 0) under the normal load `load`, if the model has a drift law (drag models);
    /// None for models without one (static friction: a cylinder either sticks or accelerates).
    /// The predicted time to contact of a run that has not coalesced integrates it.
    fn drift_speed(&self, _force: f64, _load: f64) -> Option<f64> {
        None
    }
    /// Whether the model can exert a torque (the cylinder's rotation is then a degree of
    /// freedom; without any torque it is locked).
    fn exerts_torque(&self) -> bool {
        false
    }
    /// The state the model carries from step to step, as numbers a checkpoint stores (none for
    /// every model so far: each one's output depends on this step's input alone). A model that
    /// keeps state must return it here and take it back in `restore_state`, or a resumed run
    /// would differ from an uninterrupted one.
    fn state(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Takes back what `state` returned (from a checkpoint); `Err` says why it does not fit.
    fn restore_state(&mut self, state: &[f64]) -> Result<(), String> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "the {} friction model keeps no state, the checkpoint holds {} numbers",
                self.name(),
                state.len()
            ))
        }
    }
}

/// The parameters of one model, defined in the model's own file with their defaults, their
/// documentation and their checks: a `[friction]` table with `model = "<name>"` reads them.
pub trait FrictionParams: PluginParams + 'static {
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

/// A bad value of one key of a friction table: the key and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyProblem {
    /// The key (`zeta`, `mu_static`, ...).
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// The registry: one line per model (its file, its parameter struct, its TOML name). It
/// declares the model's module, makes `FrictionConfig`, whose variants are the models'
/// parameter structs, and the functions that dispatch over them.
macro_rules! friction_models {
    ($($module:ident::$variant:ident = $name:literal),* $(,)?) => {
        $(
            mod $module;
            pub use $module::$variant;
        )*

        /// A friction model with its parameters: one variant per model file.
        #[derive(Debug, Clone, PartialEq)]
        pub enum FrictionConfig {
            $(
                #[doc = concat!("`model = \"", $name, "\"`")]
                $variant($variant),
            )*
        }

        impl FrictionConfig {
            /// Every model's TOML name, in registry order.
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// The model's TOML name.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => $name,)*
                }
            }

            /// The model these parameters make.
            pub fn build(&self) -> Box<dyn FrictionModel> {
                match self {
                    $(Self::$variant(p) => p.build(),)*
                }
            }

            /// This model's keys with their values, typed.
            fn values(&self) -> Vec<(&'static str, toml::Value)> {
                match self {
                    $(Self::$variant(p) => values_of(p),)*
                }
            }

            /// Every model's keys with their defaults, in registry order (a key several models
            /// share appears once per model).
            fn defaults() -> Vec<(&'static str, toml::Value)> {
                let mut out = Vec::new();
                $(out.extend(values_of(&<$variant>::default()));)*
                out
            }

            /// Reads every model from `values` (each its own keys), checks them, and returns
            /// the one called `name`.
            fn read(
                name: &str,
                values: &[(String, toml::Value)],
                ctx: &FrictionContext,
                out: &mut Vec<KeyProblem>,
            ) -> Option<FrictionConfig> {
                let mut selected = None;
                $(
                    if let Some(p) = table::read::<$variant>(values, ctx, name == $name, out) {
                        if name == $name {
                            selected = Some(Self::$variant(p));
                        }
                    }
                )*
                selected
            }
        }
    };
}

friction_models! {
    viscous::Viscous = "viscous",
    coulomb::Coulomb = "coulomb",
    stribeck::Stribeck = "stribeck",
    power::Power = "power",
    interface::Interface = "interface",
}

/// A cylinder's friction: a model, with rolling resistance on top when `rolling > 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    /// The model and its parameters.
    pub model: FrictionConfig,
    /// Rolling-resistance coefficient (torque -rolling omega), 0 for none.
    pub rolling: f64,
}

impl Default for Friction {
    fn default() -> Self {
        Self { model: FrictionConfig::Viscous(Viscous::default()), rolling: 0.0 }
    }
}

impl Friction {
    /// The model, wrapped in rolling resistance when there is some.
    pub fn build(&self) -> Box<dyn FrictionModel> {
        let model = self.model.build();
        if self.rolling > 0.0 {
            Box::new(Rolling { inner: model, coefficient: self.rolling })
        } else {
            model
        }
    }
}

/// Load-weighted mean distance from a cylinder's centre to the beads it touches: the radius
/// it rolls on (close to sigma = 2R at the default load, not R: the (sigma/r)^12 wall holds
/// the beads there; 5.96 for R = 3 in docs/friction.md).
pub(crate) fn contact_radius(input: &FrictionInput) -> Option<f64> {
    let (mut load, mut moment) = (0.0, 0.0);
    for c in input.contacts {
        let f = c.force_on_cylinder.length();
        load += f;
        moment += f * input.arm(c.bead).length();
    }
    (load > 0.0).then(|| moment / load)
}

/// Normal damping shared by the tangential laws: -zeta v_y.
fn normal_damping(input: &FrictionInput, zeta: f64) -> f64 {
    -zeta * input.state.vel.y
}
