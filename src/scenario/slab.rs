//! Three-dimensional scenarios (`dimensions = 3`; docs/model.md, "Three dimensions"): the
//! `[[bodies]]` entries with their `count`/`gap`/`row` shorthand, each body resolved, the
//! checks a 3D scenario needs beyond the gel's (a 2D scenario may not use the 3D keys, nor a
//! 3D one place cylinders), and its conversion into `SlabSimulationParams`.
//!
//! A 3D scenario keeps the 2D tables' meaning: `[gel]` with `length` (z) beside `width` (x) and
//! `depth` (the thickness), walls per axis (`walls` for both, `walls_x`/`walls_z` for one);
//! `[cylinders]` holds the properties every body shares (radius, density, g, mass,
//! sigma_factor, cutoff_factor, contact, height, release_time), which each `[[bodies]]` entry
//! may override; `[friction]` applies to every body, on its horizontal velocity.

use serde::{Deserialize, Serialize};

use super::{Scenario, Walls};
use crate::dynamics::{BodyParams, ContactParams, Dim3, Shape};
use crate::error::{InputError, Problem};
use crate::force::soft_contact::closest_points;
use crate::gel::LatticeKind;
use crate::pipeline::{Simulation, SlabSimulationParams};
use crate::util::number;
use rapier3d_f64::math::Vector;

/// A body's shape in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BodyShape {
    /// A sphere (a Rapier ball).
    #[default]
    Sphere,
    /// A rod (a Rapier capsule), `length` its axis between the caps' centres.
    Rod,
}

/// One `[[bodies]]` entry: a body, or `count` equal ones in a line (`row` per row: a grid);
/// unset properties come from `[cylinders]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BodyEntry {
    /// `sphere` or `rod`.
    #[serde(default)]
    pub shape: BodyShape,
    /// Centre x (of the line or grid, with `count`); default the slab's middle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    /// Centre z (of the line or grid); default the slab's middle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// Radius R.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A rod's length: its axis between the centres of its caps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// A rod's axis in the horizontal plane, degrees from x towards z.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle: f64,
    /// rho: the weight is rho g R^3 for a sphere, rho g R^2 length for a rod (eq. 6's rho g R^2
    /// per unit length), unless `weight` is set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Weight, given directly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Inertial mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Initial height of the centre above the relaxed surface; default 2R + 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Equal bodies this entry places (default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Edge-to-edge gap between neighbours of a line or grid; default `[cylinders].gap`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// Bodies per row along x: `count` bodies in rows of `row`, rows stacked along z (a
    /// square grid with `row` = sqrt(count)); default all in one row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row: Option<usize>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A body with every property resolved (entry `entry` of `[[bodies]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// The `[[bodies]]` entry it comes from.
    pub entry: usize,
    /// A rod's angle as the scenario gives it, in degrees.
    pub angle_degrees: f64,
    /// Its parameters.
    pub params: BodyParams,
}

impl Scenario {
    /// Whether this is a 3D scenario.
    pub fn is_3d(&self) -> bool {
        self.dimensions == 3
    }

    /// The slab's walls in x and z.
    pub fn slab_walls(&self) -> (Walls, Walls) {
        (self.gel.walls_x.unwrap_or(self.gel.walls), self.gel.walls_z.unwrap_or(self.gel.walls))
    }

    /// Every body of a 3D scenario, resolved, in entry order (a line or grid row by row, x
    /// fastest).
    pub fn body_specs(&self) -> Vec<BodySpec> {
        let c = &self.cylinders;
        let centre = (0.5 * self.gel.width, 0.5 * self.gel.length.unwrap_or(0.0));
        let mut out = Vec::new();
        for (k, e) in self.bodies.iter().enumerate() {
            let radius = e.radius.unwrap_or(c.radius);
            let length = match e.shape {
                BodyShape::Sphere => 0.0,
                BodyShape::Rod => e.length.unwrap_or(0.0),
            };
            let angle = e.angle.to_radians();
            let density = e.density.unwrap_or(c.density);
            let weight = e.weight.or(c.weight).unwrap_or(match e.shape {
                BodyShape::Sphere => density * c.g * radius.powi(3),
                BodyShape::Rod => density * c.g * radius * radius * length,
            });
            let sigma = c.sigma_factor * radius;
            let gap = e.gap.unwrap_or(c.gap);
            // Pitches: the body's extent along x and z, and the gap.
            let pitch_x = 2.0 * radius + length * angle.cos().abs() + gap;
            let pitch_z = 2.0 * radius + length * angle.sin().abs() + gap;
            let n = e.count.unwrap_or(1);
            let per_row = e.row.unwrap_or(n).clamp(1, n.max(1));
            let rows = n.div_ceil(per_row);
            let (x0, z0) = (e.x.unwrap_or(centre.0), e.z.unwrap_or(centre.1));
            for i in 0..n {
                let (col, row) = (i % per_row, i / per_row);
                let in_row = per_row.min(n - row * per_row);
                out.push(BodySpec {
                    entry: k,
                    angle_degrees: e.angle,
                    params: BodyParams {
                        shape: match e.shape {
                            BodyShape::Sphere => Shape::Sphere,
                            BodyShape::Rod => Shape::Rod { length },
                        },
                        x: x0 + pitch_x * (col as f64 - 0.5 * (in_row as f64 - 1.0)),
                        z: z0 + pitch_z * (row as f64 - 0.5 * (rows as f64 - 1.0)),
                        height: e.height.or(c.height).unwrap_or(2.0 * radius + 0.5),
                        angle,
                        radius,
                        weight,
                        mass: e.mass.unwrap_or(c.mass),
                        sigma,
                        cutoff: c.cutoff_factor * sigma,
                        friction: self.friction.friction(),
                    },
                });
            }
        }
        out
    }

