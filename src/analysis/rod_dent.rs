//! A lone rod's dent as a field, and the torque it predicts on a neighbour (docs/analysis-3d.md,
//! "Two rods"): the top layer's heights around a lone rod, held in the rod's own frame, give
//! the surface's slope near any rod of the same gel in any pose. A heavy rod lying across a
//! neighbour's dent is pushed down its slope, W / L per unit length (the Cheerios argument,
//! the two dents superposed); that push integrated along its axis is the predicted
//! horizontal force and vertical torque.

use std::path::Path;

use nalgebra::{SMatrix, SVector};

use serde::Serialize;

use super::profile::{CONTACT_FRACTION, END_FRACTION};
use super::radial::{exponential, rings, LawFit, Ring};
use super::slab_data::{axis, read_heights, SlabData, SlabRow};
use super::AnalysisError;
use crate::force::coupling::wall_energy;
use crate::io::format::HeightRow;
use crate::io::BodySummary;

/// Radius of the disc of top-layer beads a slope is fitted over: two and a half bead spacings
/// of the triangular top layer, about 22 beads, enough for a cubic's ten coefficients with
/// the lattice's hollows and crests averaged, over about one decay length of a dent (1.6-2.4
/// on the bundled gels).
pub const FIT_RADIUS: f64 = 2.5;

/// Fewest beads a slope is fitted from (a cubic has ten unknowns; the disc holds ~22).
const FIT_MIN_BEADS: usize = 16;

/// Points along the axis the push is integrated over (trapezoidal rule, 0.25 apart on a rod
/// 12 long: the slope varies over a decay length, ~8 points per length).
const AXIS_POINTS: usize = 49;

/// A lone rod's dent: the top layer's heights around it in its own frame.
#[derive(Debug, Clone)]
pub struct RodDent {
    /// (along the axis, across it towards +z at heading 0, height) of each top-layer bead,
    /// from the rod's centre at the nearest image.
    samples: Vec<[f64; 3]>,
}

/// The rod `rod`'s heading in the plane, radians from x towards z (unfolded).
fn heading(rod: &SlabRow) -> f64 {
    let [ax, _, az] = axis(rod);
    az.atan2(ax)
}

/// The horizontal offset (dx, dz) of `(x, z)` from `(cx, cz)` at the nearest image.
fn offset(x: f64, z: f64, cx: f64, cz: f64, periods: [Option<f64>; 2]) -> [f64; 2] {
    let image = |d: f64, p: Option<f64>| p.map_or(d, |p| d - p * (d / p).round());
    [image(x - cx, periods[0]), image(z - cz, periods[1])]
}

/// `v` turned by `angle` radians in the x-z plane (x towards z).
fn turned(v: [f64; 2], angle: f64) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

impl RodDent {
    /// The dent of the top layer `top` around the rod `rod` (one frame of a run with the
    /// periods `periods`).
    pub fn new(top: &[HeightRow], rod: &SlabRow, periods: [Option<f64>; 2]) -> RodDent {
        let h = heading(rod);
        let samples = top
            .iter()
            .map(|b| {
                let [a, c] = turned(offset(b.x, b.z, rod.x, rod.z, periods), -h);
                [a, c, b.height]
            })
            .collect();
        RodDent { samples }
    }

