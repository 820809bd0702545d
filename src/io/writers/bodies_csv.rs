//! `bodies.csv` (3D runs): one row per sphere or rod per output interval, the 3D form of
//! `cylinders.csv` (its settings are `cylinders_csv::CylinderRows`: always written).

use std::path::{Path, PathBuf};

use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::io::format::BodyRow;
use crate::pipeline::{Observer, SlabObservation};

/// The writer of `bodies.csv`.
pub struct BodiesCsv {
    out: csv::Writer<super::WholeWrites>,
    path: PathBuf,
}

impl BodiesCsv {
    /// A new file with its header, or (`append`, resuming) the existing one written on at its
    /// end.
    pub fn open(path: &Path, append: bool) -> Result<Self, RunError> {
        Ok(Self { out: super::row_file(path, append, &BodyRow::HEADER)?, path: path.to_path_buf() })
    }
}

impl Observer<Dim3> for BodiesCsv {
    fn observe(&mut self, obs: &SlabObservation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        let named = super::write_error(&self.path);
        for (i, r) in obs.records.iter().enumerate() {
            let (s, q) = (r.state, r.state.rotation);
            let row = BodyRow {
                t: obs.time,
                id: i,
                x: s.pos.x,
                y: s.pos.y,
                z: s.pos.z,
                qw: q.w,
                qx: q.x,
                qy: q.y,
                qz: q.z,
                vx: s.vel.x,
                vy: s.vel.y,
                vz: s.vel.z,
                wx: s.omega.x,
                wy: s.omega.y,
                wz: s.omega.z,
                f_gel: r.gel_force.to_array(),
                f_contact: r.term_force.to_array(),
                f_friction: r.friction.force.to_array(),
                t_field: r.field_torque.to_array(),
                t_friction: r.friction.torque.to_array(),
                held: r.held(),
                cluster: obs.clusters[i],
            };
            self.out.write_record(row.record()).map_err(&named)?;
        }
        super::end_rows(&mut self.out, &self.path)
    }
}
