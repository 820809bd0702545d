//! Range and geometry checks of a scenario; each problem names its field and what was expected.
//!
//! Physics that needs the built gel (a stable bond length, the time-step bound) is checked by
//! `SimulationBuilder`; `Scenario::simulation` names the field of its errors.

use super::limits::MASS_RANGE;
use super::{ContactModel, CylinderSpec, Scenario, Walls};
use crate::dynamics::friction::{FrictionContext, KeyProblem};
use crate::error::Problem;
use crate::util::{decimals, number, MAX_MAGNITUDE};

/// The range of `gel.bond_length` and of `cylinders.sigma_factor`: lengths and ratios of the
/// model, whose defaults are 1; outside it the gel's bead count or the wall's stiffness is
/// absurd, and the message would blame another field.
const LENGTH_RANGE: (f64, f64) = (1e-6, 1e6);

/// The range of `run.dt`: far below any unstable step is fine (the step limit refuses a run
/// too long), far above the largest stable one (about 0.02 by default) is a typo.
const DT_RANGE: (f64, f64) = (1e-12, 1e3);

struct Checker(Vec<Problem>);

impl Checker {
    fn fail(&mut self, field: &str, message: String) {
        self.0.push(Problem { field: field.to_string(), message });
    }
    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(field, format!("must be a finite number, got {}", number(v)));
            false
        }
    }
    fn positive(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v <= 0.0 {
            self.fail(field, format!("must be > 0, got {}", number(v)));
        }
    }
    fn non_negative(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v < 0.0 {
            self.fail(field, format!("must be >= 0, got {}", number(v)));
        }
    }
    /// `v` within 0..=MAX_MAGNITUDE (sign and finiteness are checked by the caller's check).
    fn not_huge(&mut self, field: &str, v: f64) {
        if v.is_finite() && v.abs() > MAX_MAGNITUDE {
            let m = format!(
                "must be at most {MAX_MAGNITUDE:e} (the largest physical parameter), got {}",
                number(v)
            );
            self.fail(field, m);
        }
    }
    /// `v` in `lo..=hi` when finite and positive (the sign is the caller's other check).
    fn within(&mut self, field: &str, v: f64, (lo, hi): (f64, f64), why: &str) {
        if v.is_finite() && v > 0.0 && !(lo..=hi).contains(&v) {
            let m = format!("must be from {lo:e} to {hi:e} ({why}), got {}", number(v));
            self.fail(field, m);
        }
    }
    fn at_least(&mut self, field: &str, v: f64, min: f64, why: &str) {
        if self.finite(field, v) && v < min {
            self.fail(field, format!("must be >= {} ({why}), got {}", number(min), number(v)));
        }
    }
}

pub(super) fn problems(s: &Scenario) -> Vec<Problem> {
    // Sizes first: the checks below build the cylinder list, which a huge count would allocate.
    let limits = super::limits::problems(s);
    if !limits.is_empty() {
        return limits;
    }
    let mut c = Checker(Vec::new());
    if let Some(message) = super::limits::name_problem(&s.name) {
        c.fail("name", message);
    }
    check_gel(s, &mut c);
    check_cylinders(s, &mut c);
    super::slab::dimension_problems(s, &mut c.0);
    if !c.0.is_empty() {
        return c.0; // geometry below needs sane numbers
    }
    if s.is_3d() {
        super::slab::slab_problems(s, &mut c.0);
        if c.0.is_empty() {
            check_run(s, &mut c);
        }
        return c.0;
    }
    check_geometry(s, &mut c);
    check_run(s, &mut c);
    if let Some(Err(message)) = s.unit_map() {
        let (field, message) = message.split_once(": ").unwrap_or(("units", &message));
        c.fail(field, message.to_string());
    }
    c.0
}

