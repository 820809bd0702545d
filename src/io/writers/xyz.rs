//! `frames.xyz`: every particle at each frame as extended XYZ, which OVITO and ASE read.
//! Species B are beads, C cylinders; `radius` sizes them, `dy` is the vertical displacement
//! from the unloaded gel (0 for cylinders), `sigma` is each cylinder's exclusion radius.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{WriterContext, WriterParams};
use crate::error::RunError;
use crate::io::format::FrameHeader;
use crate::pipeline::{Observation, Observer};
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
}

/// The writer of `frames.xyz`.
pub struct ExtendedXyz {
    out: super::WholeWrites,
    /// The box written in each frame's `Lattice`: the gel's width (or period) and its depth
    /// plus room for the cylinders above it.
    cell: [f64; 2],
    path: PathBuf,
}

impl ExtendedXyz {
    /// A new file at `path` with the given box.
    pub fn create(path: &Path, cell: [f64; 2]) -> Result<Self, RunError> {
        Ok(Self { out: super::create(path, false)?, cell, path: path.to_path_buf() })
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
        let header = FrameHeader { cell: self.cell, time: obs.time, step: obs.step, periodic: gel.period().is_some() };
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
