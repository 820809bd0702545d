//! Every size limit of the program, in one place, and the checks that apply them to a scenario
//! before anything is allocated (the lattice, the cylinder list, the force field).
//!
//! Why limits at all: a typo (`count = 4294967297`, `width = 1e6`) must be refused in
//! milliseconds with the field named, not abort on a 481 GB allocation or hang in validation.
//! Each limit is far above any study the program is meant for (the README's "Limits" table
//! documents them, once); the memory estimate then refuses what is within the limits but
//! larger than this machine's available memory.

use super::{Scenario, Walls};
use crate::error::Problem;
use crate::force::bond::rest_length;
use crate::force::terms::TermContext;
use crate::gel::LatticeKind;
use crate::util::number;

/// Largest scenario file read, in bytes (1 MiB): a scenario is a few hundred bytes, a list
/// of 10,000 cylinders about 300 kB; `/dev/zero` or a binary file given by mistake is refused
/// after reading this much.
pub const MAX_SCENARIO_BYTES: u64 = crate::io::read::TOML_CAP;

/// The range of the masses (`gel.bead_mass`, `cylinders.mass`, `bodies[k].mass`; defaults 1): a mass near 0
/// makes the time-step bound vanish and the message blame `run.dt`.
pub const MASS_RANGE: (f64, f64) = (1e-6, crate::util::MAX_MAGNITUDE);

/// Most cylinders in a scenario (`cylinders.count`, or entries of `[[cylinders.list]]`).
pub const MAX_CYLINDERS: usize = 10_000;

/// Most beads in a gel (from `gel.width`, `gel.depth` and the lattice spacing, computed
/// before the lattice is built): 16 Mi, sixteen times the largest gel the benchmarks run.
pub const MAX_BEADS: u64 = 1 << 24;

/// Most Rapier solver iterations per step (`run.solver_iterations`; Rapier's default is 4).
pub const MAX_SOLVER_ITERATIONS: usize = 1000;

/// Most steps of a run, `run.duration / run.dt` (1e12: three years at 10,000 steps/s; a
/// 1e5-time-unit study at dt = 0.01 is 1e7), so that `dt = 1e-300` is refused, not run for ever.
pub const MAX_STEPS: f64 = 1e12;

/// Most steps of the gel-only relaxation (`gel.relax_max_steps`; default 200,000): 1e7 is
/// fifty times the default, so `relax_max_steps = 9223372036854775807` is refused, not run
/// for ever.
pub const MAX_RELAX_STEPS: u64 = 10_000_000;

/// Smallest `gel.relax_tolerance` (default 1e-6): forces are sums of terms of order the
/// stiffness, whose rounding is about 1e-13 of them, so a smaller residual may never come.
pub const MIN_RELAX_TOLERANCE: f64 = 1e-12;

/// Most points of a sweep grid (`cheerios sweep --grid`).
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// `--jobs` may be at most this many times the machine's cores (`max_jobs`).
pub const JOBS_PER_CORE: usize = 4;

/// Longest `name`, in bytes (it becomes a folder name; file systems allow 255).
pub const MAX_NAME_BYTES: usize = 128;

/// Heap bytes per bead at the peak of building a simulation (the lattice and its bond list,
/// the padded bead store, the structured kernel's topology check), as measured by the
/// counting allocator of `tests/fuzz_input.rs` (197 on a 9.5k-bead gel), rounded up.
pub const BYTES_PER_BEAD: u64 = 256;

/// Heap bytes per cylinder (a Rapier body and collider, its friction model and per-step state).
pub const BYTES_PER_CYLINDER: u64 = 4096;

/// The most `--jobs` this machine accepts: `JOBS_PER_CORE` times its cores.
pub fn max_jobs() -> usize {
    JOBS_PER_CORE * crate::util::cores()
}

/// The machine's available memory in bytes (`MemAvailable` of `/proc/meminfo`), or `None`
/// where that cannot be read (then no memory check is made).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The lattice spacing the gel will be built at: L when pre-stressed, else the stress-free
/// rest length r0 (L where K is too soft to have one; the build reports that itself).
fn spacing(s: &Scenario) -> f64 {
    let g = &s.gel;
    if g.prestressed {
        g.bond_length
    } else {
        rest_length(g.stiffness, g.bond_length, g.bond_length).unwrap_or(g.bond_length)
    }
}

/// Beads of the gel `gel::lattice::build` would make, computed in floating point (so that
/// an absurd width gives a huge number, not an overflow) without building anything.
pub fn bead_count(s: &Scenario) -> f64 {
    let g = &s.gel;
    let a = spacing(s);
    let eps = 1e-9 * a;
    if s.is_3d() {
        // `gel::fcc`: layers a sqrt(2/3) apart, rows a sqrt(3)/2 apart in a layer, a along x.
        let count = |extent: f64, pitch: f64| ((extent + eps) / pitch).floor() + 1.0;
        let length = g.length.unwrap_or(0.0);
        return count(g.depth, a * (2.0f64 / 3.0).sqrt())
            * count(length, a * 3f64.sqrt() / 2.0)
            * count(g.width, a);
    }
    let row_pitch = match g.lattice {
        LatticeKind::Triangular => a * 3f64.sqrt() / 2.0,
        LatticeKind::Square => a,
    };
    let rows = ((g.depth + eps) / row_pitch).floor() + 1.0;
    if g.walls == Walls::Periodic {
        return rows * (g.width / a).round().max(1.0);
    }
    let even = ((g.width + eps) / a).floor() + 1.0;
    let odd = match g.lattice {
        LatticeKind::Triangular => ((g.width - a + eps) / a).floor() + 1.0,
        LatticeKind::Square => even,
    };
    (rows / 2.0).ceil() * even + (rows / 2.0).floor() * odd
}