fn check_gel(s: &Scenario, c: &mut Checker) {
    let g = &s.gel;
    c.positive("gel.stiffness", g.stiffness);
    c.not_huge("gel.stiffness", g.stiffness);
    c.positive("gel.bond_length", g.bond_length);
    c.within("gel.bond_length", g.bond_length, LENGTH_RANGE, "in the model's lengths");
    c.non_negative("gel.damping", g.damping);
    c.not_huge("gel.damping", g.damping);
    c.positive("gel.bead_mass", g.bead_mass);
    c.within("gel.bead_mass", g.bead_mass, MASS_RANGE, "the bead's mass");
    if s.run.solver_iterations == 0 {
        c.fail("run.solver_iterations", "must be >= 1, got 0".into());
    }
    c.positive("gel.relax_tolerance", g.relax_tolerance);
    if g.stiffness > 0.0 && g.bond_length > 0.0 && g.stiffness.is_finite() {
        if g.width.is_finite() && g.width < 4.0 * g.bond_length {
            c.fail("gel.width", format!("must hold at least 4 bond lengths, got {}", number(g.width)));
        }
        if g.depth.is_finite() && g.depth < 2.0 * g.bond_length {
            c.fail("gel.depth", format!("must hold at least 3 rows of beads, got {}", number(g.depth)));
        }
    }
    c.positive("gel.width", g.width);
    c.positive("gel.depth", g.depth);
}

fn check_cylinders(s: &Scenario, c: &mut Checker) {
    let cy = &s.cylinders;
    c.positive("cylinders.radius", cy.radius);
    c.within("cylinders.radius", cy.radius, LENGTH_RANGE, "in the model's lengths");
    c.non_negative("cylinders.density", cy.density);
    c.not_huge("cylinders.density", cy.density);
    c.non_negative("cylinders.g", cy.g);
    c.not_huge("cylinders.g", cy.g);
    if let Some(w) = cy.weight {
        c.non_negative("cylinders.weight", w);
        c.not_huge("cylinders.weight", w);
    }
    c.within("cylinders.mass", cy.mass, MASS_RANGE, "the inertial mass");
    c.positive("cylinders.mass", cy.mass);
    c.positive("cylinders.sigma_factor", cy.sigma_factor);
    c.within("cylinders.sigma_factor", cy.sigma_factor, LENGTH_RANGE, "sigma in units of the radius");
    c.at_least("cylinders.cutoff_factor", cy.cutoff_factor, 1.0, "in units of sigma");
    c.within("cylinders.cutoff_factor", cy.cutoff_factor, LENGTH_RANGE, "in units of sigma");
    c.non_negative("cylinders.contact_friction", cy.contact_friction);
    if let Some(h) = cy.height {
        c.positive("cylinders.height", h);
    }
    c.non_negative("cylinders.release_time", cy.release_time);
    c.non_negative("cylinders.jitter", cy.jitter);
    c.finite("cylinders.gap", cy.gap);
    for (i, e) in cy.list.iter().enumerate() {
        let f = |name: &str| format!("cylinders.list[{i}].{name}");
        c.finite(&f("x"), e.x);
        let optional = [("radius", e.radius, true), ("height", e.height, true), ("mass", e.mass, true)];
        for (name, v, strict) in
            optional.into_iter().chain([("density", e.density, false), ("weight", e.weight, false)])
        {
            match v {
                Some(v) if strict => c.positive(&f(name), v),
                Some(v) => c.non_negative(&f(name), v),
                None => {}
            }
            if let Some(v) = v {
                c.not_huge(&f(name), v);
            }
        }
    }
}

