//! `surface.csv`: the top-row beads at each output interval, with xi against the unloaded gel.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::cylinders_csv::fmt;
use super::{WriterContext, WriterParams};
use crate::compute::surface_profile;
use crate::error::RunError;
use crate::pipeline::{Observation, Observer, Simulation};
use crate::plugin::PluginParams;

/// `surface.csv` has no settings: it is always written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceRows {}

impl PluginParams for SurfaceRows {
    const KEYS: &'static [&'static str] = &[];
}

impl WriterParams for SurfaceRows {
    const FILE: &'static str = "surface.csv";

    fn enabled(&self) -> bool {
        true
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        Ok(Box::new(SurfaceCsv::create(&ctx.dir.join(Self::FILE))?))
    }
}

/// The writer of `surface.csv`.
pub struct SurfaceCsv {
    out: csv::Writer<BufWriter<File>>,
}

impl SurfaceCsv {
    /// A new file with its header.
    pub fn create(path: &Path) -> Result<Self, RunError> {
        let mut out = csv::Writer::from_writer(super::create(path)?);
        out.write_record(["t", "x", "y", "xi"])?;
        out.flush()?;
        Ok(Self { out })
    }
}

impl Observer for SurfaceCsv {
    fn observe(&mut self, sim: &Simulation, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        let t = fmt(obs.time);
        for p in surface_profile(sim.gel()) {
            self.out.write_record([t.as_str(), &fmt(p.x), &fmt(p.y), &fmt(p.xi)])?;
        }
        self.out.flush()?;
        Ok(())
    }
}