    /// The slope (d height / d along, d height / d across) at the point of the least-squares
    /// cubic surface through the beads within `FIT_RADIUS` of it, in the rod's frame (a cubic:
    /// the slope of a plane or a quadratic fitted over a disc of radius rho is off by rho^2 / 18
    /// times the third derivative, 5-10 % of a dent's slope at these radii); `None` where too
    /// few beads lie (past the sampled slab).
    pub fn slope(&self, along: f64, across: f64) -> Option<[f64; 2]> {
        let mut normal = SMatrix::<f64, 10, 10>::zeros();
        let mut rhs = SVector::<f64, 10>::zeros();
        let mut beads = 0;
        for s in &self.samples {
            let (dx, dz) = (s[0] - along, s[1] - across);
            if dx.hypot(dz) > FIT_RADIUS {
                continue;
            }
            // h = c + gx dx + gz dz + the second- and third-order monomials, lengths scaled
            // by the radius so that the normal equations are well conditioned.
            let (u, v) = (dx / FIT_RADIUS, dz / FIT_RADIUS);
            let basis = SVector::<f64, 10>::from([
                1.0,
                u,
                v,
                u * u,
                u * v,
                v * v,
                u * u * u,
                u * u * v,
                u * v * v,
                v * v * v,
            ]);
            normal += basis * basis.transpose();
            rhs += basis * s[2];
            beads += 1;
        }
        if beads < FIT_MIN_BEADS {
            return None;
        }
        let fit = normal.cholesky()?.solve(&rhs);
        Some([fit[1] / FIT_RADIUS, fit[2] / FIT_RADIUS])
    }

    /// The slope of this dent laid at the pose of `source` (a rod of the same gel), at the
    /// world point (x, z), in world axes (d/dx, d/dz).
    pub fn slope_at(&self, source: &SlabRow, x: f64, z: f64, periods: [Option<f64>; 2]) -> Option<[f64; 2]> {
        let h = heading(source);
        let [a, c] = turned(offset(x, z, source.x, source.z, periods), -h);
        self.slope(a, c).map(|g| turned(g, h))
    }
}

/// The push the dent laid at `source` gives the rod `target` (weight `weight`, axis `length`):
/// the horizontal force `-weight/length * slope` per unit length integrated along the
/// target's axis, and its vertical torque about the target's centre (`(r x f)_y = r_z f_x -
/// r_x f_z`, the sign of bodies.csv's `ty_field`). `None` where the axis leaves the dent's
/// sampled slab.
pub fn push(
    dent: &RodDent,
    source: &SlabRow,
    target: &SlabRow,
    weight: f64,
    length: f64,
    periods: [Option<f64>; 2],
) -> Option<([f64; 2], f64)> {
    let e = {
        let h = heading(target);
        [h.cos(), h.sin()]
    };
    let step = length / (AXIS_POINTS - 1) as f64;
    let (mut force, mut torque) = ([0.0; 2], 0.0);
    for k in 0..AXIS_POINTS {
        let s = -0.5 * length + k as f64 * step;
        let g = dent.slope_at(source, target.x + s * e[0], target.z + s * e[1], periods)?;
        let w = if k == 0 || k == AXIS_POINTS - 1 { 0.5 * step } else { step };
        let f = [-weight / length * g[0] * w, -weight / length * g[1] * w];
        force = [force[0] + f[0], force[1] + f[1]];
        torque += s * e[1] * f[0] - s * e[0] * f[1];
    }
    Some((force, torque))
}

/// The dent across a lone rod's middle (docs/analysis-3d.md, "A lone rod's dent"): the
/// top-layer beads within a quarter of its axis length of its centre along the axis, binned by
/// their distance from the axis, and the cylinder's exponential fitted outside the contact
/// zone, as a lone sphere's rings are (`analysis::radial`), to compare the two on one gel.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RodProfile {
    /// Output time (the last).
    pub time: f64,
    /// The middle taken: |along| <= this.
    pub middle: f64,
    /// Width of the bins (half the lattice spacing).
    pub bin_width: f64,
    /// The bins, `r` the mean distance from the axis.
    pub bins: Vec<Ring>,
    /// The contact zone's half width: the farthest bead the rod pushes on with more than
    /// `CONTACT_FRACTION` of the largest push.
    pub contact_half_width: f64,
    /// [first, last] distance fitted (`END_FRACTION` of half the slab's shorter side).
    pub window: [f64; 2],
    /// xi = -A exp(-d / Lc) over the window.
    pub exponential: LawFit,
    /// Minus the innermost bin's height.
    pub settling_depth: f64,
}