fn check_run(s: &Scenario, c: &mut Checker) {
    let r = &s.run;
    c.positive("run.dt", r.dt);
    let before = c.0.len();
    c.within("run.dt", r.dt, DT_RANGE, "the time step");
    if c.0.len() > before {
        return; // the checks below are against dt
    }
    c.positive("run.duration", r.duration);
    if let Some(v) = r.cluster_gap {
        c.non_negative("run.cluster_gap", v);
    }
    c.positive("run.rest_speed", r.rest_speed);
    check_friction(s, c);
    if r.dt > 0.0 {
        c.at_least("output.interval", s.output.interval, r.dt, "at least one step");
        // An interval past the step limit is no interval (1e300 would write t = 0 and the end
        // only, silently); one longer than the run is allowed (rows at t = 0 and the end:
        // short test runs of long-interval scenarios rely on it).
        let max_interval = super::limits::MAX_STEPS * r.dt;
        if s.output.interval.is_finite() && s.output.interval > max_interval {
            c.fail(
                "output.interval",
                format!(
                    "must be at most {} (run.dt times the limit of steps, {:e}), got {}",
                    number(max_interval),
                    super::limits::MAX_STEPS,
                    number(s.output.interval)
                ),
            );
        }
        for (key, message) in s.output.problems(r.dt) {
            c.fail(&format!("output.{key}"), message);
        }
    }
}

fn check_geometry(s: &Scenario, c: &mut Checker) {
    let specs = s.cylinder_specs();
    let from_list = !s.cylinders.list.is_empty();
    let field = |i: usize, name: &str| {
        if from_list {
            format!("cylinders.list[{i}].{name}")
        } else if name == "x" {
            "cylinders.gap".to_string()
        } else {
            format!("cylinders.{name}")
        }
    };
    if specs.is_empty() {
        c.fail(
            "cylinders.count",
            "no cylinders: give cylinders.count >= 1 or a non-empty [[cylinders.list]]".into(),
        );
        return;
    }
    let w = s.gel.width;
    let periodic = s.gel.walls == Walls::Periodic;
    let mut outside = Reported::default();
    let mut sunk = Reported::default();
    for (i, sp) in specs.iter().enumerate() {
        let inside = if periodic {
            (0.0..w).contains(&sp.x)
        } else {
            sp.x - sp.radius >= 0.0 && sp.x + sp.radius <= w
        };
        if !inside {
            let at = if from_list { field(i, "x") } else { outside_cause(s, i) };
            let at = if 2.0 * sp.radius > w { field(i, "radius") } else { at };
            outside.add(at, || {
                format!("cylinder {i} at x = {} (radius {})", decimals(sp.x, 4), number(sp.radius))
            });
        }
        if sp.height < sp.radius {
            sunk.add(field(i, "height"), || {
                format!("cylinder {i} (height {}, radius {})", sp.height, sp.radius)
            });
        }
    }
    outside.report(c, &format!("lies outside the gel, which spans 0 <= x <= {w}"));
    sunk.report(c, "starts with its centre inside the gel: the height must be at least the radius");
    let mut overlapping = Reported::default();
    for_each_overlap(&specs, periodic.then_some(w), |i, j, d, contact| {
        overlapping.add_pair((i, j), || {
            let text = format!(
                "cylinders {i} and {j} (centres {} apart, radii sum to {})",
                decimals(d, 4),
                number(contact)
            );
            (field(j, "x"), text)
        });
    });
    overlapping.report(c, "overlap");
    check_contact_friction(s, specs.len(), c);
}

/// Contact friction needs Rapier contacts: with soft contact it would do nothing.
fn check_contact_friction(s: &Scenario, cylinders: usize, c: &mut Checker) {
    if s.cylinders.contact == ContactModel::Soft && cylinders > 1 && s.cylinders.contact_friction > 0.0 {
        c.fail(
            "cylinders.contact_friction",
            "has no effect with contact = \"soft\" (no Rapier contacts); set it to 0".into(),
        );
    }
}

/// The field to blame for cylinder `i` of a row (`cylinders.count`, no list) lying outside the
/// gel: the jitter when the row without it fits, the count when that many cylinders do not fit
/// side by side, else the gap.
fn outside_cause(s: &Scenario, i: usize) -> String {
    let cy = &s.cylinders;
    let w = s.gel.width;
    if cy.jitter > 0.0 {
        let mut plain = s.clone();
        plain.cylinders.jitter = 0.0;
        let fits =
            plain.cylinder_specs().get(i).is_some_and(|sp| sp.x - sp.radius >= 0.0 && sp.x + sp.radius <= w);
        if fits {
            return "cylinders.jitter".into();
        }
    }
    if cy.count.unwrap_or(1) as f64 * 2.0 * cy.radius > w {
        return "cylinders.count".into();
    }
    "cylinders.gap".into()
}

