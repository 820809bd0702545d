//! What the 3D figures read from a run folder: the top layer's height field at each output
//! time (`surface.csv`), the bodies' poses at the same times (`bodies.csv`) and their shapes
//! (`summary.json`). An incomplete last interval (a killed run) is dropped, as the analysis
//! does; every error names its file.

use std::path::Path;

use serde::Deserialize;

use crate::analysis::run_data::read_csv;
use crate::io::format::HeightRow;
use crate::io::RunFolder;

/// One body at one output time, as the figures draw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlabBody {
    /// Body id.
    pub id: usize,
    /// Radius R.
    pub radius: f64,
    /// Length of a rod's axis segment (0 for a sphere).
    pub length: f64,
    /// Centre x, y, z.
    pub centre: [f64; 3],
    /// Unit axis (the body's local x in the world; a rod's axis).
    pub axis: [f64; 3],
}

impl SlabBody {
    /// The ends of the axis segment projected on the plane of world axes `a` and `b`
    /// (0 = x, 1 = y, 2 = z): one point twice for a sphere.
    pub fn segment(&self, a: usize, b: usize) -> [(f64, f64); 2] {
        let h = 0.5 * self.length;
        let end = |s: f64| (self.centre[a] + s * h * self.axis[a], self.centre[b] + s * h * self.axis[b]);
        [end(-1.0), end(1.0)]
    }
}

/// The height field and the bodies at one output time.
#[derive(Debug, Clone)]
pub struct SlabFrame {
    /// Output time.
    pub t: f64,
    /// The top layer's beads.
    pub beads: Vec<HeightRow>,
    /// The bodies, in id order.
    pub bodies: Vec<SlabBody>,
}

/// A 3D run folder, read for its figures.
#[derive(Debug, Clone)]
pub struct SlabRun {
    /// The output times present in both files, in order.
    pub frames: Vec<SlabFrame>,
    /// The lattice spacing.
    pub spacing: f64,
    /// The unloaded top layer's y (a bead's y less its height).
    pub surface_y: f64,
}

/// The columns of bodies.csv the figures read.
#[derive(Debug, Deserialize)]
struct BodyPose {
    t: f64,
    id: usize,
    x: f64,
    y: f64,
    z: f64,
    qw: f64,
    qx: f64,
    qy: f64,
    qz: f64,
}

/// The files a 3D figure needs, each required.
const NEEDED: [&str; 3] = ["surface.csv", "bodies.csv", "summary.json"];

impl SlabRun {
    /// `Err` naming the first file of `NEEDED` missing from `dir`.
    pub fn check_files(dir: &Path) -> Result<(), String> {
        for name in NEEDED {
            let path = dir.join(name);
            if !path.is_file() {
                return Err(format!(
                    "{}: missing; a 3D run folder holds {}",
                    path.display(),
                    NEEDED.join(", ")
                ));
            }
        }
        Ok(())
    }

    /// Reads the 3D run folder `dir` (its seal checked first).
    pub fn read(dir: &Path) -> Result<Self, String> {
        Self::check_files(dir)?;
        crate::io::seal::verify(dir, &NEEDED).map_err(|e| format!("{}: {}", e.file.display(), e.message))?;
        let summary_path = dir.join("summary.json");
        let summary = RunFolder::read_summary(dir)?
            .ok_or_else(|| format!("{}: missing; the run wrote no summary", summary_path.display()))?;
        let mut warnings = Vec::new();
        let heights: Vec<HeightRow> =
            read_csv(&dir.join("surface.csv"), &mut warnings).map_err(|e| e.to_string())?;
        let poses: Vec<BodyPose> =
            read_csv(&dir.join("bodies.csv"), &mut warnings).map_err(|e| e.to_string())?;
        let shapes: Vec<(usize, f64, f64)> =
            summary.bodies.iter().map(|b| (b.id, b.radius, b.length)).collect();
        let frames = pair_frames(group_by_time(heights), &poses, &shapes);
        let Some(first) = frames.first() else {
            return Err(format!(
                "{}: holds no output time with every top-layer bead and every body (of bodies.csv)",
                dir.join("surface.csv").display()
            ));
        };
        let surface_y = first.beads.iter().map(|h| h.y - h.height).sum::<f64>() / first.beads.len() as f64;
        Ok(Self { spacing: summary.lattice.spacing, surface_y, frames })
    }

    /// The frame of time `t` (the nearest output time), or the last one.
    pub fn frame_at(&self, t: Option<f64>) -> &SlabFrame {
        let last = self.frames.last().expect("read keeps at least one frame");
        let Some(t) = t else { return last };
        self.frames.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap_or(last)
    }
}

/// The rows of each output time, in order; an interval with fewer rows than the first (the
/// torn end of a killed run) is dropped.
fn group_by_time(rows: Vec<HeightRow>) -> Vec<Vec<HeightRow>> {
    let mut groups: Vec<Vec<HeightRow>> = Vec::new();
    for row in rows {
        match groups.last_mut() {
            Some(g) if g[0].t == row.t => g.push(row),
            _ => groups.push(vec![row]),
        }
    }
    let full = groups.first().map_or(0, Vec::len);
    groups.retain(|g| g.len() == full);
    groups
}

/// Each height interval with the bodies of the same time (every body of `shapes`: id,
/// radius, length); a time missing a body is left out.
fn pair_frames(
    groups: Vec<Vec<HeightRow>>,
    poses: &[BodyPose],
    shapes: &[(usize, f64, f64)],
) -> Vec<SlabFrame> {
    groups
        .into_iter()
        .filter_map(|beads| {
            let t = beads[0].t;
            let bodies: Vec<SlabBody> = shapes
                .iter()
                .map(|&(id, radius, length)| {
                    let p = poses.iter().find(|p| p.t == t && p.id == id)?;
                    Some(SlabBody { id, radius, length, centre: [p.x, p.y, p.z], axis: local_x(p) })
                })
                .collect::<Option<_>>()?;
            Some(SlabFrame { t, beads, bodies })
        })
        .collect()
}

/// The body's local x axis in the world: the first column of the rotation of the unit
/// quaternion (w, x, y, z).
fn local_x(p: &BodyPose) -> [f64; 3] {
    let (w, x, y, z) = (p.qw, p.qx, p.qy, p.qz);
    [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotation by 90 degrees about y (q = (cos 45, 0, sin 45, 0)) takes x to -z; the
    /// identity keeps it.
    #[test]
    fn the_axis_is_the_rotated_x() {
        let pose =
            |qw: f64, qy: f64| BodyPose { t: 0.0, id: 0, x: 0.0, y: 0.0, z: 0.0, qw, qx: 0.0, qy, qz: 0.0 };
        assert_eq!(local_x(&pose(1.0, 0.0)), [1.0, 0.0, 0.0]);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let a = local_x(&pose(h, h));
        assert!(a[0].abs() < 1e-15 && a[1] == 0.0 && (a[2] + 1.0).abs() < 1e-15, "{a:?}");
    }

    /// A torn last interval (fewer rows) is dropped; whole ones are kept in order.
    #[test]
    fn a_short_last_interval_is_dropped() {
        let row = |t: f64, id: usize| HeightRow { t, id, x: 0.0, z: 0.0, y: 0.0, height: 0.0 };
        let rows = vec![row(0.0, 0), row(0.0, 1), row(1.0, 0), row(1.0, 1), row(2.0, 0)];
        let g = group_by_time(rows);
        assert_eq!(g.iter().map(|g| g[0].t).collect::<Vec<_>>(), [0.0, 1.0]);
    }
}
