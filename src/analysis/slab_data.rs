//! A 3D run folder read back for the slab analysis (docs/analysis-3d.md): `summary.json`,
//! `bodies.csv` grouped by output time, `surface.csv`'s height field by output time, and the
//! geometry the parts share (a body's axis from its quaternion, the horizontal gap between two
//! bodies, the depth of the height field under a point). Every failure names its file; a torn
//! last row or an incomplete last output interval is dropped with a warning, as in 2D.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rapier3d_f64::math::Vector;
use serde::Deserialize;

use super::run_data::read_csv;
use super::AnalysisError;
use crate::compute::body_gap;
use crate::force::Body;
use crate::io::format::{HeightRow, Summary};
use crate::io::{BodySummary, RunFolder};

/// The columns of bodies.csv the slab analysis reads (the rest are ignored).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
pub struct SlabRow {
    /// Output time.
    pub t: f64,
    /// Body id.
    pub id: usize,
    /// Centre x.
    pub x: f64,
    /// Centre y (height).
    pub y: f64,
    /// Centre z.
    pub z: f64,
    /// Orientation quaternion (w, x, y, z), body frame to world.
    pub qw: f64,
    /// Quaternion x.
    pub qx: f64,
    /// Quaternion y.
    pub qy: f64,
    /// Quaternion z.
    pub qz: f64,
    /// Velocity x.
    pub vx: f64,
    /// Velocity y.
    pub vy: f64,
    /// Velocity z.
    pub vz: f64,
    /// The field's torque about the centre, vertical component.
    pub ty_field: f64,
    /// Friction's torque, vertical component.
    pub ty_friction: f64,
    /// Cluster label of the run (0, 1, ... by least x).
    pub cluster: usize,
}

/// The bodies at one output time, in id order.
#[derive(Debug, Clone)]
pub struct SlabFrame {
    /// Output time.
    pub t: f64,
    /// One row per body, in id order.
    pub rows: Vec<SlabRow>,
}

/// A 3D run folder, read.
pub struct SlabData {
    /// The folder.
    pub dir: PathBuf,
    /// summary.json.
    pub summary: Summary,
    /// Output times in order, each with every body.
    pub frames: Vec<SlabFrame>,
    /// What reading dropped.
    pub warnings: Vec<String>,
}

impl SlabData {
    /// Reads `dir`'s summary.json and bodies.csv (a sealed run is checked against its seal).
    pub fn read(dir: &Path) -> Result<SlabData, AnalysisError> {
        if !dir.is_dir() {
            return Err(AnalysisError::new(dir, "is not a run folder (no such directory)"));
        }
        crate::io::seal::verify(dir, &["scenario.toml", "bodies.csv", "surface.csv", "summary.json"])
            .map_err(|e| AnalysisError::new(&e.file, &e.message))?;
        let summary_path = dir.join("summary.json");
        let summary = RunFolder::read_summary(dir)
            .map_err(|m| AnalysisError::new(&summary_path, &m))?
            .ok_or_else(|| AnalysisError::new(&summary_path, "missing: the run wrote no summary"))?;
        if summary.bodies.is_empty() {
            return Err(AnalysisError::new(&summary_path, "lists no bodies: not a 3D run's summary"));
        }
        let path = dir.join("bodies.csv");
        if !path.is_file() {
            return Err(AnalysisError::new(&path, "missing: a 3D run folder holds its bodies there"));
        }
        let mut warnings = Vec::new();
        let rows: Vec<SlabRow> = read_csv(&path, &mut warnings)?;
        let frames = group(&rows, summary.bodies.len(), &path, &mut warnings)?;
        Ok(SlabData { dir: dir.to_path_buf(), summary, frames, warnings })
    }

    /// The periods of the horizontal axes (x, z) with periodic walls.
    pub fn periods(&self) -> [Option<f64>; 2] {
        [self.summary.lattice.period, self.summary.period_z]
    }

    /// The body `r` as the force terms see it, projected on the horizontal plane (y = 0 and
    /// a rod's axis flattened), so `body_gap` of two is their gap in the x-z plane.
    pub fn flat_body(&self, r: &SlabRow) -> Body<Vector> {
        let b = &self.summary.bodies[r.id];
        let a = axis(r);
        let half = 0.5 * b.length;
        Body {
            pos: Vector::new(r.x, 0.0, r.z),
            half_axis: Vector::new(a[0] * half, 0.0, a[2] * half),
            radius: b.radius,
            mass: b.mass,
            weight: b.weight,
            sigma: b.sigma,
            cutoff: 0.0,
        }
    }