    /// Every body of a 3D scenario as its own `[[bodies]]` entry, each property written out (the
    /// resolved scenario's).
    pub(super) fn resolved_bodies(&self) -> Vec<BodyEntry> {
        self.body_specs()
            .into_iter()
            .map(|b| {
                let (shape, length) = match b.params.shape {
                    Shape::Sphere => (BodyShape::Sphere, None),
                    Shape::Rod { length } => (BodyShape::Rod, Some(length)),
                };
                let p = b.params;
                BodyEntry {
                    shape,
                    x: Some(p.x),
                    z: Some(p.z),
                    radius: Some(p.radius),
                    length,
                    angle: b.angle_degrees,
                    density: None,
                    weight: Some(p.weight),
                    mass: Some(p.mass),
                    height: Some(p.height),
                    count: None,
                    gap: None,
                    row: None,
                }
            })
            .collect()
    }

    /// The engine's parameters of a 3D scenario (`Scenario::load` validated it).
    pub fn slab_params(&self) -> SlabSimulationParams {
        let base = self.gel_params();
        let (walls_x, walls_z) = self.slab_walls();
        let c = &self.cylinders;
        SlabSimulationParams {
            gel: crate::pipeline::GelParams { walls: walls_x, ..base },
            length: self.gel.length.unwrap_or(0.0),
            walls_z,
            bodies: self.body_specs().into_iter().map(|b| b.params).collect(),
            contact: ContactParams {
                model: c.contact,
                friction: c.contact_friction,
                soft_cutoff_factor: c.cutoff_factor,
                solver_iterations: self.run.solver_iterations,
            },
            dt: self.run.dt,
            release_time: c.release_time,
            cluster_gap: self.cluster_gap(),
            rest_speed: self.run.rest_speed,
        }
    }

    /// The 3D simulation of this scenario (`Simulation::new_3d`); a build error names the
    /// field it comes from.
    pub fn slab_simulation(&self) -> Result<Simulation<Dim3>, InputError> {
        if !self.is_3d() {
            return Err(self.invalid("dimensions", "a 2D scenario builds with Scenario::simulation".into()));
        }
        Simulation::new_3d(self.slab_params()).map_err(|e| self.build_error(e))
    }

    /// A one-problem `InputError` of this scenario.
    pub(super) fn invalid(&self, field: &str, message: String) -> InputError {
        InputError::Invalid {
            path: self.origin.clone(),
            problems: vec![Problem { field: field.into(), message }],
        }
    }
}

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

/// Every body on the slab, inside its walls; rods shorter than a period they lie along; no two
/// bodies overlapping (nearest images on periodic axes).
fn placement_problems(s: &Scenario, specs: &[BodySpec], out: &mut Vec<Problem>) {
    let (walls_x, walls_z) = s.slab_walls();
    let periodic = |w: Walls, extent: f64| (w == Walls::Periodic).then_some(extent);
    let periods = [periodic(walls_x, s.gel.width), periodic(walls_z, s.gel.length.unwrap_or(0.0))];
    let half_axis = |b: &BodyParams| match b.shape {
        Shape::Sphere => Vector::ZERO,
        Shape::Rod { length } => Vector::new(b.angle.cos(), 0.0, b.angle.sin()) * (0.5 * length),
    };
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
            if let Some(period) = period {
                if 2.0 * (reach + p.cutoff) >= period {
                    out.push(Problem {
                        field: field("length"),
                        message: format!(
                            "a rod on a slab periodic in {axis} must span less than the period less its cutoff \
                             on both ends: 2 (half length {:.3} + cutoff {:.3}) < {}",
                            reach,
                            p.cutoff,
                            number(period)
                        ),
                    });
                }
            }
        }
        for (j, other) in specs.iter().enumerate().take(i) {
            let q = &other.params;
            let mut d = Vector::new(q.x - p.x, 0.0, q.z - p.z);
            for (c, period) in [(&mut d.x, periods[0]), (&mut d.z, periods[1])] {
                if let Some(period) = period {
                    *c -= period * (*c / period).round();
                }
            }
            let (a, b2) = closest_points(u, d, half_axis(q));
            let distance = (b2 - a).length();
            if distance < p.radius + q.radius {
                out.push(Problem {
                    field: field("x"),
                    message: format!(
                        "body {i} overlaps body {j}: their axes are {distance:.3} apart, less than their radii's \
                         sum {}",
                        number(p.radius + q.radius)
                    ),
                });
            }
        }
    }
}
