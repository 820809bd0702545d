//! The 3D Fig. 2C: each of two spheres' depth under its centre against the gap between them
//! (the reading is in `analysis::slab_pair`), with the lone sphere's settling depth on the
//! same slab when the analysis has a reference, so how much deeper the dents' overlap sinks
//! them shows.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use super::figure::{axis_label, bounds, caption, err, legend, padded, save, series_colour, tick_label};
use super::figure::{DrawResult, Figure};
use super::FIGURE_SIZE;
use crate::analysis::slab_pair::SpherePair;

/// Two spheres' depths against their gap.
pub struct PairDepthFigure<'a> {
    /// The pair's analysis.
    pub pair: &'a SpherePair,
    /// The figure's caption.
    pub title: String,
}

/// Draws `fig3d_depth.png` and `.svg` into `dir`; returns both paths (none for a pair with no
/// output time after t = 0 with a height field).
pub fn draw_pair_depth(pair: &SpherePair, dir: &Path, run: &str) -> Result<Vec<PathBuf>, String> {
    if !pair.depth.iter().any(|p| p.t > 0.0) {
        return Ok(Vec::new());
    }
    let fig = PairDepthFigure { pair, title: format!("depth against gap, two spheres ({run})") };
    save(&fig, &dir.join("fig3d_depth"), FIGURE_SIZE)
}

impl Figure for PairDepthFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        // From the first output time on: at t = 0 the spheres have not yet sunk.
        let s: Vec<_> = self.pair.depth.iter().filter(|p| p.t > 0.0).collect();
        let lone = self.pair.lone_depth;
        let (x0, x1) = bounds(s.iter().map(|p| p.gap));
        let (y0, y1) = bounds(s.iter().flat_map(|p| p.depths).chain(lone));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(padded(x0.min(0.0), x1), padded(y0, y1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("gap between the spheres' surfaces, l (bead units)")
            .y_desc("depth under the centre (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .y_label_formatter(&|v| format!("{v:.5}"))
            .draw()
            .map_err(err)?;
        for k in 0..2 {
            let colour = series_colour(k);
            chart
                .draw_series(s.iter().map(|p| Circle::new((p.gap, p.depths[k]), 4, colour.filled())))
                .map_err(err)?
                .label(format!("sphere {k}, every output time"))
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
        }
        if let Some(h) = lone {
            let colour = series_colour(2);
            chart
                .draw_series(LineSeries::new([(x0.min(0.0), h), (x1, h)], colour.stroke_width(2)))
                .map_err(err)?
                .label(format!("lone sphere on the same slab, {h:.5}"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::LowerLeft)
    }
}
