//! The grid of a sweep: `--grid KEY=START:STOP:STEP` (an inclusive range) or
//! `--grid KEY=V1,V2,...` (a list), one axis each; points are every combination, the first
//! axis varying slowest. Values stay TOML text and become `--set KEY=VALUE` overrides.

/// One swept scenario key and its values (TOML literals, e.g. `4`, `0.005`, `coulomb`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Axis {
    /// The dotted scenario key, e.g. `cylinders.gap`.
    pub key: String,
    /// Its values, as TOML text.
    pub values: Vec<String>,
}

pub use crate::scenario::limits::MAX_SWEEP_POINTS;

impl Axis {
    /// Parses `KEY=START:STOP:STEP` (inclusive) or `KEY=V1,V2,...`.
    pub fn parse(spec: &str) -> Result<Axis, String> {
        let (key, raw) = spec
            .split_once('=')
            .ok_or_else(|| format!("--grid {spec}: expected KEY=START:STOP:STEP or KEY=V1,V2,..."))?;
        let (key, raw) = (key.trim(), raw.trim());
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(format!("--grid {spec}: `{key}` is not a dotted key such as cylinders.gap"));
        }
        let values = if raw.contains(':') {
            range(raw).map_err(|e| format!("--grid {spec}: {e}"))?
        } else {
            list(raw)
        };
        if values.is_empty() || values.iter().any(String::is_empty) {
            return Err(format!("--grid {spec}: no values, or an empty one"));
        }
        Ok(Axis { key: key.to_string(), values })
    }

    /// The key's last part, for folder names and plot labels (`cylinders.gap` -> `gap`).
    pub fn short(&self) -> &str {
        self.key.rsplit('.').next().unwrap_or(&self.key)
    }

    /// The values as numbers, if every one is a number.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.values.iter().map(|v| v.parse::<f64>().ok()).collect()
    }
}

fn list(raw: &str) -> Vec<String> {
    raw.split(',').map(|v| v.trim().to_string()).collect()
}

fn range(raw: &str) -> Result<Vec<String>, String> {
    let parts: Vec<&str> = raw.split(':').collect();
    let [start, stop, step] = parts.as_slice() else {
        return Err("a range is START:STOP:STEP".into());
    };
    let num = |s: &str, what: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{what} `{s}` is not a number"))
    };
    let (a, b, h) = (num(start, "START")?, num(stop, "STOP")?, num(step, "STEP")?);
    if h <= 0.0 || b < a {
        return Err(format!("need STEP > 0 and STOP >= START, got {a}:{b}:{h}"));
    }
    // A small tolerance so that 0:0.3:0.1 includes 0.3 despite rounding.
    let count = ((b - a) / h + 1e-9).floor() + 1.0;
    if count > MAX_SWEEP_POINTS as f64 {
        return Err(format!("{count} values, more than {MAX_SWEEP_POINTS}"));
    }
    Ok((0..count as usize).map(|i| tidy(a + h * i as f64)).collect())
}

/// Shortest text of a range value, rounded to 12 significant digits (0.1 * 3 gives 0.3).
fn tidy(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = 11 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits.max(0));
    format!("{}", (v * scale).round() / scale)
}

/// Checks a grid as a whole: at least one axis, no key twice (the second axis would be run
/// but every row labelled with the first), no value twice on an axis (after the rounding of
/// a range to its printed digits, or as numbers: `6,6.0`; identical points would be run and
/// counted as separate results), at most `MAX_SWEEP_POINTS` points. Returns the number of
/// points.
pub fn check_axes(axes: &[Axis]) -> Result<usize, String> {
    if axes.is_empty() {
        return Err("a sweep needs at least one --grid axis".into());
    }
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.key == a.key) {
            return Err(format!(
                "--grid {} is given twice; give one --grid per key, with all its values",
                a.key
            ));
        }
    }
    for a in axes {
        let numbers = a.numbers();
        for i in 0..a.values.len() {
            let same = |j: usize| match &numbers {
                Some(n) => n[i] == n[j],
                None => a.values[i] == a.values[j],
            };
            if let Some(j) = (0..i).find(|&j| same(j)) {
                return Err(format!(
                    "--grid {}: the value {} is given twice (values {} and {}, as printed); give each value once",
                    a.key,
                    a.values[i],
                    j + 1,
                    i + 1
                ));
            }
        }
    }
    let total = axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len())).unwrap_or(usize::MAX);
    if total > MAX_SWEEP_POINTS {
        return Err(format!("the grid has {total} points, more than {MAX_SWEEP_POINTS}"));
    }
    Ok(total)
}

/// The value indices of point `index` in grid order (first axis slowest), without listing
/// the others: a `--point` run of a 10,000-point plan builds one point, not all.
pub fn combination_at(axes: &[Axis], index: usize) -> Vec<usize> {
    let mut rest = index;
    let mut digits = vec![0; axes.len()];
    for (d, a) in digits.iter_mut().zip(axes).rev() {
        *d = rest % a.values.len();
        rest /= a.values.len();
    }
    digits
}

/// Every combination of value indices, in grid order (first axis slowest).
pub fn combinations(axes: &[Axis]) -> Result<Vec<Vec<usize>>, String> {
    check_axes(axes)?;
    let mut points = vec![Vec::new()];
    for axis in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..axis.values.len()).map(move |i| {
                    let mut q = p.clone();
                    q.push(i);
                    q
                })
            })
            .collect();
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_combinations() {
        let gap = Axis::parse("cylinders.gap=4:24:2").unwrap();
        assert_eq!(gap.values.len(), 11);
        assert_eq!((gap.values[0].as_str(), gap.values[10].as_str()), ("4", "24"));
        assert_eq!(gap.short(), "gap");
        let mu = Axis::parse("friction.mu_static=0:0.3:0.1").unwrap();
        assert_eq!(mu.values, ["0", "0.1", "0.2", "0.3"]);
        let model = Axis::parse("friction.model=viscous, coulomb").unwrap();
        assert_eq!(model.values, ["viscous", "coulomb"]);
        assert!(model.numbers().is_none() && mu.numbers().is_some());
        let c = combinations(&[model.clone(), mu.clone()]).unwrap();
        assert_eq!(c.len(), 8);
        assert_eq!((c[0].clone(), c[1].clone(), c[4].clone()), (vec![0, 0], vec![0, 1], vec![1, 0]));
        let axes = [model.clone(), mu.clone()];
        for (k, combo) in c.iter().enumerate() {
            assert_eq!(&combination_at(&axes, k), combo, "point {k}");
        }
        // The same key twice was run along the second axis but labelled with the first.
        let twice = [mu.clone(), Axis::parse("friction.mu_static=1,2").unwrap()];
        assert!(check_axes(&twice).unwrap_err().contains("friction.mu_static is given twice"));
        assert!(check_axes(&[]).is_err());
        for bad in
            ["gap", "=1,2", "a.b=1:0:1", "a.b=0:1:0", "a.b=0:1", "a.b=x:1:1", "a.b=1,,2", "a.b=0:1e9:1e-3"]
        {
            assert!(Axis::parse(bad).is_err(), "{bad} accepted");
        }
    }
}
