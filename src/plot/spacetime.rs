//! Fig. 3: the space-time plot of a many-cylinder run, each cylinder's squeezed position
//! `x_i - (diameters to its left)` against t, so that cylinders in contact share one line.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{
    axis_label, bounds, caption, err, legend, padded, series_colour, tick_label, DrawResult, Figure,
};
use crate::analysis::history::ClusterHistory;

/// Fig. 3 of one run.
pub struct SpacetimeFigure<'a> {
    /// The run's cluster history (its `spacetime` series).
    pub history: &'a ClusterHistory,
    /// The figure's caption.
    pub title: String,
}

impl Figure for SpacetimeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let st = &self.history.spacetime;
        let n = st.first().map_or(0, |f| f.1.len());
        let (t0, t1) = bounds(st.iter().map(|f| f.0));
        let (s0, s1) = bounds(st.iter().flat_map(|f| f.1.iter().copied()));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(padded(t0, t1), padded(s0, s1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time t (simulation time units)")
            .y_desc("x_i - sum of diameters left of i (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .draw()
            .map_err(err)?;
        for i in 0..n {
            let c = series_colour(i);
            chart
                .draw_series(LineSeries::new(st.iter().map(|f| (f.0, f.1[i])), c.stroke_width(3)))
                .map_err(err)?
                .label(format!("cylinder i = {i} (from the left)"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(3)));
        }
        // Cluster-formation events as dotted vertical marks.
        for e in &self.history.events {
            chart
                .draw_series(DashedLineSeries::new(
                    [(e.t, s0), (e.t, s1)],
                    4,
                    6,
                    BLACK.mix(0.4).stroke_width(1),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(err)?
            .label("a cluster forms (dashed)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.4).stroke_width(1)));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}
