//! `frames.gsd`: frames in GSD (HOOMD-blue's binary trajectory format, HOOMD schema 1.4),
//! which OVITO, freud and the `gsd` Python package read: every bead and cylinder, or the
//! surface beads and cylinders only, at each frame, as float32 positions centred in the box
//! (HOOMD's convention; `log/cheerios/origin` is the shift back to the model's coordinates).
//! Types `bead` and `cylinder` (no element symbol, so no tool takes them for atoms);
//! `particles/diameter` is the bead spacing and each cylinder's diameter. Frame 0 holds
//! every chunk; later frames hold the step, the positions and the time (readers take the
//! rest from frame 0), so a frame costs 12 bytes per particle plus 160 of index and data.
//!
//! The file is valid after every frame: the frame's chunks are appended, then the index is
//! rewritten after them and the header pointed at it (`io::gsd`). A checkpoint records the
//! bytes up to the index; resuming truncates the file there and rebuilds the index from the
//! frames' fixed layout, so the resumed file is the uninterrupted run's, byte for byte.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{WriterContext, WriterParams};
use crate::error::RunError;
use crate::io::gsd::{self, Entry, GsdType};
use crate::pipeline::{Observation, Observer};
use crate::plugin::PluginParams;

/// Which particles each frame of `frames.gsd` holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GsdParticles {
    /// Every bead and every cylinder.
    #[default]
    All,
    /// The top row's beads (the surface) and the cylinders: a fraction of the size.
    Surface,
}

/// The settings of `frames.gsd` (keys of `[output]`). Off, none is written into a resolved
/// scenario (its bytes stay those of a scenario without them).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GsdFrames {
    /// Write frames as GSD.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub gsd: bool,
    /// Simulated time between frames; default the output interval (with frames.xyz on too,
    /// it must equal `frame_interval`: one frame cadence per run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gsd_interval: Option<f64>,
    /// `"all"` (default) or `"surface"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gsd_particles: Option<GsdParticles>,
}

impl PluginParams for GsdFrames {}

impl WriterParams for GsdFrames {
    const FILE: &'static str = "frames.gsd";
    const INTERVAL_KEY: &'static str = "gsd_interval";

    fn enabled(&self) -> bool {
        self.gsd
    }

    fn frame_interval(&self, output_interval: f64) -> Option<f64> {
        Some(self.gsd_interval.unwrap_or(output_interval))
    }

    fn resolved(&self, output_interval: f64) -> Self {
        if !self.gsd {
            return self.clone();
        }
        Self {
            gsd: true,
            gsd_interval: Some(self.gsd_interval.unwrap_or(output_interval)),
            gsd_particles: Some(self.gsd_particles.unwrap_or_default()),
        }
    }

