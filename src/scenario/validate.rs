//! Range and geometry checks of a scenario; each problem names its field and what was expected.
//!
//! The time-step bound needs the built lattice and is checked in `Simulation::new`.

use super::{ContactModel, FrictionConfig, FrictionKind, Scenario, Walls};
use crate::error::Problem;
use crate::force::bond::rest_length;

struct Checker(Vec<Problem>);

impl Checker {
    fn fail(&mut self, field: &str, message: String) {
        self.0.push(Problem { field: field.to_string(), message });
    }
    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(field, format!("must be a finite number, got {v}"));
            false
        }
    }
    fn positive(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v <= 0.0 {
            self.fail(field, format!("must be > 0, got {v}"));
        }
    }
    fn non_negative(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v < 0.0 {
            self.fail(field, format!("must be >= 0, got {v}"));
        }
    }
    fn at_least(&mut self, field: &str, v: f64, min: f64, why: &str) {
        if self.finite(field, v) && v < min {
            self.fail(field, format!("must be >= {min} ({why}), got {v}"));
        }
    }
}

pub(super) fn problems(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker(Vec::new());
    let g = &s.gel;
    c.positive("gel.stiffness", g.stiffness);
    c.positive("gel.bond_length", g.bond_length);
    c.non_negative("gel.damping", g.damping);
    c.positive("gel.bead_mass", g.bead_mass);
    c.at_least("gel.cohesion_cutoff", g.cohesion_cutoff, 1.0, "in units of L, beyond the bond");
    c.finite("gel.gravity", g.gravity);
    c.positive("gel.relax_tolerance", g.relax_tolerance);
    if g.stiffness > 0.0 && g.bond_length > 0.0 && g.stiffness.is_finite() {
        if rest_length(g.stiffness, g.bond_length, g.bond_length).is_none() {
            c.fail(
                "gel.stiffness",
                format!(
                    "K = {} is too soft for L = {}: the -(L/r)^6 term then has no stable rest \
                     length and bonds collapse (K L^2 must exceed about 120)",
                    g.stiffness, g.bond_length
                ),
            );
        }
        if g.width.is_finite() && g.width < 4.0 * g.bond_length {
            c.fail("gel.width", format!("must hold at least 4 bond lengths, got {}", g.width));
        }
        if g.depth.is_finite() && g.depth < 2.0 * g.bond_length {
            c.fail("gel.depth", format!("must hold at least 3 rows of beads, got {}", g.depth));
        }
    }
    c.positive("gel.width", g.width);
    c.positive("gel.depth", g.depth);

    let cy = &s.cylinders;
    c.positive("cylinders.radius", cy.radius);
    c.non_negative("cylinders.density", cy.density);
    c.non_negative("cylinders.g", cy.g);
    if let Some(w) = cy.weight {
        c.non_negative("cylinders.weight", w);
    }
    c.positive("cylinders.mass", cy.mass);
    c.positive("cylinders.sigma_factor", cy.sigma_factor);
    c.at_least("cylinders.cutoff_factor", cy.cutoff_factor, 1.0, "in units of sigma");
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
        if let Some(v) = e.radius {
            c.positive(&f("radius"), v);
        }
        if let Some(v) = e.height {
            c.positive(&f("height"), v);
        }
        if let Some(v) = e.density {
            c.non_negative(&f("density"), v);
        }
        if let Some(v) = e.weight {
            c.non_negative(&f("weight"), v);
        }
        if let Some(v) = e.mass {
            c.positive(&f("mass"), v);
        }
    }
    if !c.0.is_empty() {
        return c.0; // geometry below needs sane numbers
    }
    check_geometry(s, &mut c);

    let r = &s.run;
    c.positive("run.dt", r.dt);
    c.positive("run.duration", r.duration);
    if let Some(v) = r.cluster_gap {
        c.non_negative("run.cluster_gap", v);
    }
    c.positive("run.rest_speed", r.rest_speed);
    if r.solver_iterations == 0 {
        c.fail("run.solver_iterations", "must be >= 1, got 0".into());
    }
    check_friction(s, &mut c);
    if r.dt > 0.0 {
        c.at_least("output.interval", s.output.interval, r.dt, "at least one step");
        if let Some(v) = s.output.frame_interval {
            c.at_least("output.frame_interval", v, r.dt, "at least one step");
        }
    }
    c.0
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
    for (i, sp) in specs.iter().enumerate() {
        let inside = if periodic {
            (0.0..w).contains(&sp.x)
        } else {
            sp.x - sp.radius >= 0.0 && sp.x + sp.radius <= w
        };
        if !inside {
            c.fail(
                &field(i, "x"),
                format!(
                    "cylinder {i} at x = {:.4} (radius {}) lies outside the gel, which spans \
                     0 <= x <= {w}",
                    sp.x, sp.radius
                ),
            );
        }
        if sp.height < sp.radius {
            c.fail(
                &field(i, "height"),
                format!(
                    "cylinder {i} starts with its centre {} above the surface, inside the gel: \
                     the height must be at least its radius {}",
                    sp.height, sp.radius
                ),
            );
        }
    }
    for i in 0..specs.len() {
        for j in i + 1..specs.len() {
            let mut dx = (specs[j].x - specs[i].x).abs();
            if periodic {
                dx = dx.min(w - dx);
            }
            let dy = (specs[j].height - specs[i].height).abs();
            let d = dx.hypot(dy);
            let contact = specs[i].radius + specs[j].radius;
            if d < contact - 1e-9 {
                c.fail(
                    &field(j, "x"),
                    format!("cylinders {i} and {j} overlap: centres {d:.4} apart, radii sum to {contact}"),
                );
            }
        }
    }
    if s.cylinders.contact == ContactModel::Soft && specs.len() > 1 && s.cylinders.contact_friction > 0.0 {
        c.fail(
            "cylinders.contact_friction",
            "has no effect with contact = \"soft\" (no Rapier contacts); set it to 0".into(),
        );
    }
}

