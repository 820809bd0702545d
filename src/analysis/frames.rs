//! Reading `frames.xyz` (extended XYZ as `dump::ExtendedXyz` writes it) one frame at a time,
//! so that a long movie never holds the whole file in memory.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use super::error::AnalysisError;
use crate::io::format::FrameHeader;

/// One frame: beads (x, y, dy) and cylinders (x, y, radius, sigma).
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Simulated time.
    pub time: f64,
    /// Radius drawn for a bead (half a lattice spacing).
    pub bead_radius: f64,
    /// Each bead: (x, y, dy), dy its vertical displacement from the unloaded gel.
    pub beads: Vec<(f64, f64, f64)>,
    /// Each cylinder: (x, y, radius, sigma).
    pub cylinders: Vec<(f64, f64, f64, f64)>,
}

/// A `frames.xyz` file open for reading, frame by frame.
pub struct FrameReader {
    path: PathBuf,
    lines: BufReader<File>,
    line_no: usize,
    /// Set when the file ended inside a frame (a run cut short): that frame was dropped.
    dropped: Option<String>,
}

impl FrameReader {
    /// Opens `path`; the error says how to have frames written when it is missing.
    pub fn open(path: &Path) -> Result<Self, AnalysisError> {
        if let (Some(dir), Some(name)) = (path.parent(), path.file_name().and_then(|n| n.to_str())) {
            crate::io::seal::verify(dir, &[name]).map_err(|e| AnalysisError::new(&e.file, &e.message))?;
        }
        let file = crate::io::read::open_regular(path, crate::io::read::OUTPUT_CAP).map_err(|e| {
            AnalysisError::new(path, &format!("cannot read ({e}); run with output.frames = true to write it"))
        })?;
        Ok(Self { path: path.to_path_buf(), lines: BufReader::new(file), line_no: 0, dropped: None })
    }

    fn line(&mut self) -> Result<Option<String>, AnalysisError> {
        self.line_no += 1;
        let mut line = String::new();
        match self.lines.read_line(&mut line) {
            Ok(0) => Ok(None),
            // The writer ends every line: one without an end is torn (a write cut short).
            Ok(_) if !line.ends_with('\n') => Ok(None),
            Ok(_) => {
                line.pop();
                Ok(Some(line))
            }
            Err(e) => Err(self.fail(&format!("cannot read: {e}"))),
        }
    }

    /// Why the last frame was dropped, if the file ends inside one (a run cut short: the
    /// frames before it are whole).
    pub fn dropped(&self) -> Option<&str> {
        self.dropped.as_deref()
    }

    /// The file ended inside a frame: drop it, say so, and end there.
    fn cut_short(&mut self, what: &str) -> Result<Option<Frame>, AnalysisError> {
        self.dropped = Some(format!(
            "{}: the last frame is incomplete ({what} at line {}) and was dropped",
            self.path.display(),
            self.line_no
        ));
        Ok(None)
    }

    fn fail(&self, message: &str) -> AnalysisError {
        AnalysisError::new(&self.path, &format!("line {}: {message}", self.line_no))
    }

    /// The next frame, None at the end of the file; `keep = false` skips its particles cheaply.
    pub fn next_frame(&mut self, keep: bool) -> Result<Option<Frame>, AnalysisError> {
        let Some(count) = self.line()? else { return Ok(None) };
        if count.trim().is_empty() {
            return Ok(None);
        }
        let n: usize = count.trim().parse().map_err(|_| self.fail("expected the particle count"))?;
        let Some(header) = self.line()? else { return self.cut_short("no header") };
        let time = FrameHeader::parse(&header).map_err(|m| self.fail(&format!("frame header: {m}")))?.time;
        let mut frame = Frame { time, ..Frame::default() };
        for _ in 0..n {
            let Some(line) = self.line()? else { return self.cut_short("fewer particles than its count") };
            if !keep {
                continue;
            }
            let mut w = line.split_whitespace();
            let species = w.next().unwrap_or("");
            let v: Vec<f64> = w
                .map(|x| x.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| self.fail("not a number"))?;
            if v.len() < 6 {
                return Err(self.fail("expected species x y z radius dy sigma"));
            }
            match species {
                "B" => {
                    frame.bead_radius = v[3];
                    frame.beads.push((v[0], v[1], v[4]));
                }
                "C" => frame.cylinders.push((v[0], v[1], v[3], v[5])),
                other => return Err(self.fail(&format!("unknown species `{other}`"))),
            }
        }
        if keep && frame.beads.is_empty() {
            return Err(self.fail("a frame without beads"));
        }
        Ok(Some(frame))
    }
}