/// The dent across the rod `rod` (`body` its summary) in the top layer `top`.
pub fn rod_profile(
    top: &[HeightRow],
    rod: &SlabRow,
    body: &BodySummary,
    periods: [Option<f64>; 2],
    spacing: f64,
) -> Result<RodProfile, String> {
    let h = heading(rod);
    let middle = 0.25 * body.length;
    let mut near: Vec<&HeightRow> = Vec::new();
    let (mut d, mut push) = (Vec::new(), Vec::new());
    for b in top {
        let [a, c] = turned(offset(b.x, b.z, rod.x, rod.z, periods), -h);
        if a.abs() <= middle {
            near.push(b);
            d.push(c.abs());
            push.push(wall_energy(body.sigma, f64::INFINITY, c.hypot(b.y - rod.y)).1);
        }
    }
    let max_push = push.iter().copied().fold(0.0, f64::max);
    if max_push <= 0.0 {
        return Err("no top-layer bead feels the rod: it is not on the slab".into());
    }
    let contact = d
        .iter()
        .zip(&push)
        .filter(|(_, &f)| f > CONTACT_FRACTION * max_push)
        .map(|(&d, _)| d)
        .fold(0.0, f64::max);
    let extent = |f: fn(&HeightRow) -> f64| {
        let (lo, hi) =
            top.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), v| (l.min(v), u.max(v)));
        hi - lo
    };
    let sides = [periods[0].unwrap_or(extent(|b| b.x)), periods[1].unwrap_or(extent(|b| b.z))];
    let end = END_FRACTION * 0.5 * sides[0].min(sides[1]);
    let bin_width = 0.5 * spacing;
    let bins = rings(&d, &near, bin_width);
    let (x, xi): (Vec<f64>, Vec<f64>) =
        bins.iter().filter(|g| g.r > contact && g.r <= end).map(|g| (g.r, g.height)).unzip();
    let exponential = exponential(&x, &xi).ok_or_else(|| {
        format!("too few bins between the contact zone (d <= {contact:.2}) and {end:.2} to fit: make the slab wider")
    })?;
    Ok(RodProfile {
        time: rod.t,
        middle,
        bin_width,
        window: [x[0], end],
        exponential,
        contact_half_width: contact,
        settling_depth: -bins.first().map_or(f64::NAN, |g| g.height),
        bins,
    })
}

/// A run of one rod, read as the reference of two rods on the same gel.
pub struct LoneRod {
    /// The run.
    pub data: SlabData,
    /// Its dent at the last output time.
    pub dent: RodDent,
    /// The dent across its middle.
    pub profile: Result<RodProfile, String>,
}

