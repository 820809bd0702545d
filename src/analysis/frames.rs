//! Reading `frames.xyz` (extended XYZ as `dump::ExtendedXyz` writes it) one frame at a time,
//! so that a long movie never holds the whole file in memory.

use std::fs::File;
use std::io::{BufRead, BufReader, Lines};
use std::path::{Path, PathBuf};

use super::AnalysisError;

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
    lines: Lines<BufReader<File>>,
    line_no: usize,
}

impl FrameReader {
    /// Opens `path`; the error says how to have frames written when it is missing.
    pub fn open(path: &Path) -> Result<Self, AnalysisError> {
        let file = File::open(path).map_err(|e| {
            AnalysisError::new(path, &format!("cannot read ({e}); run with output.frames = true to write it"))
        })?;
        Ok(Self { path: path.to_path_buf(), lines: BufReader::new(file).lines(), line_no: 0 })
    }

    fn line(&mut self) -> Result<Option<String>, AnalysisError> {
        self.line_no += 1;
        match self.lines.next() {
            None => Ok(None),
            Some(Ok(l)) => Ok(Some(l)),
            Some(Err(e)) => Err(self.fail(&format!("cannot read: {e}"))),
        }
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
        let header = self.line()?.ok_or_else(|| self.fail("truncated frame header"))?;
        let time = header
            .split_whitespace()
            .find_map(|w| w.strip_prefix("Time="))
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| self.fail("the header has no Time="))?;
        let mut frame = Frame { time, ..Frame::default() };
        for _ in 0..n {
            let line = self.line()?.ok_or_else(|| self.fail("truncated frame"))?;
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
