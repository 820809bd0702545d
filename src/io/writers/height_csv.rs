//! A 3D run's `surface.csv`: the height field, every top-layer bead at each output interval
//! with its height against the unloaded slab; the 3D form of the 2D `surface.csv` (its
//! settings are `surface_csv::SurfaceRows`: always written).
//!
//! Why CSV in long format (t, id, x, z, y, height) and not `.npy` frames: it is written a
//! whole interval at a time and flushed, like every other row file, so an interrupted run
//! leaves whole frames that a checkpoint's prefix digest covers and a resume continues; a
//! `.npy` header records its shape and would have to be rewritten at every frame. pandas
//! loads it in one call (`pandas.read_csv`), NumPy too (`numpy.loadtxt(..., delimiter=",",
//! skiprows=1)`); `pivot` or a reshape by bead id gives one array per time.

use std::path::{Path, PathBuf};

use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::io::format::HeightRow;
use crate::pipeline::{Observer, SlabObservation};

/// The writer of a 3D run's `surface.csv`.
pub struct HeightCsv {
    out: csv::Writer<super::WholeWrites>,
    path: PathBuf,
}

impl HeightCsv {
    /// A new file with its header, or (`append`, resuming) the existing one written on at its
    /// end.
    pub fn open(path: &Path, append: bool) -> Result<Self, RunError> {
        Ok(Self { out: super::row_file(path, append, &HeightRow::HEADER)?, path: path.to_path_buf() })
    }
}

impl Observer<Dim3> for HeightCsv {
    fn observe(&mut self, obs: &SlabObservation) -> Result<(), RunError> {
        if !obs.is_output {
            return Ok(());
        }
        let named = super::write_error(&self.path);
        let gel = obs.state.gel();
        for &id in gel.surface() {
            let [x, y, z] = gel.position_3d(id);
            let height = y - gel.reference_position_3d(id)[1];
            self.out.write_record(HeightRow { t: obs.time, id, x, z, y, height }.record()).map_err(&named)?;
        }
        super::end_rows(&mut self.out, &self.path)
    }
}
