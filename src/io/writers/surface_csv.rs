//! `surface.csv`: the top-row beads at each output interval, with xi against the unloaded gel
//! (3D runs: the height field, `height_csv`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::height_csv::HeightCsv;
use super::{WriterContext, WriterParams};
use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::io::format::SurfaceRow;
use crate::pipeline::{Observation, Observer};
use crate::plugin::PluginParams;

/// `surface.csv` has no settings: it is always written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceRows {}

impl PluginParams for SurfaceRows {}

impl WriterParams for SurfaceRows {
    const FILE: &'static str = "surface.csv";

    fn enabled(&self) -> bool {
        true
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        let path = ctx.dir.join(Self::FILE);
        Ok(Box::new(if ctx.append { SurfaceCsv::append(&path)? } else { SurfaceCsv::create(&path)? }))
    }

    const FILE_3D: Option<&'static str> = Some(Self::FILE);

    fn create_3d(&self, ctx: &WriterContext) -> Result<Box<dyn Observer<Dim3>>, RunError> {
        Ok(Box::new(HeightCsv::open(&ctx.dir.join(Self::FILE), ctx.append)?))
    }
}

/// The writer of `surface.csv`.
pub struct SurfaceCsv {
    out: csv::Writer<super::WholeWrites>,
    path: PathBuf,
}

impl SurfaceCsv {
    /// A new file with its header.
    pub fn create(path: &Path) -> Result<Self, RunError> {
        let mut out = csv::Writer::from_writer(super::create(path, false)?);
        out.write_record(SurfaceRow::HEADER).map_err(super::write_error(path))?;
        out.flush().map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })?;
        Ok(Self { out, path: path.to_path_buf() })
    }

    /// The existing file (resuming: truncated to a checkpoint), written on at its end.
    pub fn append(path: &Path) -> Result<Self, RunError> {
        Ok(Self { out: csv::Writer::from_writer(super::create(path, true)?), path: path.to_path_buf() })
    }
}

impl Observer for SurfaceCsv {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        let named = super::write_error(&self.path);
        for p in obs.surface {
            let row = SurfaceRow { t: obs.time, x: p.x, y: p.y, xi: p.xi };
            self.out.write_record(row.record()).map_err(&named)?;
        }
        // Whole rows of the interval reach the file together (a crash leaves whole intervals).
        self.out.flush().map_err(|e| RunError::Write { file: self.path.clone(), message: e.to_string() })?;
        Ok(())
    }
}
