//! Dumps: writers of a run folder, each an `Observer`, each in its own file. Every row is
//! flushed at the interval it belongs to, so a run stopped by Ctrl-C or a crash leaves valid
//! files up to its last interval. A new format is one new file implementing `Observer`.

mod cylinders_csv;
mod surface_csv;
mod xyz;

pub use cylinders_csv::CylindersCsv;
pub use surface_csv::SurfaceCsv;
pub use xyz::ExtendedXyz;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::RunError;

/// Creates a new file; refuses to replace one (run folders are never silently overwritten).
pub(crate) fn create(path: &Path) -> Result<BufWriter<File>, RunError> {
    let file = std::fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    Ok(BufWriter::new(file))
}
