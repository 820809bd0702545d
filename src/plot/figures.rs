//! The figures of one analysed run, drawn into its folder: Fig. 2B (the lone-cylinder
//! profile), Figs. 2C and 2D for two cylinders, Fig. 3 for more, and a snapshot of the last
//! frame when the run wrote `frames.xyz`; for a 3D run, those of `draw_for_slab`.

use std::path::{Path, PathBuf};

use super::coalescence::CoalescenceFigure;
use super::depth::DepthFigure;
use super::figure::save;
use super::profile::ProfileFigure;
use super::rod_angle::draw_rod_angle;
use super::slab::draw_for_slab_run;
use super::slab_depth::draw_pair_depth;
use super::snapshot::Snapshot;
use super::spacetime::SpacetimeFigure;
use super::FIGURE_SIZE;
use crate::analysis::frames::FrameReader;
use crate::analysis::slab::SlabAnalysis;
use crate::analysis::Analysis;

/// Draws every figure that fits the run; returns the files written.
pub fn draw_for_run(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let title = |what: &str| format!("{what} ({})", a.run);
    let profile_title = if a.cylinders == 1 {
        title("Fig. 2B: surface profile")
    } else {
        title("Fig. 2B: lone-cylinder profile")
    };
    let mut put = |fig: &dyn Fn(&Path) -> Result<Vec<PathBuf>, String>, stem: &str| -> Result<(), String> {
        out.extend(fig(&dir.join(stem))?);
        Ok(())
    };
    put(
        &|p| {
            save(
                &ProfileFigure { profile: &a.reference.profile, title: profile_title.clone() },
                p,
                FIGURE_SIZE,
            )
        },
        "fig2b_profile",
    )?;
    if let Some(d) = &a.depth_vs_gap {
        let title = title("Fig. 2C: settling depth against gap");
        put(&|p| save(&DepthFigure { depth: d, title: title.clone() }, p, FIGURE_SIZE), "fig2c_depth")?;
    }
    if let Some(l) = &a.coalescence {
        let title = title("Fig. 2D: coalescence law");
        put(
            &|p| save(&CoalescenceFigure { law: l, title: title.clone() }, p, FIGURE_SIZE),
            "fig2d_coalescence",
        )?;
    }
    if let Some(h) = &a.clusters {
        let title = title("Fig. 3: space-time plot");
        put(
            &|p| save(&SpacetimeFigure { history: h, title: title.clone() }, p, FIGURE_SIZE),
            "fig3_spacetime",
        )?;
    }
    let xyz = dir.join("frames.xyz");
    if xyz.is_file() {
        out.extend(snapshot_of_last_frame(&xyz, &dir.join("snapshot"), &a.run)?);
    }
    Ok(out)
}

/// Draws every figure that fits an analysed 3D run into its folder (`cheerios analyze` and
/// Python's `analyze(write=True)`); returns the files written.
pub fn draw_for_slab(a: &SlabAnalysis, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = draw_for_slab_run(dir, a.radial.as_ref(), &a.run)?;
    if let Some(p) = &a.pair {
        out.extend(draw_pair_depth(p, dir, &a.run)?);
    }
    if let Some(r) = &a.rods {
        out.extend(draw_rod_angle(r, dir, &a.run)?);
    }
    Ok(out)
}

/// A snapshot (PNG and SVG) of the last frame of a frames.xyz file.
pub fn snapshot_of_last_frame(xyz: &Path, stem: &Path, name: &str) -> Result<Vec<PathBuf>, String> {
    let mut reader = FrameReader::open(xyz).map_err(|e| e.to_string())?;
    let mut last = None;
    while let Some(f) = reader.next_frame(true).map_err(|e| e.to_string())? {
        last = Some(f);
    }
    let frame = last.ok_or_else(|| format!("{}: holds no frame", xyz.display()))?;
    let dy = frame.beads.iter().map(|b| b.2.abs()).fold(0.0, f64::max);
    let snap = Snapshot::whole(&frame, format!("gel snapshot ({name}), t = {:.1}", frame.time), dy);
    let size = snap.size_for_width(FIGURE_SIZE.0);
    save(&snap, stem, size)
}