    fn check(&self, dt: f64, out: &mut Vec<(&'static str, String)>) {
        if let Some(v) = self.gsd_interval {
            if !(v.is_finite() && v >= dt) {
                out.push(("gsd_interval", format!("must be >= {dt} (at least one step), got {v}")));
            }
        }
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        let path = ctx.dir.join(Self::FILE);
        let surface_only = self.gsd_particles == Some(GsdParticles::Surface);
        let writer = GsdWriter::open(&path, [ctx.cell[0], ctx.cell[1]], surface_only, ctx.append)
            .map_err(|e| RunError::Write { file: path.clone(), message: e.to_string() })?;
        Ok(Box::new(writer))
    }
}

/// The names of the chunks, in name-id order (the index is sorted by frame, then id).
const NAMES: [&str; 10] = [
    "configuration/step",
    "configuration/dimensions",
    "configuration/box",
    "particles/N",
    "particles/types",
    "particles/typeid",
    "particles/diameter",
    "particles/position",
    "log/cheerios/time",
    "log/cheerios/origin",
];
/// The ids of the chunks every frame holds (frame 0 holds all).
const EVERY_FRAME: [u16; 3] = [0, 7, 8];
/// The particle types, by typeid.
const TYPES: [&str; 2] = ["bead", "cylinder"];
/// Columns of `particles/types`: the longest name and its NUL.
const TYPE_WIDTH: u32 = 9;
/// Where frame 0's `particles/N` lies after the data start: after step (8 bytes),
/// dimensions (1) and box (24).
const N_OFFSET: u64 = 33;

/// The index entries of frame `frame` of `n` particles whose data starts at `location`.
fn frame_entries(frame: u64, n: u64, mut location: u64) -> Vec<Entry> {
    use GsdType::*;
    let shapes = [
        (U64, 1, 1),
        (U8, 1, 1),
        (F32, 6, 1),
        (U32, 1, 1),
        (I8, TYPES.len() as u64, TYPE_WIDTH),
        (U32, n, 1),
        (F32, n, 1),
        (F32, n, 3),
        (F64, 1, 1),
        (F64, 2, 1),
    ];
    let mut out = Vec::new();
    for (id, (kind, rows, m)) in (0u16..).zip(shapes) {
        if frame == 0 || EVERY_FRAME.contains(&id) {
            let e = Entry { frame, n: rows, location, m, id, kind };
            location += e.bytes();
            out.push(e);
        }
    }
    out
}

/// The writer of `frames.gsd`.
pub struct GsdWriter {
    file: File,
    path: PathBuf,
    /// The box: the gel's width (or period) and its depth plus room above it.
    cell: [f64; 2],
    surface_only: bool,
    /// The index so far, and where the data ends (the index is written there).
    entries: Vec<Entry>,
    data_end: u64,
    frames: u64,
    /// Particles per frame, once known (from frame 0).
    particles: Option<u64>,
}

/// The application name in the header.
const APPLICATION: &str = concat!("cheerios ", env!("CARGO_PKG_VERSION"));

impl GsdWriter {
    /// A new file at `path` (header, names, empty index), or, resuming (`append`), the file
    /// a resume truncated to its checkpointed data, its index rebuilt and rewritten.
    pub fn open(path: &Path, cell: [f64; 2], surface_only: bool, append: bool) -> std::io::Result<Self> {
        let names = gsd::namelist_block(&NAMES);
        let data_start = gsd::HEADER_BYTES + names.len() as u64;
        let file = if append {
            super::refuse_link(path).map_err(|e| std::io::Error::other(e.to_string()))?;
            std::fs::OpenOptions::new().read(true).write(true).open(path)?
        } else {
            let mut file = std::fs::OpenOptions::new().read(true).write(true).create_new(true).open(path)?;
            file.write_all(&gsd::header(APPLICATION, data_start, 1, names.len() as u64))?;
            file.write_all(&names)?;
            file
        };
        let data_end = file.metadata()?.len();
        if data_end < data_start {
            return Err(std::io::Error::other(format!(
                "holds {data_end} bytes, fewer than its header and names ({data_start}): start a new run"
            )));
        }
        let mut w = Self {
            file,
            path: path.to_path_buf(),
            cell,
            surface_only,
            entries: Vec::new(),
            data_end: data_start,
            frames: 0,
            particles: None,
        };
        w.rebuild(data_end)?;
        w.write_index()?;
        Ok(w)
    }

    /// The index of the frames that fill the file up to `data_end` (its particle count read
    /// from frame 0); `Err` when they are not whole frames of one layout.
    fn rebuild(&mut self, data_end: u64) -> std::io::Result<()> {
        if data_end == self.data_end {
            return Ok(());
        }
        let mut n = [0u8; 4];
        self.file.seek(SeekFrom::Start(self.data_end + N_OFFSET))?;
        self.file.read_exact(&mut n)?;
        let n = u64::from(u32::from_le_bytes(n));
        while self.data_end < data_end {
            let frame = frame_entries(self.frames, n, self.data_end);
            self.data_end += frame.iter().map(Entry::bytes).sum::<u64>();
            self.entries.extend(frame);
            self.frames += 1;
        }
        if self.data_end != data_end {
            return Err(std::io::Error::other(format!(
                "its {data_end} bytes of data are not whole frames of {n} particles (the file was \
                 changed after the checkpoint); start a new run"
            )));
        }
        self.particles = Some(n);
        Ok(())
    }

    /// Writes the index after the data and points the header at it.
    fn write_index(&mut self) -> std::io::Result<()> {
        let block = gsd::index_block(&self.entries);
        self.file.seek(SeekFrom::Start(self.data_end))?;
        self.file.write_all(&block)?;
        self.file.set_len(self.data_end + block.len() as u64)?;
        let names = gsd::namelist_block(&NAMES).len() as u64;
        let allocated = (block.len() as u64) / gsd::ENTRY_BYTES;
        self.file.seek(SeekFrom::Start(0))?;
        self.file.write_all(&gsd::header(APPLICATION, self.data_end, allocated, names))?;
        self.file.flush()
    }

