//! `cylinders.csv`: one row per cylinder per output interval (3D runs: `bodies.csv`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::bodies_csv::BodiesCsv;
use super::{WriterContext, WriterParams};
use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::io::format::CylinderRow;
use crate::pipeline::{Observation, Observer};
use crate::plugin::PluginParams;

/// `cylinders.csv` has no settings: it is always written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderRows {}

impl PluginParams for CylinderRows {}

impl WriterParams for CylinderRows {
    const FILE: &'static str = "cylinders.csv";

    fn enabled(&self) -> bool {
        true
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        let path = ctx.dir.join(Self::FILE);
        Ok(Box::new(if ctx.append { CylindersCsv::append(&path)? } else { CylindersCsv::create(&path)? }))
    }

    const FILE_3D: Option<&'static str> = Some("bodies.csv");

    fn create_3d(&self, ctx: &WriterContext) -> Result<Box<dyn Observer<Dim3>>, RunError> {
        Ok(Box::new(BodiesCsv::open(&ctx.dir.join("bodies.csv"), ctx.append)?))
    }
}

/// The writer of `cylinders.csv`.
pub struct CylindersCsv {
    out: csv::Writer<super::WholeWrites>,
    path: PathBuf,
}

impl CylindersCsv {
    /// The columns, in order (README, "Output reference").
    pub const HEADER: [&'static str; 14] = CylinderRow::HEADER;

    /// A new file with its header.
    pub fn create(path: &Path) -> Result<Self, RunError> {
        let mut out = csv::Writer::from_writer(super::create(path, false)?);
        out.write_record(Self::HEADER).map_err(super::write_error(path))?;
        out.flush().map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })?;
        Ok(Self { out, path: path.to_path_buf() })
    }

    /// The existing file (resuming: truncated to a checkpoint), written on at its end.
    pub fn append(path: &Path) -> Result<Self, RunError> {
        Ok(Self { out: csv::Writer::from_writer(super::create(path, true)?), path: path.to_path_buf() })
    }
}

impl Observer for CylindersCsv {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        let named = super::write_error(&self.path);
        for (i, r) in obs.records.iter().enumerate() {
            let (s, f, fr) = (r.state, r.gel_force, r.friction.force);
            let row = CylinderRow {
                t: obs.time,
                id: i,
                x: s.pos.x,
                y: s.pos.y,
                angle: s.angle,
                vx: s.vel.x,
                vy: s.vel.y,
                omega: s.omega,
                fx_gel: f.x,
                fy_gel: f.y,
                fx_friction: fr.x,
                fy_friction: fr.y,
                cluster: obs.clusters[i],
                slip_ratio: r.slip_ratio(obs.contact_radii[i]),
            };
            self.out.write_record(row.record()).map_err(&named)?;
        }
        // Whole rows of the interval reach the file together (a crash leaves whole intervals).
        self.out.flush().map_err(|e| RunError::Write { file: self.path.clone(), message: e.to_string() })?;
        Ok(())
    }
}
