//! The `[friction]` table: `model`, then the keys of every registered model (each once, in
//! registry order), then `rolling`, one flat table. Keeping every model's keys in one table lets
//! a sweep switch `friction.model` with each model's parameters already in the file.
//!
//! It is typed once, when the file is read: each value's type is checked as it is read
//! (`FrictionKeys::check_value`, so an error names its key and line), unknown keys are refused,
//! and the table becomes a `FrictionTable`, every model's parameters as its own struct and the
//! selected one a variant of the tagged enum `FrictionConfig`. A cylinder's own
//! `friction = { ... }` table is a `FrictionPatch`: the keys it gives, put over `[friction]`
//! (`FrictionTable::with`). Ranges and stability are checked once, by the scenario's
//! validation (`FrictionTable::check`).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{check, Friction, FrictionConfig, FrictionContext, KeyProblem};
use crate::plugin::{KeyRegistry, KeyTable};

/// The modifier every model takes: rolling resistance, torque -rolling omega.
const ROLLING: &str = "rolling";
const MODEL: &str = "model";

/// The keys of a `[friction]` table: `model`, every registered model's keys (once each, in
/// registry order), `rolling`.
pub struct FrictionKeys;

impl KeyRegistry for FrictionKeys {
    fn keys() -> Vec<&'static str> {
        let mut keys = vec![MODEL];
        for (k, _) in FrictionConfig::defaults() {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        keys.push(ROLLING);
        keys
    }

    fn defaults() -> Vec<(&'static str, toml::Value)> {
        let mut d = vec![(MODEL, toml::Value::String(FrictionConfig::NAMES[0].into()))];
        d.extend(FrictionConfig::defaults());
        d.push((ROLLING, toml::Value::Float(0.0)));
        d
    }

    fn check_value(key: &str, value: &toml::Value) -> Result<(), String> {
        match key {
            MODEL => match value.as_str() {
                Some(name) if FrictionConfig::NAMES.contains(&name) => Ok(()),
                _ => Err(format!("expected one of {}, got {value}", FrictionConfig::NAMES.join(", "))),
            },
            ROLLING => f64::deserialize(value.clone()).map(|_| ()).map_err(|e| e.to_string()),
            _ => FrictionConfig::check_value(key, value),
        }
    }
}

/// A cylinder's own friction table: only the keys it gives, each checked as it is read.
pub type FrictionPatch = KeyTable<FrictionKeys>;

/// The `[friction]` table, typed (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionTable {
    /// The selected model: an index into `models`.
    selected: usize,
    /// Every registered model with its parameters, in registry order.
    models: Vec<FrictionConfig>,
    /// Rolling-resistance coefficient (torque -rolling omega), 0 for none.
    rolling: f64,
}

impl FrictionTable {
    /// The table of `values` (a whole or partial table whose values have been checked; every
    /// missing key takes its default); `Err` names the first key that does not read.
    pub fn from_values(values: &[(String, toml::Value)]) -> Result<Self, KeyProblem> {
        let full = FrictionPatch::from_entries(values)
            .map_err(|message| KeyProblem { key: MODEL.into(), message })?
            .filled();
        let values = full.entries();
        for (k, v) in values {
            FrictionKeys::check_value(k, v).map_err(|message| KeyProblem { key: k.clone(), message })?;
        }
        let name = full.get(MODEL).and_then(|v| v.as_str()).unwrap_or(FrictionConfig::NAMES[0]);
        let selected = FrictionConfig::NAMES.iter().position(|n| *n == name).unwrap_or(0);
        let models = FrictionConfig::all(values).map_err(|(key, message)| KeyProblem { key, message })?;
        let rolling = full.number(ROLLING).unwrap_or(0.0);
        Ok(Self { selected, models, rolling })
    }

    /// Every key with its value, in the table's order (model, each model's keys, rolling).
    pub fn values(&self) -> Vec<(&'static str, toml::Value)> {
        let mut out = vec![(MODEL, toml::Value::String(self.model().name().into()))];
        for m in &self.models {
            for (k, v) in m.values() {
                if !out.iter().any(|(o, _)| *o == k) {
                    out.push((k, v));
                }
            }
        }
        out.push((ROLLING, toml::Value::Float(self.rolling)));
        out
    }

    /// This table with `patch` over it (a cylinder's own table).
    pub fn with(&self, patch: &FrictionPatch) -> Result<Self, KeyProblem> {
        let mut values: Vec<(String, toml::Value)> =
            self.values().into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        for (k, v) in patch.entries() {
            match values.iter_mut().find(|(o, _)| o == k) {
                Some(entry) => entry.1 = v.clone(),
                None => values.push((k.clone(), v.clone())),
            }
        }
        Self::from_values(&values)
    }

    /// The whole table as a patch (a resolved scenario writes a cylinder's own table in full).
    pub fn to_patch(&self) -> FrictionPatch {
        let values: Vec<(String, toml::Value)> =
            self.values().into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        FrictionPatch::from_entries(&values).expect("the table's own keys")
    }

    /// The selected model with its parameters.
    pub fn model(&self) -> &FrictionConfig {
        &self.models[self.selected]
    }

    /// The value of a numeric key (None for a key no model declares).
    pub fn number(&self, key: &str) -> Option<f64> {
        self.values().into_iter().find(|(k, _)| *k == key).and_then(|(_, v)| v.as_float())
    }

    /// The rolling-resistance coefficient.
    pub fn rolling(&self) -> f64 {
        self.rolling
    }

    /// The friction of a cylinder that reads this table.
    pub fn friction(&self) -> Friction {
        Friction { model: self.model().clone(), rolling: self.rolling }
    }

    /// Every problem with the table's values for a cylinder described by `ctx`, each named by
    /// key: every model's keys are range-checked, whichever is selected (a sweep may switch to
    /// it); stability is checked for the selected one.
    pub fn check(&self, ctx: &FrictionContext) -> Vec<KeyProblem> {
        let mut out = Vec::new();
        for (i, m) in self.models.iter().enumerate() {
            let mut problems = Vec::new();
            m.check(ctx, i == self.selected, &mut problems);
            for p in problems {
                if !out.contains(&p) {
                    out.push(p);
                }
            }
        }
        check::non_negative(ROLLING, self.rolling, &mut out);
        let what = "rolling dt / I (I the body's least moment of inertia: m R^2 / 2 for a 2D disk, 2 m R^2 / 5 for a sphere)";
        check::stable_rate(ROLLING, self.rolling, 1.0 / ctx.inertia, ctx.dt, what, &mut out);
        out
    }
}

impl Default for FrictionTable {
    fn default() -> Self {
        Self::from_values(&[]).expect("the defaults read")
    }
}

impl Serialize for FrictionTable {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.values())
    }
}

impl<'de> Deserialize<'de> for FrictionTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let patch = FrictionPatch::deserialize(d)?;
        Self::from_values(patch.entries())
            .map_err(|p| serde::de::Error::custom(format!("`{}`: {}", p.key, p.message)))
    }
}