impl LoneRod {
    /// Reads the run folder `dir`, which must hold exactly one body, a rod.
    pub fn read(dir: &Path) -> Result<LoneRod, AnalysisError> {
        let data = SlabData::read(dir)?;
        let shapes: Vec<&str> = data.bodies().iter().map(|b| b.shape.as_str()).collect();
        if shapes != ["rod"] {
            return Err(AnalysisError::new(
                dir,
                &format!(
                    "holds {} ({}): a lone-rod reference needs exactly one rod",
                    shapes.len(),
                    shapes.join(", ")
                ),
            ));
        }
        let mut warnings = Vec::new();
        let heights = read_heights(dir, &mut warnings)?;
        let last = data.frames.last().expect("SlabData::read keeps one frame at least");
        let top = heights
            .iter()
            .rev()
            .find(|f| f.first().is_some_and(|h| (h.t - last.t).abs() <= 1e-9 * last.t.abs().max(1.0)))
            .ok_or_else(|| AnalysisError::new(dir, &format!("surface.csv has no frame at t = {}", last.t)))?;
        let dent = RodDent::new(top, &last.rows[0], data.periods());
        let profile =
            rod_profile(top, &last.rows[0], &data.bodies()[0], data.periods(), data.summary.lattice.spacing);
        Ok(LoneRod { data, dent, profile })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod_at(x: f64, z: f64, heading_deg: f64) -> SlabRow {
        // A turn about y by -heading (`dynamics::rigid3::lying_at`).
        let h = -0.5 * heading_deg.to_radians();
        SlabRow {
            t: 0.0,
            id: 0,
            x,
            y: 0.0,
            z,
            qw: h.cos(),
            qx: 0.0,
            qy: h.sin(),
            qz: 0.0,
            vx: 0.0,
            vy: 0.0,
            vz: 0.0,
            ty_field: 0.0,
            ty_friction: 0.0,
            cluster: 0,
        }
    }

    /// A triangular top layer (spacing 1) on a 40 x 40 square, heights from `f(x, z)`.
    fn layer(f: impl Fn(f64, f64) -> f64) -> Vec<HeightRow> {
        let mut out = Vec::new();
        for j in 0..46 {
            for i in 0..40 {
                let (x, z) = (i as f64 + 0.5 * (j % 2) as f64, j as f64 * 0.75f64.sqrt());
                out.push(HeightRow { t: 0.0, id: out.len(), x, z, y: 0.0, height: f(x, z) });
            }
        }
        out
    }

    /// A plane's slope is what a least-squares quadratic recovers exactly (to rounding, 1e-12),
    /// turned into the rod's frame and back: the dent laid at another pose is the same plane
    /// turned with it.
    #[test]
    fn a_planes_slope_is_recovered_in_any_pose() {
        let (gx, gz) = (0.03, -0.07);
        let top = layer(|x, z| gx * x + gz * z);
        let rod = rod_at(20.0, 20.0, 25.0);
        let dent = RodDent::new(&top, &rod, [None, None]);
        let g = dent.slope_at(&rod, 23.0, 17.5, [None, None]).unwrap();
        assert!((g[0] - gx).abs() < 1e-12 && (g[1] - gz).abs() < 1e-12, "{g:?}");
        // In the rod's frame: the along-axis slope is the gradient's projection on the axis.
        let h = 25f64.to_radians();
        let local = dent.slope(0.0, 0.0).unwrap();
        assert!((local[0] - (gx * h.cos() + gz * h.sin())).abs() < 1e-12, "{local:?}");
        // Laid at a pose turned by 40 degrees, the plane turns with it.
        let other = rod_at(10.0, 12.0, 65.0);
        let g2 = dent.slope_at(&other, 10.0, 12.0, [None, None]).unwrap();
        let want = turned([gx, gz], 40f64.to_radians());
        assert!((g2[0] - want[0]).abs() < 1e-12 && (g2[1] - want[1]).abs() < 1e-12, "{g2:?} {want:?}");
    }

    /// A curved field's fitted slope matches its analytic gradient to the cubic fit's
    /// truncation: for h = a exp(-r^2 / w^2), w = 4, the fifth-order terms left are of relative
    /// size (2.5 / 4)^4 ~ 0.15 times small coefficients, about 1 % of the largest slope at
    /// these points; 2 % bounds it (a plane's or a quadratic's fit misses by ~10 % here, which
    /// this test fails).
    #[test]
    fn a_smooth_fields_slope_matches_its_gradient() {
        let (a, w) = (-0.5, 4.0);
        let f = |x: f64, z: f64| a * (-((x - 20.0).powi(2) + (z - 20.0).powi(2)) / (w * w)).exp();
        let top = layer(f);
        let dent = RodDent::new(&top, &rod_at(20.0, 20.0, 0.0), [None, None]);
        let gmax = -a * (2.0f64).sqrt() / w * (-0.5f64).exp();
        for (x, z) in [(22.0, 20.0), (20.0, 23.0), (17.5, 18.0), (24.0, 21.5)] {
            let g = dent.slope(x - 20.0, z - 20.0).unwrap();
            let e = 1e-6;
            let fd = [(f(x + e, z) - f(x - e, z)) / (2.0 * e), (f(x, z + e) - f(x, z - e)) / (2.0 * e)];
            assert!(
                (g[0] - fd[0]).abs() < 0.02 * gmax && (g[1] - fd[1]).abs() < 0.02 * gmax,
                "{x},{z}: {g:?} {fd:?}"
            );
        }
        assert!(dent.slope(30.0, 0.0).is_none(), "past the slab there are no beads");
    }

    /// A dent h = -A exp(-d / Lc) across a rod (d the distance from its axis, the same along
    /// it) is fitted back to its Lc: the bins' mean distances are not the exact d of each bead,
    /// but exp is convex, so within a bin of width 0.5 and Lc = 1.5 the bias of a mean is
    /// (0.5)^2 / 12 / (2 Lc^2) ~ 0.5 % of the height, and 1 % of Lc bounds the fit's. The
    /// contact zone is where the rod's wall pushes (sigma = 2 at height 2.5: d below ~1).
    #[test]
    fn a_rods_exponential_dent_is_fitted_back() {
        let (amp, lc) = (0.01, 1.5);
        let rod = SlabRow { y: 2.5, ..rod_at(20.0, 20.0, 30.0) };
        let h = 30f64.to_radians();
        let top = layer(|x, z| {
            let d = (-(x - 20.0) * h.sin() + (z - 20.0) * h.cos()).abs();
            -amp * (-d / lc).exp()
        });
        let body = BodySummary {
            id: 0,
            shape: "rod".into(),
            radius: 2.0,
            length: 12.0,
            sigma: 2.0,
            weight: 1.0,
            mass: 1.0,
        };
        let p = rod_profile(&top, &rod, &body, [None, None], 1.0).unwrap();
        assert!((p.exponential.length - lc).abs() < 0.01 * lc, "{:?}", p.exponential);
        // The window ends at END_FRACTION of half the layer's shorter side (39.0 in z).
        assert!(
            p.contact_half_width < p.window[0] && (p.window[1] - 0.25 * 38.97).abs() < 0.01,
            "{:?}",
            p.window
        );
        assert_eq!(p.middle, 3.0);
    }

    /// On a uniform slope the push is the rod's weight times the slope, downhill, and no
    /// torque (every element pushed alike); on a field symmetric about the target's centre
    /// (h depending on z only, the rod along x) the torque vanishes by symmetry, and turned
    /// by 30 degrees it appears with the sign of the arm: the end nearer the dent pulled in.
    #[test]
    fn the_push_is_weight_times_slope_and_torque_follows_the_arm() {
        let (weight, length) = (70.0, 12.0);
        let top = layer(|_, z| 0.02 * z);
        let dent = RodDent::new(&top, &rod_at(20.0, 20.0, 0.0), [None, None]);
        let src = rod_at(20.0, 20.0, 0.0);
        let (f, t) = push(&dent, &src, &rod_at(20.0, 22.0, 30.0), weight, length, [None, None]).unwrap();
        assert!((f[0]).abs() < 1e-10 && (f[1] + weight * 0.02).abs() < 1e-10 && t.abs() < 1e-10, "{f:?} {t}");
        // A trough along x at z = 16: h = -0.3 exp(-(z-16)^2/9).
        let top = layer(|_, z| -0.3 * (-(z - 16.0).powi(2) / 9.0).exp());
        let dent = RodDent::new(&top, &src, [None, None]);
        let (f, t) = push(&dent, &src, &rod_at(20.0, 20.0, 0.0), weight, length, [None, None]).unwrap();
        assert!(t.abs() < 1e-9 && f[1] < 0.0, "parallel: pulled towards the trough, no torque: {f:?} {t}");
        let (_, t) = push(&dent, &src, &rod_at(20.0, 20.0, 30.0), weight, length, [None, None]).unwrap();
        // The end at heading 210 degrees (x < 20) is nearer z = 16 and pulled in (-z): r x f
        // with r_x < 0, f_z < 0 gives -r_x f_z < 0, the heading increasing (bodies.csv's sign).
        assert!(t < -1e-3, "turned: {t}");
    }
}
