//! The angle between two rods' axes in the horizontal plane against time (the reading is in
//! `analysis::slab_rods`), with each rod's heading, so which rod turns shows, and the heading
//! of the rod run alone when the analysis has one, so what the neighbour adds shows.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use super::figure::{axis_label, bounds, caption, err, legend, padded, save, series_colour, tick_label};
use super::figure::{DrawResult, Figure};
use super::FIGURE_SIZE;
use crate::analysis::slab_rods::RodPair;

/// A series of the figure: its label, points and stroke width.
type Line = (String, Vec<(f64, f64)>, u32);

/// The rods' angle against time.
pub struct RodAngleFigure<'a> {
    /// The rods' analysis.
    pub rods: &'a RodPair,
    /// The figure's caption.
    pub title: String,
}

/// Draws `rod_angle.png` and `.svg` into `dir`; returns both paths.
pub fn draw_rod_angle(rods: &RodPair, dir: &Path, run: &str) -> Result<Vec<PathBuf>, String> {
    let fig = RodAngleFigure { rods, title: format!("angle between the rods ({run})") };
    save(&fig, &dir.join("rod_angle"), FIGURE_SIZE)
}

impl Figure for RodAngleFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let s = &self.rods.series;
        let (t0, t1) = bounds(s.iter().map(|p| p.t));
        let alone = self.rods.alone.as_ref();
        let alone_headings = alone.map_or(&[][..], |a| &a.headings[..]);
        let (y0, y1) = bounds(
            s.iter()
                .flat_map(|p| [p.angle, p.headings[0], p.headings[1]])
                .chain(alone_headings.iter().map(|h| h[1])),
        );
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(padded(t0, t1), padded(y0.min(0.0), y1.max(0.0)))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time t (simulation time units)")
            .y_desc("angle in the horizontal plane (degrees)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .draw()
            .map_err(err)?;
        let ids = self.rods.ids;
        let mut lines: Vec<Line> = vec![
            (
                format!("angle: rod {} less rod {}", ids[1], ids[0]),
                s.iter().map(|p| (p.t, p.angle)).collect(),
                4,
            ),
            (format!("heading of rod {}", ids[0]), s.iter().map(|p| (p.t, p.headings[0])).collect(), 2),
            (format!("heading of rod {}", ids[1]), s.iter().map(|p| (p.t, p.headings[1])).collect(), 2),
        ];
        if let Some(a) = alone {
            let points = alone_headings.iter().filter(|h| h[0] <= t1).map(|h| (h[0], h[1])).collect();
            lines.push((format!("heading of rod {} alone (--reference)", a.id), points, 2));
        }
        for (k, (label, points, width)) in lines.into_iter().enumerate() {
            let colour = series_colour(k);
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(width)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(width)));
        }
        legend(&mut chart, SeriesLabelPosition::MiddleRight)
    }
}
