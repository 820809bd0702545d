//! The checks of a three-dimensional scenario (`dimensions = 3`; docs/model.md, "Three
//! dimensions"; its schema is `schema`'s `BodyEntry` and the `[gel]` keys `length`,
//! `walls_x`, `walls_z`): a 2D scenario may not use the 3D keys, nor a 3D one place
//! cylinders; every body's numbers in range, every body on the slab, no two overlapping, a
//! rod shorter than a period it lies along.

use super::schema::{BodyEntry, BodyShape, BodySpec};
use super::{Scenario, Walls};
use crate::compute::body_gap;
use crate::dynamics::{BodyParams, Shape};
use crate::error::Problem;
use crate::force::Body;
use crate::gel::LatticeKind;
use crate::util::number;
use rapier3d_f64::math::Vector;

/// What a scenario's dimension allows: the 3D keys only in 3D, cylinders only in 2D.
pub(super) fn dimension_problems(s: &Scenario, out: &mut Vec<Problem>) {
    let mut fail = |field: &str, message: String| out.push(Problem { field: field.into(), message });
    match s.dimensions {
        2 => {
            let only_3d = [
                ("gel.length", s.gel.length.is_some()),
                ("gel.walls_x", s.gel.walls_x.is_some()),
                ("gel.walls_z", s.gel.walls_z.is_some()),
                ("bodies", !s.bodies.is_empty()),
            ];
            for (field, set) in only_3d {
                if set {
                    fail(field, "is a key of 3D scenarios: set dimensions = 3 (or remove it)".into());
                }
            }
        }
        3 => {
            if s.cylinders.count.is_some() || !s.cylinders.list.is_empty() {
                fail(
                    "cylinders.count",
                    "a 3D scenario places its bodies in [[bodies]]; [cylinders] holds only their shared \
                     properties"
                        .into(),
                );
            }
            if s.gel.lattice != LatticeKind::Triangular || s.gel.prestressed {
                fail(
                    "gel.lattice",
                    "a 3D slab is FCC with close-packed (triangular) layers, built stress-free: lattice = \
                     \"triangular\", prestressed = false"
                        .into(),
                );
            }
            if s.bodies.is_empty() {
                fail("bodies", "a 3D scenario needs at least one [[bodies]] entry".into());
            }
            for file in s.output.unsupported_3d() {
                fail("output", format!("{file} has no 3D form yet: turn it off in a 3D scenario"));
            }
        }
        d => fail("dimensions", format!("must be 2 or 3, got {d}")),
    }
}

/// The checks of a 3D scenario's slab and bodies (after the gel's own): every number in
/// range, every body on the slab, no two overlapping, a rod shorter than a period it lies
/// along (with its cutoff on both ends, so the coupling sees one image of it).
pub(super) fn slab_problems(s: &Scenario, out: &mut Vec<Problem>) {
    let mut fail = |field: String, message: String| out.push(Problem { field, message });
    let length = s.gel.length.unwrap_or(f64::NAN);
    if !(length.is_finite() && length >= 4.0 * s.gel.bond_length) {
        fail(
            "gel.length".into(),
            format!("must be a finite length of at least 4 bond lengths, got {}", number(length)),
        );
        return;
    }
    for (k, e) in s.bodies.iter().enumerate() {
        entry_problems(k, e, &mut fail);
    }
    if !out.is_empty() {
        return;
    }
    let specs = s.body_specs();
    if specs.len() > super::limits::MAX_CYLINDERS {
        out.push(Problem {
            field: "bodies".into(),
            message: format!(
                "places {} bodies, at most {} are allowed",
                specs.len(),
                super::limits::MAX_CYLINDERS
            ),
        });
        return;
    }
    placement_problems(s, &specs, out);
}

/// One `[[bodies]]` entry's own numbers: each finite and in range, its keys its shape's.
fn entry_problems(k: usize, e: &BodyEntry, fail: &mut impl FnMut(String, String)) {
    let f = |key: &str| format!("bodies[{k}].{key}");
    let strict = [("radius", e.radius), ("length", e.length), ("mass", e.mass), ("height", e.height)];
    let loose = [("density", e.density), ("weight", e.weight), ("gap", e.gap)];
    for ((key, v), zero_ok) in
        strict.into_iter().map(|p| (p, false)).chain(loose.into_iter().map(|p| (p, true)))
    {
        let Some(v) = v else { continue };
        if !(v.is_finite() && (v > 0.0 || zero_ok && v == 0.0)) {
            fail(
                f(key),
                format!(
                    "must be a finite number {}, got {}",
                    if zero_ok { ">= 0" } else { "> 0" },
                    number(v)
                ),
            );
        }
    }
    // The range of `cylinders.mass`: a mass near 0 would make the time-step bound (the
    // coupling's turn / m) vanish and the message blame run.dt.
    let (lo, hi) = super::limits::MASS_RANGE;
    if let Some(m) = e.mass.filter(|m| m.is_finite() && *m > 0.0 && !(lo..=hi).contains(m)) {
        fail(f("mass"), format!("must be from {lo:e} to {hi:e} (the inertial mass), got {}", number(m)));
    }
    match (e.shape, e.length) {
        (BodyShape::Rod, None) => fail(f("length"), "a rod needs its length (> 0)".into()),
        (BodyShape::Sphere, Some(_)) => fail(f("length"), "is a rod's key: set shape = \"rod\"".into()),
        _ => {}
    }
    if e.count == Some(0) || e.row == Some(0) {
        fail(f(if e.count == Some(0) { "count" } else { "row" }), "must be >= 1, got 0".into());
    }
    for (key, v) in [("x", e.x), ("z", e.z), ("angle", Some(e.angle))] {
        if v.is_some_and(|v| !v.is_finite()) {
            fail(f(key), format!("must be a finite number, got {}", number(v.unwrap())));
        }
    }
}

