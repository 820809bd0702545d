//! Animated GIF movies of a run from its `frames.xyz` (the paper's Movies 4-6): every frame a
//! gel snapshot with one colour scale and one view for the whole movie.

use plotters::prelude::*;
use std::path::Path;

use super::figure::{err, Figure};
use super::init_fonts;
use super::snapshot::Snapshot;
use crate::analysis::frames::FrameReader;

/// How a movie is rendered.
pub struct MovieOptions {
    /// Width in pixels (the height follows from the view, at equal scales).
    pub width: u32,
    /// At most this many frames (evenly spaced; the last frame is always kept).
    pub max_frames: usize,
    /// Delay between frames, in milliseconds.
    pub frame_delay_ms: u32,
}

impl Default for MovieOptions {
    fn default() -> Self {
        Self { width: 960, max_frames: 200, frame_delay_ms: 80 }
    }
}

/// Renders `xyz` into `gif`; `progress(done, total)` after each frame. Returns the frame count.
pub fn render_gif(
    xyz: &Path,
    gif: &Path,
    title: &str,
    opts: &MovieOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<usize, String> {
    init_fonts();
    // First pass: how many frames, and the largest |dy| (the colour scale).
    let mut reader = FrameReader::open(xyz).map_err(err)?;
    let (mut count, mut dy_max) = (0usize, 0.0f64);
    let mut first = None;
    while let Some(f) = reader.next_frame(true).map_err(err)? {
        dy_max = f.beads.iter().map(|b| b.2.abs()).fold(dy_max, f64::max);
        if first.is_none() {
            first = Some(f);
        }
        count += 1;
    }
    let first = first.ok_or_else(|| format!("{}: holds no frame", xyz.display()))?;
    let stride = count.div_ceil(opts.max_frames.max(1)).max(1);
    let view = Snapshot::whole(&first, String::new(), dy_max);
    let (x_range, y_range) = (view.x_range, view.y_range);
    let size = view.size_for_width(opts.width);
    let total = (count - 1) / stride + 1 + usize::from((count - 1) % stride != 0);
    let root = BitMapBackend::gif(gif, size, opts.frame_delay_ms)
        .map_err(|e| format!("{}: {e}", gif.display()))?
        .into_drawing_area();
    let mut reader = FrameReader::open(xyz).map_err(err)?;
    let (mut k, mut done) = (0usize, 0usize);
    while let Some(frame) = reader.next_frame(k % stride == 0 || k + 1 == count).map_err(err)? {
        if k % stride == 0 || k + 1 == count {
            root.fill(&WHITE).map_err(err)?;
            let snap = Snapshot {
                frame: &frame,
                title: format!("{title}   t = {:.1}", frame.time),
                dy_scale: dy_max,
                x_range,
                y_range,
            };
            snap.draw(&root)?;
            root.present().map_err(|e| format!("{}: {e}", gif.display()))?;
            done += 1;
            progress(done, total);
        }
        k += 1;
    }
    Ok(done)
}