    /// The horizontal gap between bodies `a` and `b` of one frame (nearest images).
    pub fn gap(&self, a: &SlabRow, b: &SlabRow) -> f64 {
        body_gap(&self.flat_body(a), &self.flat_body(b), self.periods())
    }

    /// The bodies of summary.json.
    pub fn bodies(&self) -> &[BodySummary] {
        &self.summary.bodies
    }
}

/// A body's axis (its local x) in the world: the quaternion's rotation of (1, 0, 0).
pub fn axis(r: &SlabRow) -> [f64; 3] {
    let (w, x, y, z) = (r.qw, r.qx, r.qy, r.qz);
    [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)]
}

/// The rows grouped by output time, each with all `n` bodies in id order; an incomplete last
/// interval (a killed run) is dropped with a warning, any other one is an error.
fn group(
    rows: &[SlabRow],
    n: usize,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<SlabFrame>, AnalysisError> {
    let mut by_time: BTreeMap<u64, SlabFrame> = BTreeMap::new();
    for r in rows {
        let values =
            [r.t, r.x, r.y, r.z, r.qw, r.qx, r.qy, r.qz, r.vx, r.vy, r.vz, r.ty_field, r.ty_friction];
        if values.iter().any(|v| !v.is_finite()) || r.t < 0.0 {
            return Err(AnalysisError::new(path, &format!("non-finite value at t = {}", r.t)));
        }
        if r.id >= n {
            return Err(AnalysisError::new(path, &format!("body id {} but summary.json lists {n}", r.id)));
        }
        let key = (r.t * 1e6).round() as u64;
        by_time.entry(key).or_insert_with(|| SlabFrame { t: r.t, rows: Vec::new() }).rows.push(*r);
    }
    let mut frames: Vec<SlabFrame> = by_time.into_values().collect();
    if let Some(f) = frames.last().filter(|f| f.rows.len() < n) {
        warnings.push(format!(
            "{}: incomplete last output interval t = {} ({} of {n} rows) dropped",
            path.display(),
            f.t,
            f.rows.len()
        ));
        frames.pop();
    }
    for f in &mut frames {
        f.rows.sort_by_key(|r| r.id);
        let ids_ok = f.rows.iter().enumerate().all(|(i, r)| r.id == i);
        if f.rows.len() != n || !ids_ok {
            return Err(AnalysisError::new(
                path,
                &format!("t = {}: {} rows, not one for each of the {n} bodies", f.t, f.rows.len()),
            ));
        }
    }
    if frames.is_empty() {
        return Err(AnalysisError::new(path, "holds no complete output interval"));
    }
    Ok(frames)
}

/// `surface.csv`'s height field grouped by output time (rows in file order).
pub fn read_heights(dir: &Path, warnings: &mut Vec<String>) -> Result<Vec<Vec<HeightRow>>, AnalysisError> {
    let path = dir.join("surface.csv");
    let rows: Vec<HeightRow> = read_csv(&path, warnings)?;
    let mut out: Vec<Vec<HeightRow>> = Vec::new();
    for r in rows {
        if ![r.t, r.x, r.y, r.z, r.height].iter().all(|v| v.is_finite()) {
            return Err(AnalysisError::new(&path, &format!("non-finite value at t = {}", r.t)));
        }
        match out.last_mut() {
            Some(last) if last[0].t == r.t => last.push(r),
            _ => out.push(vec![r]),
        }
    }
    Ok(out)
}

/// The depth of the height field under the point (x, z): minus the mean height of the beads
/// in the innermost non-empty ring of `width` around it (horizontal distance, nearest
/// images), as the radial profile's settling depth. (A point can be farther than half a
/// spacing from every bead: a triangular layer's hollows are a / sqrt 3 from their sites.)
pub fn depth_under(top: &[HeightRow], x: f64, z: f64, periods: [Option<f64>; 2], width: f64) -> Option<f64> {
    let image = |d: f64, p: Option<f64>| p.map_or(d, |p| d - p * (d / p).round());
    let ring =
        |h: &HeightRow| (image(h.x - x, periods[0]).hypot(image(h.z - z, periods[1])) / width) as usize;
    let inner = top.iter().map(ring).min()?;
    let (sum, k) =
        top.iter().filter(|h| ring(h) == inner).fold((0.0, 0usize), |(s, k), h| (s + h.height, k + 1));
    Some(-sum / k as f64)
}
