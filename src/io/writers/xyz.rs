//! `frames.xyz`: every particle at each frame as extended XYZ, which OVITO and ASE read.
//! Species B are beads, C cylinders; `radius` sizes them, `dy` is the vertical displacement
//! from the unloaded gel (0 for cylinders), `sigma` is each cylinder's exclusion radius.
//! A 3D run's frames hold beads (B), spheres (S) and rods (R) with two more columns, each
//! body's `orientation` (unit quaternion x, y, z, w, OVITO's order) and a rod's axis `length`.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{WriterContext, WriterParams};
use crate::error::RunError;
use crate::io::format::FrameHeader;
use crate::dynamics::{Dim3, Shape};
use crate::pipeline::{Observation, Observer, SlabObservation};
use crate::plugin::PluginParams;

/// The settings of `frames.xyz` (keys of `[output]`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Frames {
    /// Write every particle at each frame.
    pub frames: bool,
    /// Simulated time between frames; default the output interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame_interval: Option<f64>,
}

impl PluginParams for Frames {}

impl WriterParams for Frames {
    const FILE: &'static str = "frames.xyz";

    fn enabled(&self) -> bool {
        self.frames
    }

    fn frame_interval(&self, output_interval: f64) -> Option<f64> {
        Some(self.frame_interval.unwrap_or(output_interval))
    }

    fn resolved(&self, output_interval: f64) -> Self {
        Self { frame_interval: Some(self.frame_interval.unwrap_or(output_interval)), ..self.clone() }
    }

    fn check(&self, dt: f64, out: &mut Vec<(&'static str, String)>) {
        if let Some(v) = self.frame_interval {
            if !(v.is_finite() && v >= dt) {
                out.push(("frame_interval", format!("must be >= {dt} (at least one step), got {v}")));
            }
        }
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        let path = ctx.dir.join(Self::FILE);
        Ok(Box::new(ExtendedXyz { out: super::create(&path, ctx.append)?, cell: ctx.cell, path }))
    }

    const FILE_3D: Option<&'static str> = Some(Self::FILE);

    fn create_3d(&self, ctx: &WriterContext) -> Result<Box<dyn Observer<Dim3>>, RunError> {
        let path = ctx.dir.join(Self::FILE);
        Ok(Box::new(ExtendedXyz { out: super::create(&path, ctx.append)?, cell: ctx.cell, path }))
    }
}

/// The writer of `frames.xyz`.
pub struct ExtendedXyz {
    out: super::WholeWrites,
    /// The box written in each frame's `Lattice`: the gel's width (or period), its depth plus
    /// room for the bodies above it, and in 3D its length (or z period).
    cell: [f64; 3],
    path: PathBuf,
}

impl ExtendedXyz {
    /// A new file at `path` with the given box.
    pub fn create(path: &Path, cell: [f64; 2]) -> Result<Self, RunError> {
        Ok(Self { out: super::create(path, false)?, cell: [cell[0], cell[1], 0.0], path: path.to_path_buf() })
    }
}

impl Observer for ExtendedXyz {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_frame {
            return Ok(());
        }
        self.write_frame(obs).map_err(|e| RunError::Write { file: self.path.clone(), message: e.to_string() })
    }
}

impl ExtendedXyz {
    fn write_frame(&mut self, obs: &Observation) -> std::io::Result<()> {
        let gel = obs.state.gel();
        let n = gel.len() + obs.records.len();
        let bead_radius = 0.5 * gel.lattice().spacing;
        let header = FrameHeader { cell: [self.cell[0], self.cell[1]], time: obs.time, step: obs.step, periodic: gel.period().is_some() };
        let o = &mut self.out;
        writeln!(o, "{n}")?;
        writeln!(o, "{}", header.line())?;
        for (p, r) in gel.positions().zip(gel.reference_positions()) {
            writeln!(o, "B {} {} 0 {bead_radius} {} 0", p.x, p.y, p.y - r.y)?;
        }
        for (r, c) in obs.records.iter().zip(obs.cylinders) {
            writeln!(o, "C {} {} 0 {} 0 {}", r.state.pos.x, r.state.pos.y, c.radius, c.sigma)?;
        }
        o.flush()
    }
}

impl Observer<Dim3> for ExtendedXyz {
    fn observe(&mut self, obs: &SlabObservation) -> Result<(), RunError> {
        if !obs.is_frame {
            return Ok(());
        }
        self.write_frame_3d(obs).map_err(|e| RunError::Write { file: self.path.clone(), message: e.to_string() })
    }
}

impl ExtendedXyz {
    /// A 3D frame: beads (B), spheres (S), rods (R), each body with its orientation.
    fn write_frame_3d(&mut self, obs: &SlabObservation) -> std::io::Result<()> {
        let gel = obs.state.gel();
        let bead_radius = 0.5 * gel.lattice().spacing;
        let [px, pz] = gel.periods_3d();
        let o = &mut self.out;
        writeln!(o, "{}", gel.len() + obs.records.len())?;
        writeln!(o, "{}", FrameHeader::line_3d(self.cell, [px.is_some(), pz.is_some()], obs.time, obs.step))?;
        for i in 0..gel.len() {
            let [x, y, z] = gel.position_3d(i);
            let dy = y - gel.reference_position_3d(i)[1];
            writeln!(o, "B {x} {y} {z} {bead_radius} {dy} 0 0 0 0 1 0")?;
        }
        for (r, b) in obs.records.iter().zip(obs.bodies) {
            let (p, q) = (r.state.pos, r.state.rotation);
            let (species, length) = match b.shape {
                Shape::Sphere => ("S", 0.0),
                Shape::Rod { length } => ("R", length),
            };
            writeln!(
                o,
                "{species} {} {} {} {} 0 {} {} {} {} {} {length}",
                p.x, p.y, p.z, b.radius, b.sigma, q.x, q.y, q.z, q.w
            )?;
        }
        o.flush()
    }
}