/// Instances of one geometry problem: the first few are described, the rest counted, so that
/// 10,000 overlapping cylinders give one line, not 50 million.
#[derive(Default)]
struct Reported {
    field: Option<String>,
    examples: Vec<String>,
    count: usize,
    /// For pairs met in no particular order: the smallest (i, j) kept, with field and text.
    pairs: Vec<((usize, usize), String, String)>,
}

impl Reported {
    const EXAMPLES: usize = 3;

    fn add(&mut self, field: String, describe: impl FnOnce() -> String) {
        self.count += 1;
        if self.examples.len() < Self::EXAMPLES {
            self.examples.push(describe());
        }
        self.field.get_or_insert(field);
    }

    /// Like `add`, for pairs met in any order: the examples are the first pairs in (i, j)
    /// order, so the message does not depend on the order of the search.
    fn add_pair(&mut self, pair: (usize, usize), describe: impl FnOnce() -> (String, String)) {
        self.count += 1;
        if self.pairs.len() < Self::EXAMPLES || pair < self.pairs[Self::EXAMPLES - 1].0 {
            let (field, text) = describe();
            self.pairs.push((pair, field, text));
            self.pairs.sort_by_key(|p| p.0);
            self.pairs.truncate(Self::EXAMPLES);
        }
    }

    fn report(mut self, c: &mut Checker, what: &str) {
        if !self.pairs.is_empty() {
            self.field = Some(self.pairs[0].1.clone());
            self.examples = self.pairs.iter().map(|p| p.2.clone()).collect();
        }
        let Some(field) = self.field else { return };
        let more = self.count - self.examples.len();
        let tail = if more > 0 { format!(" and {more} more") } else { String::new() };
        let examples = self.examples.join("; ");
        if self.count == 1 {
            c.fail(&field, format!("{examples}: {what}"));
        } else {
            c.fail(&field, format!("{} cases: {examples}{tail}: {what}", self.count));
        }
    }
}