/// The `[friction]` table, then each cylinder's own table (named by its list entry), each
/// checked against that cylinder's mass, inertia and the time step.
fn check_friction(s: &Scenario, c: &mut Checker) {
    let specs = s.cylinder_specs();
    let cy = &s.cylinders;
    check_friction_table(c, "friction", &s.friction, s, cy.mass, cy.radius);
    for (i, e) in cy.list.iter().enumerate() {
        if e.friction.is_some() {
            let spec = &specs[i];
            check_friction_table(
                c,
                &format!("cylinders.list[{i}].friction"),
                &spec.friction,
                s,
                spec.mass,
                spec.radius,
            );
        }
    }
}

fn check_friction_table(
    c: &mut Checker,
    table: &str,
    f: &FrictionConfig,
    s: &Scenario,
    mass: f64,
    radius: f64,
) {
    let field = |name: &str| format!("{table}.{name}");
    c.non_negative(&field("zeta"), f.zeta);
    c.non_negative(&field("mu_static"), f.mu_static);
    c.non_negative(&field("mu_kinetic"), f.mu_kinetic);
    c.positive(&field("stribeck_speed"), f.stribeck_speed);
    c.non_negative(&field("power_coefficient"), f.power_coefficient);
    c.non_negative(&field("exponent"), f.exponent);
    c.non_negative(&field("gamma"), f.gamma);
    c.non_negative(&field("rolling"), f.rolling);
    if f.mu_kinetic.is_finite() && f.mu_static.is_finite() && f.mu_kinetic > f.mu_static {
        c.fail(
            &field("mu_kinetic"),
            format!(
                "must not exceed {table}.mu_static = {} (kinetic friction is at most static), got {}",
                f.mu_static, f.mu_kinetic
            ),
        );
    }
    let dt = s.run.dt;
    if !(dt > 0.0 && dt.is_finite()) {
        return;
    }
    // Explicit drags are stable for rate * dt < 2 (rate = coefficient / inertia).
    let mut rate_check = |name: &str, coefficient: f64, per_inertia: f64, what: &str| {
        let rate = coefficient * per_inertia;
        if rate.is_finite() && rate * dt >= 2.0 {
            c.fail(
                &field(name),
                format!(
                    "{table}.{name} = {coefficient} is unstable with run.dt = {dt}: {what} must be < 2, \
                     so {name} < {:.4} (or dt < {:.5})",
                    2.0 / (per_inertia * dt),
                    2.0 / rate
                ),
            );
        }
    };
    let inertia = 0.5 * mass * radius * radius;
    if f.model != FrictionKind::Interface {
        rate_check("zeta", f.zeta, 1.0 / mass, "zeta dt / m");
    }
    if f.model == FrictionKind::Interface {
        // The load-weighted contact sits near r = sigma (5.96 for sigma = 6); the drag acts on the slip
        // v + omega r, whose inertia is 1/m + r^2/I, so sigma stands in for r.
        let sigma = s.cylinders.sigma_factor * radius;
        rate_check("gamma", f.gamma, 1.0 / mass + sigma * sigma / inertia, "gamma dt (1/m + sigma^2/I)");
    }
    rate_check("rolling", f.rolling, 1.0 / inertia, "rolling dt / I (I = m R^2 / 2)");
}