/// Every body on the slab, inside its walls; rods shorter than a period they lie along; then
/// the overlaps.
fn placement_problems(s: &Scenario, specs: &[BodySpec], out: &mut Vec<Problem>) {
    let (walls_x, walls_z) = s.slab_walls();
    let periodic = |w: Walls, extent: f64| (w == Walls::Periodic).then_some(extent);
    let periods = [periodic(walls_x, s.gel.width), periodic(walls_z, s.gel.length.unwrap_or(0.0))];
    for (i, b) in specs.iter().enumerate() {
        let p = &b.params;
        let field = |key: &str| format!("bodies[{}].{key}", b.entry);
        let u = half_axis(p);
        for (axis, (centre, reach, extent, period)) in [
            ("x", (p.x, u.x.abs(), s.gel.width, periods[0])),
            ("z", (p.z, u.z.abs(), s.gel.length.unwrap_or(0.0), periods[1])),
        ] {
            if !(centre - reach - p.radius >= 0.0 && centre + reach + p.radius <= extent) && period.is_none()
            {
                out.push(Problem {
                    field: field(axis),
                    message: format!(
                        "body {i} ({}) reaches {:.3} to {:.3} along {axis}, off the slab's 0 to {}",
                        number(centre),
                        centre - reach - p.radius,
                        centre + reach + p.radius,
                        number(extent)
                    ),
                });
            }
            // One problem per entry: the bodies of a `count` entry share it.
            let reported = |out: &Vec<Problem>, key: &str| out.iter().any(|o| o.field == field(key));
            if let Some(period) = period {
                let (key, what) = match p.shape {
                    Shape::Sphere => ("radius", format!("a sphere's coupling reach, 2 × cutoff {:.3}", p.cutoff)),
                    Shape::Rod { .. } => (
                        "length",
                        format!("a rod's span with its coupling reach, 2 × (half length {reach:.3} + cutoff {:.3})", p.cutoff),
                    ),
                };
                if 2.0 * (reach + p.cutoff) >= period && !reported(out, key) {
                    out.push(Problem {
                        field: field(key),
                        message: format!(
                            "on a slab periodic in {axis} (period {}), {what}, must be less than the period \
                             (make the period longer or the body smaller)",
                            number(period)
                        ),
                    });
                }
            }
        }
    }
    overlap_problems(specs, periods, out);
}

/// A rod's axis from its centre to one end (zero for a sphere).
fn half_axis(b: &BodyParams) -> Vector {
    match b.shape {
        Shape::Sphere => Vector::ZERO,
        Shape::Rod { length } => Vector::new(b.angle.cos(), 0.0, b.angle.sin()) * (0.5 * length),
    }
}

/// No two bodies closer than their radii's sum: the closest points of their axes, by the
/// nearest image across periodic walls.
fn overlap_problems(specs: &[BodySpec], periods: [Option<f64>; 2], out: &mut Vec<Problem>) {
    let axis = |p: &BodyParams| Body {
        pos: Vector::new(p.x, 0.0, p.z),
        half_axis: half_axis(p),
        radius: p.radius,
        mass: p.mass,
        weight: p.weight,
        sigma: p.radius,
        cutoff: p.radius,
    };
    for (i, b) in specs.iter().enumerate() {
        let p = &b.params;
        for (j, other) in specs.iter().enumerate().take(i) {
            let q = &other.params;
            let gap = body_gap(&axis(p), &axis(q), periods);
            if gap < 0.0 {
                out.push(Problem {
                    field: format!("bodies[{}].x", b.entry),
                    message: format!(
                        "body {i} overlaps body {j}: their axes are {:.3} apart, less than their radii's sum {}",
                        gap + p.radius + q.radius,
                        number(p.radius + q.radius)
                    ),
                });
            }
        }
    }
}