/// Calls `found(i, j, centre distance, radii sum)` once for every overlapping pair (i < j;
/// in no particular order), by a sweep over the cylinders sorted by x: only pairs closer in x
/// than twice the largest radius are compared, so the check is O(n log n) plus the number of
/// near pairs, and nothing is stored per pair. On a periodic gel of period `period`, the
/// cylinders near x = 0 are also compared as copies shifted by it.
fn for_each_overlap(
    specs: &[CylinderSpec],
    period: Option<f64>,
    mut found: impl FnMut(usize, usize, f64, f64),
) {
    let reach = 2.0 * specs.iter().map(|s| s.radius).fold(0.0, f64::max);
    let mut order: Vec<(f64, usize)> = specs.iter().enumerate().map(|(i, s)| (s.x, i)).collect();
    if let Some(p) = period {
        order.extend(specs.iter().enumerate().filter(|(_, s)| s.x < reach).map(|(i, s)| (s.x + p, i)));
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (k, &(xa, a)) in order.iter().enumerate() {
        for &(xb, b) in order[k + 1..].iter().take_while(|(xb, _)| xb - xa < reach) {
            if a == b {
                continue;
            }
            let dx = xb - xa;
            // A pair is met once directly and, near the seam, once more through a copy: count
            // it only where dx is its minimum image.
            if let Some(p) = period {
                let direct = (specs[a].x - specs[b].x).abs();
                if dx > direct.min(p - direct) + 1e-12 * p {
                    continue;
                }
            }
            let (i, j) = (a.min(b), a.max(b));
            let dy = specs[j].height - specs[i].height;
            let d2 = dx * dx + dy * dy;
            let contact = specs[i].radius + specs[j].radius;
            if d2 < (contact - 1e-9).powi(2) {
                found(i, j, d2.sqrt(), contact);
            }
        }
    }
}

/// The `[friction]` table, then each cylinder's own table (named by its list entry), each
/// checked against that cylinder's mass, inertia and the time step: every model's keys are
/// range-checked, the selected model's stability too. A 3D scenario's bodies are checked by
/// `check_friction_3d` instead.
fn check_friction(s: &Scenario, c: &mut Checker) {
    if s.is_3d() {
        check_friction_3d(s, c);
        return;
    }
    let cy = &s.cylinders;
    let ctx = |mass: f64, radius: f64| friction_context(s, mass, radius);
    // [friction] itself, against the default cylinder (every cylinder reads it unless it has
    // its own table).
    report_friction(c, "friction", s.friction.check(&ctx(cy.mass, cy.radius)), "");
    for (i, e) in cy.list.iter().enumerate() {
        let (mass, radius) = (e.mass.unwrap_or(cy.mass), e.radius.unwrap_or(cy.radius));
        let ctx = ctx(mass, radius);
        let Some(patch) = &e.friction else {
            // It reads [friction] with a mass or radius of its own: a drag stable on the
            // default cylinder can be unstable on a lighter one.
            if e.mass.is_some() || e.radius.is_some() {
                let whose = format!(" (for cylinders.list[{i}], mass {})", number(mass));
                report_friction(c, "friction", s.friction.check(&ctx), &whose);
            }
            continue;
        };
        let table = format!("cylinders.list[{i}].friction");
        match s.friction.with(patch) {
            Ok(own) => report_friction(c, &table, own.check(&ctx), ""),
            Err(k) => report_friction(c, &table, vec![k], ""),
        }
    }
}

/// A 3D scenario's `[friction]`, against each `[[bodies]]` entry's own mass and radius (not
/// `[cylinders].mass`, which is only their default), lightest first: a key is reported once,
/// for the lightest entry it fails for, which is the binding one for the drags (zeta dt / m,
/// gamma's (1 + 2 sigma_factor^2) / m); `rolling` goes with the body's least moment of inertia
/// (a sphere's 2 m R^2 / 5, a rod's about its axis), so there it is an entry it fails for, not
/// necessarily the worst.
fn check_friction_3d(s: &Scenario, c: &mut Checker) {
    let mut entries: Vec<(usize, FrictionContext)> = Vec::new();
    for b in s.body_specs() {
        if entries.last().is_none_or(|e| e.0 != b.entry) {
            let ctx = friction_context(s, b.params.mass, b.params.radius);
            entries.push((b.entry, FrictionContext { inertia: b.params.least_inertia(), ..ctx }));
        }
    }
    entries.sort_by(|a, b| a.1.mass.total_cmp(&b.1.mass).then(a.1.radius.total_cmp(&b.1.radius)));
    for (entry, ctx) in entries {
        let whose = format!(" (for bodies[{entry}], mass {})", number(ctx.mass));
        report_friction(c, "friction", s.friction.check(&ctx), &whose);
    }
}

/// What a friction model's checks need of one 2D cylinder (a disk; a 3D body replaces the
/// inertia with its own).
fn friction_context(s: &Scenario, mass: f64, radius: f64) -> FrictionContext {
    FrictionContext::disk(mass, radius, s.cylinders.sigma_factor * radius, s.run.dt)
}

/// A friction table's problems under `table.<key>`, each field once, `whose` appended to the
/// message.
fn report_friction(c: &mut Checker, table: &str, problems: Vec<KeyProblem>, whose: &str) {
    for k in problems {
        let field = format!("{table}.{}", k.key);
        if !c.0.iter().any(|p| p.field == field) {
            c.fail(&field, format!("{}{whose}", k.message));
        }
    }
}