/// What the gel terms' checks and memory estimates need of the scenario.
pub(crate) fn term_context(s: &Scenario) -> TermContext {
    let a = spacing(s);
    let area_per_bead = match s.gel.lattice {
        LatticeKind::Triangular => a * a * 3f64.sqrt() / 2.0,
        LatticeKind::Square => a * a,
    };
    TermContext { bond_length: s.gel.bond_length, area_per_bead }
}

/// The heap a simulation of this scenario needs at its peak, in bytes (an estimate from the
/// bead count and the measured costs above).
pub fn memory_estimate(s: &Scenario) -> f64 {
    let beads = bead_count(s);
    let cylinders = cylinder_count(s) as f64;
    let (terms, _) = s.gel.terms.memory_per_bead(&term_context(s));
    beads * (BYTES_PER_BEAD as f64 + terms) + cylinders * BYTES_PER_CYLINDER as f64
}

/// Cylinders the scenario asks for (the list's length, or `count`).
fn cylinder_count(s: &Scenario) -> usize {
    if s.is_3d() {
        return s.bodies.iter().fold(0usize, |n, e| n.saturating_add(e.count.unwrap_or(1)));
    }
    if s.cylinders.list.is_empty() {
        s.cylinders.count.unwrap_or(0)
    } else {
        s.cylinders.list.len()
    }
}

/// Human-readable bytes: `1.5 GB`.
pub fn format_bytes(b: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = b;
    for unit in UNITS {
        if v < 1000.0 {
            return format!("{v:.1} {unit}");
        }
        v /= 1000.0;
    }
    format!("{b:.3e} B")
}

/// The limits this scenario exceeds, each naming its field. Only needs the typed scenario
/// (nothing built); `validate` runs it first and stops there if it reports anything. Numbers
/// that are not finite are left to the range checks.
pub(super) fn problems(s: &Scenario) -> Vec<Problem> {
    let mut out = Vec::new();
    let mut fail = |field: &str, message: String| out.push(Problem { field: field.into(), message });
    count_problems(s, &mut fail);
    // The gel terms' own checks (their sizes among them: the cohesion cutoff).
    for p in s.gel.terms.check(&term_context(s)) {
        fail(&format!("gel.{}", p.key), p.message);
    }
    step_problems(s, &mut fail);
    bead_problems(s, &mut fail);
    if out.is_empty() {
        out.extend(memory_problem(s));
    }
    out
}

/// Cylinders and solver iterations over their limits.
fn count_problems(s: &Scenario, fail: &mut impl FnMut(&str, String)) {
    let c = &s.cylinders;
    if let Some(n) = c.count {
        if n > MAX_CYLINDERS && c.list.is_empty() {
            fail(
                "cylinders.count",
                format!("must be at most {MAX_CYLINDERS} (the limit of cylinders), got {n}"),
            );
        }
    }
    if c.list.len() > MAX_CYLINDERS {
        fail(
            "cylinders.list",
            format!("has {} entries, more than {MAX_CYLINDERS} (the limit of cylinders)", c.list.len()),
        );
    }
    let bodies = if s.is_3d() { cylinder_count(s) } else { 0 };
    if bodies > MAX_CYLINDERS {
        fail("bodies", format!("place {bodies} bodies, more than {MAX_CYLINDERS} (the limit of bodies)"));
    }
    if s.run.solver_iterations > MAX_SOLVER_ITERATIONS {
        fail(
            "run.solver_iterations",
            format!("must be at most {MAX_SOLVER_ITERATIONS}, got {}", s.run.solver_iterations),
        );
    }
}

/// Steps of the run and of the gel's relaxation over their limits.
fn step_problems(s: &Scenario, fail: &mut impl FnMut(&str, String)) {
    let (dt, duration) = (s.run.dt, s.run.duration);
    if dt.is_finite() && duration.is_finite() && dt > 0.0 && duration > 0.0 && duration / dt > MAX_STEPS {
        fail(
            "run.duration",
            format!(
                "run.duration / run.dt = {} / {} = {:.3e} steps, more than {MAX_STEPS:e} (the limit of steps)",
                number(duration),
                number(dt),
                duration / dt
            ),
        );
    }
    let g = &s.gel;
    if g.relax_max_steps > MAX_RELAX_STEPS {
        fail(
            "gel.relax_max_steps",
            format!(
                "must be at most {MAX_RELAX_STEPS:e} (the limit of relaxation steps), got {}",
                g.relax_max_steps
            ),
        );
    }
    if g.relax_tolerance.is_finite() && g.relax_tolerance > 0.0 && g.relax_tolerance < MIN_RELAX_TOLERANCE {
        fail(
            "gel.relax_tolerance",
            format!(
                "must be at least {MIN_RELAX_TOLERANCE:e} (below it rounding keeps the residual force from \
                 reaching it), got {}",
                number(g.relax_tolerance)
            ),
        );
    }
}

