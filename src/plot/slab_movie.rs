//! Animated GIF of a 3D run: the top view of the height field with the bodies at every
//! output time of `surface.csv`, one colour scale and one view for the whole movie (the 3D
//! form of `movie`, with its options and frame selection).

use plotters::prelude::*;
use std::path::Path;

use super::figure::{err, Figure};
use super::init_fonts;
use super::movie::MovieOptions;
use super::slab_data::SlabRun;
use super::slab_top::{CellMap, HeightScale, TopView};

/// The output times a movie of `count` shows, at most `max` of them (evenly spaced, the last
/// always kept), as `movie::render_gif` picks them.
pub fn movie_frames(count: usize, max: usize) -> Vec<usize> {
    let stride = count.div_ceil(max.max(1)).max(1);
    (0..count).filter(|k| k % stride == 0 || k + 1 == count).collect()
}

/// Renders the 3D run folder `dir` into `gif`; `progress(done, total)` after each frame.
/// Returns the frame count.
pub fn render_slab_gif(
    dir: &Path,
    gif: &Path,
    title: &str,
    opts: &MovieOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<usize, String> {
    init_fonts();
    let run = SlabRun::read(dir)?;
    let picked = movie_frames(run.frames.len(), opts.max_frames);
    let cells = CellMap::new(&run.frames[0].beads, run.spacing);
    let scale = HeightScale::of(&run.frames);
    let view = |k: usize| TopView {
        frame: &run.frames[k],
        cells: &cells,
        scale,
        title: format!("{title}   t = {:.1}", run.frames[k].t),
    };
    let size = view(0).size_for_width(opts.width);
    let root = BitMapBackend::gif(gif, size, opts.frame_delay_ms)
        .map_err(|e| format!("{}: {e}", gif.display()))?
        .into_drawing_area();
    for (done, &k) in picked.iter().enumerate() {
        root.fill(&WHITE).map_err(err)?;
        view(k).draw(&root)?;
        root.present().map_err(|e| format!("{}: {e}", gif.display()))?;
        progress(done + 1, picked.len());
    }
    Ok(picked.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames kept are evenly spaced and end with the last, at most one over `max`
    /// (the last kept besides the stride's), as the 2D movie does.
    #[test]
    fn frames_are_evenly_spaced_and_end_with_the_last() {
        assert_eq!(movie_frames(5, 200), [0, 1, 2, 3, 4]);
        assert_eq!(movie_frames(10, 4), [0, 3, 6, 9]);
        assert_eq!(movie_frames(11, 5), [0, 3, 6, 9, 10]);
        assert_eq!(movie_frames(41, 2), [0, 21, 40]);
    }
}
