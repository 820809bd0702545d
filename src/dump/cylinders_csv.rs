//! `cylinders.csv`: one row per cylinder per output interval.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{WriterContext, WriterParams};
use crate::error::RunError;
use crate::pipeline::{Observation, Observer, Simulation};
use crate::plugin::PluginParams;

/// `cylinders.csv` has no settings: it is always written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderRows {}

impl PluginParams for CylinderRows {
    const KEYS: &'static [&'static str] = &[];
}

impl WriterParams for CylinderRows {
    const FILE: &'static str = "cylinders.csv";

    fn enabled(&self) -> bool {
        true
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        Ok(Box::new(CylindersCsv::create(&ctx.dir.join(Self::FILE))?))
    }
}

/// The writer of `cylinders.csv`.
pub struct CylindersCsv {
    out: csv::Writer<BufWriter<File>>,
}

impl CylindersCsv {
    /// The columns, in order (README, "Output reference").
    pub const HEADER: [&'static str; 14] = [
        "t",
        "id",
        "x",
        "y",
        "angle",
        "vx",
        "vy",
        "omega",
        "fx_gel",
        "fy_gel",
        "fx_friction",
        "fy_friction",
        "cluster",
        "slip_ratio",
    ];

    /// A new file with its header.
    pub fn create(path: &Path) -> Result<Self, RunError> {
        let mut out = csv::Writer::from_writer(super::create(path)?);
        out.write_record(Self::HEADER)?;
        out.flush()?;
        Ok(Self { out })
    }
}

impl Observer for CylindersCsv {
    fn observe(&mut self, sim: &Simulation, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        for (i, s) in obs.states.iter().enumerate() {
            let f = obs.gel_force[i];
            let fr = sim.friction_forces()[i];
            self.out.write_record(&[
                fmt(obs.time),
                i.to_string(),
                fmt(s.pos.x),
                fmt(s.pos.y),
                fmt(s.angle),
                fmt(s.vel.x),
                fmt(s.vel.y),
                fmt(s.omega),
                fmt(f.x),
                fmt(f.y),
                fmt(fr.x),
                fmt(fr.y),
                obs.clusters[i].to_string(),
                // (v_x + omega r_c) / v_x: 0 rolling, 1 sliding; empty at rest or off the gel.
                sim.slip_ratio(i).map(fmt).unwrap_or_default(),
            ])?;
        }
        self.out.flush()?;
        Ok(())
    }
}

/// Shortest text that reads back as the same f64 (Rust's formatting round-trips); exponent
/// notation for very small or large magnitudes keeps the columns short.
pub(crate) fn fmt(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
