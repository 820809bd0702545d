//! `[units]`: the physical system a scenario stands for (SI: the gel's shear modulus,
//! thickness and density, the rods' radius and density, gravity), mapped onto the scenario's
//! own model (its lattice, K, L, bead mass, R and g) by `crate::units::map`. A run of a
//! scenario with `[units]` also writes `summary_si.json` (`ops::si`); without it, nothing of
//! this appears anywhere (the resolved scenario holds no `[units]`).

use super::schema::UnitsConfig;
use super::Scenario;
use crate::units::{map, Anchor, ModelChoice, Physical, UnitMap};

impl UnitsConfig {
    /// The physical side of the map.
    pub fn physical(&self) -> Physical {
        Physical {
            shear_modulus: self.shear_modulus,
            thickness: self.thickness,
            radius: self.radius,
            density: self.density,
            gel_density: self.gel_density,
            g: self.g,
        }
    }
}

impl Scenario {
    /// The model side of the map, from this scenario: its lattice, K, L, bead mass, g and the
    /// first cylinder's radius (`cylinders.radius` without a list).
    pub fn model_choice(&self) -> ModelChoice {
        let radius = self.cylinder_specs().first().map_or(self.cylinders.radius, |c| c.radius);
        ModelChoice {
            lattice: self.gel.lattice,
            radius,
            anchor: Anchor::Stiffness(self.gel.stiffness),
            bond_length: self.gel.bond_length,
            bead_mass: self.gel.bead_mass,
            g: self.cylinders.g,
        }
    }

    /// The unit map of `[units]` onto this scenario's model, if it has `[units]`; `Err` names
    /// the key at fault (`units.shear_modulus: ...`).
    pub fn unit_map(&self) -> Option<Result<UnitMap, String>> {
        let u = self.units.as_ref()?;
        Some(map(&u.physical(), &self.model_choice()).map_err(|m| {
            let own = ["shear_modulus", "thickness", "radius", "density", "gel_density", "g"];
            match own.iter().find(|k| m.starts_with(&format!("{k} "))) {
                Some(k) => format!("units.{k}: {}", &m[k.len() + 1..]),
                None => format!("units: the scenario's model cannot carry this system: {m}"),
            }
        }))
    }
}