    /// The positions (centred in the box), diameters and type ids of this frame's particles.
    fn particles(&self, obs: &Observation) -> (Vec<[f64; 2]>, Vec<f64>, Vec<u32>) {
        let gel = obs.state.gel();
        let spacing = gel.lattice().spacing;
        let [ox, oy] = self.origin();
        let mut pos: Vec<[f64; 2]> = if self.surface_only {
            obs.surface.iter().map(|s| [s.x - ox, s.y - oy]).collect()
        } else {
            gel.positions().map(|p| [p.x - ox, p.y - oy]).collect()
        };
        let beads = pos.len();
        pos.extend(obs.records.iter().map(|r| [r.state.pos.x - ox, r.state.pos.y - oy]));
        let mut diameter = vec![spacing; beads];
        diameter.extend(obs.cylinders.iter().map(|c| 2.0 * c.radius));
        let mut typeid = vec![0u32; beads];
        typeid.resize(pos.len(), 1);
        (pos, diameter, typeid)
    }

    /// The shift from the model's coordinates to the box-centred ones.
    fn origin(&self) -> [f64; 2] {
        [0.5 * self.cell[0], 0.5 * self.cell[1]]
    }

    fn write_frame(&mut self, obs: &Observation) -> std::io::Result<()> {
        let (pos, diameter, typeid) = self.particles(obs);
        let n = pos.len() as u64;
        if self.particles.is_some_and(|p| p != n) {
            return Err(std::io::Error::other(format!(
                "this frame has {n} particles, the file's frames {:?} (it belongs to another run)",
                self.particles
            )));
        }
        self.particles = Some(n);
        let entries = frame_entries(self.frames, n, self.data_end);
        let mut buf = Vec::with_capacity(entries.iter().map(Entry::bytes).sum::<u64>() as usize);
        for e in &entries {
            self.payload(e.id, obs, (&pos, &diameter, &typeid), &mut buf);
        }
        self.file.seek(SeekFrom::Start(self.data_end))?;
        self.file.write_all(&buf)?;
        self.data_end += buf.len() as u64;
        self.entries.extend(entries);
        self.frames += 1;
        self.write_index()
    }

    /// The bytes of chunk `id` (little-endian, row-major).
    fn payload(&self, id: u16, obs: &Observation, (pos, diameter, typeid): Particles, out: &mut Vec<u8>) {
        let f32s = |out: &mut Vec<u8>, v: &mut dyn Iterator<Item = f64>| {
            v.for_each(|x| out.extend_from_slice(&(x as f32).to_le_bytes()))
        };
        match id {
            0 => out.extend_from_slice(&obs.step.to_le_bytes()),
            1 => out.push(2),
            2 => f32s(out, &mut [self.cell[0], self.cell[1], 0.0, 0.0, 0.0, 0.0].into_iter()),
            3 => out.extend_from_slice(&(pos.len() as u32).to_le_bytes()),
            4 => TYPES.iter().for_each(|t| {
                let mut row = t.as_bytes().to_vec();
                row.resize(TYPE_WIDTH as usize, 0);
                out.extend_from_slice(&row);
            }),
            5 => typeid.iter().for_each(|t| out.extend_from_slice(&t.to_le_bytes())),
            6 => f32s(out, &mut diameter.iter().copied()),
            7 => f32s(out, &mut pos.iter().flat_map(|p| [p[0], p[1], 0.0])),
            8 => out.extend_from_slice(&obs.time.to_le_bytes()),
            _ => self.origin().iter().for_each(|o| out.extend_from_slice(&o.to_le_bytes())),
        }
    }
}

/// A frame's particles: positions, diameters, type ids.
type Particles<'a> = (&'a [[f64; 2]], &'a [f64], &'a [u32]);

impl Observer for GsdWriter {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if !obs.is_frame {
            return Ok(());
        }
        self.write_frame(obs).map_err(|e| RunError::Write { file: self.path.clone(), message: e.to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn later_frames_hold_only_step_positions_and_time() {
        let first = frame_entries(0, 5, 1000);
        assert_eq!(first.len(), NAMES.len());
        assert_eq!(first[3].location, 1000 + N_OFFSET, "particles/N where a resume reads it");
        let later = frame_entries(1, 5, 2000);
        assert_eq!(later.iter().map(|e| e.id).collect::<Vec<_>>(), EVERY_FRAME);
        assert_eq!(later.iter().map(Entry::bytes).sum::<u64>(), 8 + 5 * 12 + 8);
        let ids: Vec<u16> = first.iter().map(|e| e.id).collect();
        assert!(ids.windows(2).all(|w| w[0] < w[1]), "sorted by id within a frame: {ids:?}");
    }
}
