//! Fig. 2C: how much deeper a cylinder sits at contact than at gap l, in units of a lone
//! cylinder's dent, against l / Lc (the reading is in `analysis::depth`), with the prediction
//! of superposed lone-cylinder profiles.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{axis_label, bounds, caption, err, legend, padded, tick_label, DrawResult, Figure};
use crate::analysis::depth::DepthVsGap;

/// Fig. 2C of one run.
pub struct DepthFigure<'a> {
    /// The measured series.
    pub depth: &'a DepthVsGap,
    /// The figure's caption.
    pub title: String,
}

impl Figure for DepthFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let s = &self.depth.series;
        let (x0, x1) = bounds(s.iter().map(|q| q.1));
        let (y0, y1) = bounds(s.iter().flat_map(|q| [q.2, q.3]));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(padded(x0.min(0.0), x1), padded(y0.min(0.0), y1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("gap / decay length, l / Lc (dimensionless)")
            .y_desc("(delta(0) - delta(l)) / h(0) (dimensionless)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .y_label_formatter(&|v| format!("{v:.3}"))
            .draw()
            .map_err(err)?;
        let blue = RGBColor(31, 119, 180);
        chart
            .draw_series(s.iter().map(|q| Circle::new((q.1, q.2), 4, blue.filled())))
            .map_err(err)?
            .label("two-cylinder run (centre heights)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, blue.filled()));
        let red = RGBColor(214, 39, 40);
        let mut pred: Vec<(f64, f64)> = s.iter().map(|q| (q.1, q.3)).collect();
        pred.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pred, red.stroke_width(3)))
            .map_err(err)?
            .label(format!(
                "superposed lone profiles, Lc = {:.2}, h(0) = {:.4}",
                self.depth.decay_length, self.depth.lone_depth
            ))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }
}
