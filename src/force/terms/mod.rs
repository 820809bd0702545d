//! The optional gel terms as plug-ins (LAMMPS's styles): each is one file holding its keys of
//! `[gel]` (a serde struct with their defaults and documentation), their checks, its share of
//! the memory estimate and what it adds to the force field; the line in `gel_terms!` below
//! names it. `GelTerms` is every term's settings together: the `[gel]` table carries their
//! keys flat, the force field builds the terms that are on, the input limits ask each its
//! memory.

mod settings;

pub use settings::{GelTermSettings, TermBuild, TermContext};

use rapier2d_f64::math::Vector;

use super::GelForce;
use crate::plugin::{read_params, values_of, KeyProblem, PluginParams};

/// The registry: one line per term (its file and its settings struct).
macro_rules! gel_terms {
    ($($module:ident::$settings:ident),* $(,)?) => {
        $(
            pub mod $module;
            pub use $module::$settings;
        )*

        /// Every gel term's settings: their keys sit in `[gel]`, flat.
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct GelTerms {
            $(
                #[doc = concat!("`", stringify!($settings), "`: the settings of `force::", stringify!($module), "`.")]
                pub $module: $settings,
            )*
        }

        impl GelTerms {
            /// Every term's keys, in registry order.
            pub fn keys() -> Vec<&'static str> {
                let mut keys = Vec::new();
                $(keys.extend(<$settings>::keys());)*
                keys
            }

            /// Whether `value` has the type `key` takes.
            pub fn check_value(key: &str, value: &toml::Value) -> Result<(), String> {
                let one = [(key.to_string(), value.clone())];
                $(
                    if <$settings>::keys().contains(&key) {
                        read_params::<$settings>(&one).map_err(|(_, m)| m)?;
                    }
                )*
                Ok(())
            }

            /// The settings of `values` (checked; a missing key takes its default).
            pub fn from_values(values: &[(String, toml::Value)]) -> Result<Self, (String, String)> {
                Ok(Self { $($module: read_params(values)?,)* })
            }

            /// Every key with its value, in registry order.
            pub fn values(&self) -> Vec<(&'static str, toml::Value)> {
                let mut out = Vec::new();
                $(out.extend(values_of(&self.$module));)*
                out
            }

            /// Every term's range checks.
            pub fn check(&self, ctx: &TermContext) -> Vec<KeyProblem> {
                let mut out = Vec::new();
                $(self.$module.check(ctx, &mut out);)*
                out
            }

            /// Every term's memory per bead, with the key of the largest share.
            pub fn memory_per_bead(&self, ctx: &TermContext) -> (f64, &'static str) {
                let mut total = 0.0;
                let mut largest = (0.0, "");
                $(
                    let (bytes, key) = self.$module.memory_per_bead(ctx);
                    total += bytes;
                    if bytes > largest.0 {
                        largest = (bytes, key);
                    }
                )*
                (total, largest.1)
            }

            /// Whether any term among beads is on.
            pub fn any_among_beads(&self) -> bool {
                false $(|| self.$module.among_beads())*
            }

            /// The terms among beads that are on.
            pub fn build(&self, at: &TermBuild) -> Vec<Box<dyn GelForce>> {
                let mut out = Vec::new();
                $(out.extend(self.$module.build(at));)*
                out
            }

            /// The uniform forces per bead that are on, with their energies' names.
            pub fn uniform_forces(&self, bead_mass: f64) -> Vec<(&'static str, Vector)> {
                let mut out = Vec::new();
                $(out.extend(self.$module.uniform_force(bead_mass));)*
                out
            }
        }
    };
}

gel_terms! {
    cohesion::Cohesion,
    gravity::Gravity,
}

impl serde::Serialize for GelTerms {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.values())
    }
}
