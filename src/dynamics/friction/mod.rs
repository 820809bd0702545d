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
//! `[friction]` table (`FrictionTable`, typed once when the file is read) then accepts its
//! keys, `model = "<name>"` selects it, and the resolved scenario writes its defaults.
//!
//! Geometry: the gel's free surface is flat to within a few per cent of a lattice spacing, so
//! its tangent is x and its normal y; the normal load N is the y component of the gel's force
//! on the cylinder (never negative). Every model only removes energy: with the velocities it
//! is handed, the power F.v + torque omega (plus the beads' share for `interface`) is <= 0.

mod check;
mod model;
mod rolling;
mod stick_slip;
mod table;

pub use crate::plugin::KeyProblem;
pub(crate) use model::contact_radius;
pub use model::{
    FrictionContext, FrictionInput, FrictionMemory, FrictionModel, FrictionOutput, FrictionParams,
};
pub use rolling::Rolling;
pub use stribeck::stribeck_force;
pub use table::{FrictionKeys, FrictionPatch, FrictionTable};

use rapier3d_f64::math::Vector as Vector3;

use crate::geometry::SpaceVector;
use crate::plugin::{read_params, values_of, PluginParams};

/// The registry: one line per model (its file, its parameter struct, its TOML name). It
/// declares the model's module, makes `FrictionConfig`, whose variants are the models'
/// parameter structs, and the functions that dispatch over them.
macro_rules! friction_models {
    ($($module:ident::$variant:ident),* $(,)?) => {
        $(
            mod $module;
            pub use $module::$variant;
        )*

        /// A friction model with its parameters: one variant per model file.
        #[derive(Debug, Clone, PartialEq)]
        pub enum FrictionConfig {
            $(
                #[doc = concat!("`", stringify!($module), "` (`", stringify!($variant), "`)")]
                $variant($variant),
            )*
        }

        impl FrictionConfig {
            /// Every model's TOML name, in registry order.
            pub const NAMES: &'static [&'static str] = &[$(<$variant>::NAME),*];

            /// The model's TOML name.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => <$variant>::NAME,)*
                }
            }

            /// Whether the model can exert a torque (`FrictionParams::EXERTS_TORQUE`).
            pub fn exerts_torque(&self) -> bool {
                match self {
                    $(Self::$variant(_) => <$variant>::EXERTS_TORQUE,)*
                }
            }

            /// The model these parameters make.
            pub fn build(&self) -> Box<dyn FrictionModel> {
                match self {
                    $(Self::$variant(p) => p.build(),)*
                }
            }

            /// The model in 3D, if it has a 3D law (`FrictionParams::build_3d`).
            pub fn build_3d(&self) -> Option<Box<dyn FrictionModel<Vector3>>> {
                match self {
                    $(Self::$variant(p) => p.build_3d(),)*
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

            /// Every model, in registry order, from the flat table `values` (each model reads
            /// its own keys; a missing key takes its default); `Err` names a key that does not read.
            fn all(values: &[(String, toml::Value)]) -> Result<Vec<FrictionConfig>, (String, String)> {
                Ok(vec![$(Self::$variant(read_params::<$variant>(values)?)),*])
            }

            /// Whether `value` has the type `key` takes in every model that declares the key.
            fn check_value(key: &str, value: &toml::Value) -> Result<(), String> {
                let one = [(key.to_string(), value.clone())];
                $(
                    if <$variant>::keys().contains(&key) {
                        read_params::<$variant>(&one).map_err(|(_, m)| m)?;
                    }
                )*
                Ok(())
            }

            /// Range checks of this model's keys, and its stability checks when it is the one
            /// `selected` (`FrictionParams::check`).
            fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
                match self {
                    $(Self::$variant(p) => p.check(ctx, selected, out),)*
                }
            }
        }
    };
}

friction_models! {
    viscous::Viscous,
    coulomb::Coulomb,
    stribeck::Stribeck,
    power::Power,
    interface::Interface,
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
    /// Whether this friction can exert a torque: its model's, or rolling resistance.
    pub fn exerts_torque(&self) -> bool {
        self.rolling > 0.0 || self.model.exerts_torque()
    }

    /// The model, wrapped in rolling resistance when there is some.
    pub fn build(&self) -> Box<dyn FrictionModel> {
        self.wrap(self.model.build())
    }

    /// The model in 3D (None if it has no 3D law), wrapped as `build` wraps it.
    pub fn build_3d(&self) -> Option<Box<dyn FrictionModel<Vector3>>> {
        self.model.build_3d().map(|m| self.wrap(m))
    }

    fn wrap<V: SpaceVector>(&self, model: Box<dyn FrictionModel<V>>) -> Box<dyn FrictionModel<V>> {
        if self.rolling > 0.0 {
            Box::new(Rolling { inner: model, coefficient: self.rolling })
        } else {
            model
        }
    }
}