/// The gel's bead count over its limit, computed without building it.
fn bead_problems(s: &Scenario, fail: &mut impl FnMut(&str, String)) {
    let g = &s.gel;
    let sizes = [g.width, g.depth, g.bond_length, g.stiffness];
    if sizes.iter().all(|v| v.is_finite() && *v > 0.0) && g.width >= 4.0 * g.bond_length {
        let beads = bead_count(s);
        if beads.is_nan() || beads > MAX_BEADS as f64 {
            // Blame the dimension that holds the more beads, or the spacing when both hold
            // more than a gel of the limit could (4096 beads a side: a bond length far too short).
            let a = spacing(s);
            let side = (MAX_BEADS as f64).sqrt();
            let field = if g.width / a > side && g.depth / a > side {
                "gel.bond_length"
            } else if g.width / a >= g.depth / a {
                "gel.width"
            } else {
                "gel.depth"
            };
            fail(
                field,
                format!(
                    "the gel (width {}, depth {}, spacing {}) would have {beads:.3e} beads, more than \
                     {MAX_BEADS} (the limit of beads)",
                    number(g.width),
                    number(g.depth),
                    number(a)
                ),
            );
        }
    }
}

/// More memory needed than this machine has available, if so.
fn memory_problem(s: &Scenario) -> Option<Problem> {
    let available = available_memory()?;
    let need = memory_estimate(s);
    // Not finite: a size that is 0, infinite or NaN, which the range checks name.
    if !need.is_finite() || need <= available as f64 {
        return None;
    }
    // Blame the term that needs more memory per bead than the gel itself, if one does.
    let (terms, key) = s.gel.terms.memory_per_bead(&term_context(s));
    let field = if terms > BYTES_PER_BEAD as f64 { format!("gel.{key}") } else { "gel.width".into() };
    Some(Problem {
        field,
        message: format!(
            "this scenario needs about {} of memory ({:.3e} beads, {} cylinders), more than the {} this \
             machine has available",
            format_bytes(need),
            bead_count(s),
            cylinder_count(s),
            format_bytes(available as f64)
        ),
    })
}

/// Problems with `name`: it becomes the folder `runs/<name>/`, so it must be one plain path
/// component: 1 to `MAX_NAME_BYTES` characters from A-Z a-z 0-9 `_ - . + =`, not starting
/// with `.` or `-` (no hidden folders, no `.`/`..`, nothing a shell reads as an option).
pub fn name_problem(name: &str) -> Option<String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || "_-.+=".contains(c);
    if name.is_empty() {
        Some("must not be empty (it names the run folder runs/<name>/)".into())
    } else if name.len() > MAX_NAME_BYTES {
        Some(format!("must be at most {MAX_NAME_BYTES} characters, got {}", name.len()))
    } else if let Some(bad) = name.chars().find(|&c| !allowed(c)) {
        Some(format!(
            "{name:?} has the character {bad:?}: a name is one folder name of A-Z a-z 0-9 _ - . + = \
             (no path separators)"
        ))
    } else if name.starts_with('.') || name.starts_with('-') {
        Some(format!("{name:?} must not start with `.` or `-`"))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gel::lattice;

    /// The count made without building is the built lattice's, for every lattice and wall
    /// (the memory estimate and the bead limit rely on it), at widths that are not a whole
    /// number of spacings.
    #[test]
    fn bead_count_is_the_built_lattices() {
        for kind in [LatticeKind::Triangular, LatticeKind::Square] {
            for walls in [Walls::Pinned, Walls::Roller, Walls::Free, Walls::Periodic] {
                for (width, depth) in [(20.3, 7.7), (31.0, 12.0), (4.5, 2.0)] {
                    let mut s = Scenario::default();
                    (s.gel.lattice, s.gel.walls, s.gel.width, s.gel.depth) = (kind, walls, width, depth);
                    let built = lattice::build(kind, spacing(&s), width, depth, walls);
                    assert_eq!(
                        bead_count(&s),
                        built.pos.len() as f64,
                        "{kind:?} {walls:?} {width} x {depth}"
                    );
                }
            }
        }
    }

    #[test]
    fn names_are_one_plain_folder_name() {
        assert_eq!(name_problem("pair_K-500.v2+x=1"), None);
        for bad in ["", ".", "..", ".hidden", "-rf", "a/b", "/abs", "a\\b", "a b", "caf\u{e9}"] {
            assert!(name_problem(bad).is_some(), "{bad:?} accepted");
        }
        assert!(name_problem(&"a".repeat(MAX_NAME_BYTES + 1)).is_some());
    }
}
