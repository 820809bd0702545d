//! Range and stability checks shared by the models' `FrictionParams::check`.

use super::KeyProblem;

fn fail(out: &mut Vec<KeyProblem>, key: &str, message: String) {
    out.push(KeyProblem { key: key.to_string(), message });
}

fn finite(key: &str, v: f64, out: &mut Vec<KeyProblem>) -> bool {
    if v.is_finite() {
        true
    } else {
        fail(out, key, format!("must be a finite number, got {v}"));
        false
    }
}

pub(super) fn non_negative(key: &str, v: f64, out: &mut Vec<KeyProblem>) {
    if finite(key, v, out) && v < 0.0 {
        fail(out, key, format!("must be >= 0, got {v}"));
    }
}

pub(super) fn positive(key: &str, v: f64, out: &mut Vec<KeyProblem>) {
    if finite(key, v, out) && v <= 0.0 {
        fail(out, key, format!("must be > 0, got {v}"));
    }
}

/// An explicit drag is stable while rate dt < 2, with rate = coefficient * per_inertia.
pub(super) fn stable_rate(
    key: &str,
    coefficient: f64,
    per_inertia: f64,
    dt: f64,
    what: &str,
    out: &mut Vec<KeyProblem>,
) {
    let rate = coefficient * per_inertia;
    if dt > 0.0 && dt.is_finite() && rate.is_finite() && rate * dt >= 2.0 {
        fail(
            out,
            key,
            format!(
                "{key} = {} is unstable with run.dt = {}: {what} must be < 2, so {key} < {} (or dt < {})",
                crate::util::number(coefficient),
                crate::util::number(dt),
                crate::util::decimals(2.0 / (per_inertia * dt), 4),
                crate::util::decimals(2.0 / rate, 5)
            ),
        );
    }
}
