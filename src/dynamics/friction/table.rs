//! The `[friction]` table: `model`, then the keys of every registered model, then `rolling`,
//! one flat table. Keeping every model's keys in one table lets a sweep switch
//! `friction.model` with each model's parameters already in the file; the selected model reads
//! its own keys. A cylinder's own `friction = { ... }` table is the same type, partial.

use serde::Deserialize;

use super::{check, Friction, FrictionConfig, FrictionContext, FrictionParams, KeyProblem};
use crate::plugin::{read_params, KeyRegistry, KeyTable};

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
}

/// A `[friction]` table (or a cylinder's own, partial one).
pub type FrictionTable = KeyTable<FrictionKeys>;

/// A model's parameters from the table's values, checked; problems go to `out`, named by key.
pub(super) fn read<P: FrictionParams>(
    values: &[(String, toml::Value)],
    ctx: &FrictionContext,
    selected: bool,
    out: &mut Vec<KeyProblem>,
) -> Option<P> {
    match read_params::<P>(values) {
        Ok(p) => {
            let mut problems = Vec::new();
            p.check(ctx, selected, &mut problems);
            for q in problems {
                if !out.contains(&q) {
                    out.push(q);
                }
            }
            Some(p)
        }
        Err((key, message)) => {
            if !out.iter().any(|o| o.key == key) {
                out.push(KeyProblem { key, message });
            }
            None
        }
    }
}

impl KeyTable<FrictionKeys> {
    /// The name of the model the table selects (None for a partial table without one).
    pub fn model(&self) -> Option<&str> {
        self.get(MODEL).and_then(|v| v.as_str())
    }

    /// The friction this table selects for a cylinder described by `ctx`, or every problem
    /// with its keys (each named by key). Every model's keys are read and range-checked,
    /// whichever is selected; stability is checked for the selected one.
    pub fn resolve(&self, ctx: &FrictionContext) -> Result<Friction, Vec<KeyProblem>> {
        let full = self.filled();
        let values = full.entries();
        let mut problems = Vec::new();
        let name = match full.get(MODEL) {
            Some(toml::Value::String(s)) if FrictionConfig::NAMES.contains(&s.as_str()) => s.clone(),
            other => {
                let got = other.map_or_else(String::new, |v| format!(", got {v}"));
                problems.push(KeyProblem {
                    key: MODEL.into(),
                    message: format!("expected one of {}{got}", FrictionConfig::NAMES.join(", ")),
                });
                String::new()
            }
        };
        let model = FrictionConfig::read(&name, values, ctx, &mut problems);
        let rolling = match full.get(ROLLING).map(|v| f64::deserialize(v.clone())) {
            Some(Ok(r)) => {
                check::non_negative(ROLLING, r, &mut problems);
                let what = "rolling dt / I (I = m R^2 / 2)";
                check::stable_rate(ROLLING, r, 1.0 / ctx.inertia(), ctx.dt, what, &mut problems);
                r
            }
            Some(Err(e)) => {
                problems.push(KeyProblem { key: ROLLING.into(), message: e.to_string() });
                0.0
            }
            None => 0.0,
        };
        match model {
            Some(model) if problems.is_empty() => Ok(Friction { model, rolling }),
            _ => Err(problems),
        }
    }

    /// The table with every key, each value re-written from the typed parameters (so `500`
    /// reads back as `500.0`), as a resolved scenario holds it.
    pub fn normalised(&self) -> FrictionTable {
        let mut t = self.filled();
        let values = t.entries().to_vec();
        let ctx = FrictionContext { mass: 1.0, radius: 1.0, sigma: 1.0, dt: 0.0 };
        for &name in FrictionConfig::NAMES {
            if let Some(config) = FrictionConfig::read(name, &values, &ctx, &mut Vec::new()) {
                for (k, v) in config.values() {
                    t.set(k, v).expect("a registered key");
                }
            }
        }
        if let Some(Ok(r)) = t.get(ROLLING).map(|v| f64::deserialize(v.clone())) {
            t.set(ROLLING, toml::Value::Float(r)).expect("a registered key");
        }
        t
    }
}
