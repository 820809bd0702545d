//! The figures of a 3D run folder, drawn into it: the top view of the height field with the
//! bodies (`fig3d_topview`), a cross-section through the first body (`fig3d_section`) and,
//! for a lone sphere analysed, its radial profile with both laws (`fig3d_radial`); and the
//! snapshot and the cross-section through any body that `cheerios render` draws.

use std::path::{Path, PathBuf};

use super::figure::save;
use super::slab_data::SlabRun;
use super::slab_radial::RadialFigure;
use super::slab_section::Section;
use super::slab_top::{CellMap, HeightScale, TopView};
use super::FIGURE_SIZE;
use crate::analysis::radial::RadialProfile;

/// Draws the figures of the 3D run folder `dir` (run `name`) at its last output time, the
/// radial profile when given; returns the files written.
pub fn draw_for_slab_run(
    dir: &Path,
    radial: Option<&RadialProfile>,
    name: &str,
) -> Result<Vec<PathBuf>, String> {
    let run = SlabRun::read(dir)?;
    let mut out = top_view(&run, None, &dir.join("fig3d_topview"), name)?;
    if !run.frame_at(None).bodies.is_empty() {
        out.extend(save(&section_of(&run, 0, name)?, &dir.join("fig3d_section"), FIGURE_SIZE)?);
    }
    if let Some(p) = radial {
        let fig = RadialFigure {
            profile: p,
            title: format!("radial profile around the sphere ({name}), t = {:.1}", p.time),
        };
        out.extend(save(&fig, &dir.join("fig3d_radial"), FIGURE_SIZE)?);
    }
    Ok(out)
}

/// The cross-section through body `body` (its index in bodies.csv) at the last output time:
/// along x, through the top-layer row nearest the body's z. `Err` when the run has no such
/// body, naming the bodies it has.
pub fn section_of<'a>(run: &'a SlabRun, body: usize, name: &str) -> Result<Section<'a>, String> {
    let frame = run.frame_at(None);
    let Some(b) = frame.bodies.get(body) else {
        return Err(match frame.bodies.len() {
            0 => format!("body {body}: the run has no bodies"),
            n => format!("body {body}: the run has {n} bodies, numbered 0 to {}", n - 1),
        });
    };
    Ok(Section {
        frame,
        body,
        spacing: run.spacing,
        surface_y: run.surface_y,
        title: format!("cross-section through body {} ({name}), t = {:.1}", b.id, frame.t),
    })
}

/// `cheerios render`'s cross-section of a 3D run through body `body` at its last output time
/// (PNG and SVG at `stem`; `section_of`'s error for a body it does not have).
pub fn draw_section(run: &SlabRun, body: usize, stem: &Path, name: &str) -> Result<Vec<PathBuf>, String> {
    save(&section_of(run, body, name)?, stem, FIGURE_SIZE)
}

/// The top view (PNG and SVG at `stem`) of the output time nearest `t`, or the last.
pub fn top_view(run: &SlabRun, t: Option<f64>, stem: &Path, name: &str) -> Result<Vec<PathBuf>, String> {
    let frame = run.frame_at(t);
    let cells = CellMap::new(&frame.beads, run.spacing);
    let view = TopView {
        frame,
        cells: &cells,
        scale: HeightScale::of([frame]),
        title: format!("height field from above ({name}), t = {:.1}", frame.t),
    };
    save(&view, stem, view.size_for_width(FIGURE_SIZE.0))
}

/// `cheerios render`'s snapshot of a 3D run folder: the top view at its last output time.
pub fn snapshot_of_slab(dir: &Path, stem: &Path, name: &str) -> Result<Vec<PathBuf>, String> {
    top_view(&SlabRun::read(dir)?, None, stem, name)
}
