//! Fig. 2D: the linearised coalescence law `exp(l_inf/Lc) - exp(l/Lc)` against t, with its
//! least-squares line over the fit window and the slope the lone-cylinder profile predicts.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{axis_label, bounds, caption, err, legend, padded, tick_label, DrawResult, Figure};
use crate::analysis::coalescence::CoalescenceLaw;

/// Fig. 2D of one run.
pub struct CoalescenceFigure<'a> {
    /// The measured law.
    pub law: &'a CoalescenceLaw,
    /// The figure's caption.
    pub title: String,
}

impl Figure for CoalescenceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let l = self.law;
        let (t0, t1) = bounds(l.series.iter().map(|q| q.0));
        let (y0, y1) = bounds(l.series.iter().map(|q| q.2));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(padded(t0, t1), padded(y0.min(0.0), y1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time t (simulation time units)")
            .y_desc("exp(l_inf/Lc) - exp(l/Lc) (dimensionless)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .draw()
            .map_err(err)?;
        let blue = RGBColor(31, 119, 180);
        // Every output time is a point; thin them so that markers stay distinct.
        let every = (l.series.len() / 150).max(1);
        chart
            .draw_series(l.series.iter().step_by(every).map(|q| Circle::new((q.0, q.2), 4, blue.filled())))
            .map_err(err)?
            .label(format!("two-cylinder run, Lc = {:.2}, l_inf = {:.2}", l.decay_length, l.l_inf))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, blue.filled()));
        fit_lines(&mut chart, l)?;
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}

/// The least-squares line over the fit window and, from its start, the predicted slope.
fn fit_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    l: &CoalescenceLaw,
) -> DrawResult {
    let [w0, w1] = l.window;
    let red = RGBColor(214, 39, 40);
    let f = l.fit;
    chart
        .draw_series(LineSeries::new(
            [(w0, f.slope * w0 + f.intercept), (w1, f.slope * w1 + f.intercept)],
            red.stroke_width(3),
        ))
        .map_err(err)?
        .label(format!("least squares: slope {:.3e} ± {:.1e}, R^2 = {:.4}", f.slope, f.slope_se, f.r_squared))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(3)));
    let green = RGBColor(44, 160, 44);
    let y_start = f.slope * w0 + f.intercept;
    chart
        .draw_series(DashedLineSeries::new(
            [(w0, y_start), (w1, y_start + l.predicted_slope * (w1 - w0))],
            12,
            8,
            green.stroke_width(3),
        ))
        .map_err(err)?
        .label(format!(
            "predicted 2WA exp(-2R/Lc)/(zeta Lc^2) = {:.3e}; ratio {:.3} ({:.3}-{:.3} over Lc windows)",
            l.predicted_slope, l.slope_ratio, l.slope_ratio_window_range[0], l.slope_ratio_window_range[1]
        ))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], green.stroke_width(3)));
    Ok(())
}
