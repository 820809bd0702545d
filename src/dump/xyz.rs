//! `frames.xyz`: every particle at each frame as extended XYZ, which OVITO and ASE read.
//! Species B are beads, C cylinders; `radius` sizes them, `dy` is the vertical displacement
//! from the unloaded gel (0 for cylinders), `sigma` is each cylinder's exclusion radius.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::RunError;
use crate::pipeline::{Observation, Observer, Simulation};

pub struct ExtendedXyz {
    out: BufWriter<File>,
}

impl ExtendedXyz {
    pub fn create(path: &Path) -> Result<Self, RunError> {
        Ok(Self { out: super::create(path)? })
    }
}

impl Observer for ExtendedXyz {
    fn observe(&mut self, sim: &Simulation, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_frame {
            return Ok(());
        }
        let gel = &sim.gel;
        let g = &sim.scenario.gel;
        let n = gel.len() + obs.states.len();
        let bead_radius = 0.5 * gel.lattice.spacing;
        let pbc = if gel.period.is_some() { "T F F" } else { "F F F" };
        let w = gel.period.unwrap_or(g.width);
        let h = g.depth + 4.0 * sim.rigid.cylinders.iter().map(|c| c.radius).fold(0.0, f64::max);
        let o = &mut self.out;
        writeln!(o, "{n}")?;
        writeln!(
            o,
            "Lattice=\"{w} 0 0 0 {h} 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1:dy:R:1:sigma:R:1 \
             Time={} step={} pbc=\"{pbc}\"",
            obs.time, obs.step
        )?;
        for (p, r) in gel.pos.iter().zip(&gel.reference) {
            writeln!(o, "B {} {} 0 {bead_radius} {} 0", p.x, p.y, p.y - r.y)?;
        }
        for (s, c) in obs.states.iter().zip(&sim.rigid.cylinders) {
            writeln!(o, "C {} {} 0 {} 0 {}", s.pos.x, s.pos.y, c.radius, c.sigma)?;
        }
        o.flush()?;
        Ok(())
    }
}
