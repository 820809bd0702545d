//! Fig. 2B: the surface profile around one cylinder with its exponential fit and fit window,
//! and beside it the local decay length along d.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{axis_label, bounds, caption, err, legend, padded, tick_label, DrawResult, Figure};
use crate::analysis::profile::ProfileAnalysis;

/// Fig. 2B of one profile.
pub struct ProfileFigure<'a> {
    /// The analysed profile.
    pub profile: &'a ProfileAnalysis,
    /// The figure's caption.
    pub title: String,
}

impl Figure for ProfileFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (left, right) = root.split_horizontally((root.dim_in_pixel().0 as f64 * 0.62) as u32);
        self.draw_profile(&left)?;
        self.draw_local(&right)
    }
}

/// A chart in bead units on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);

impl ProfileFigure<'_> {
    /// Left: the top-row beads, the fit window shaded, and the fitted exponential.
    fn draw_profile<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let p = self.profile;
        let (x0, x1) = bounds(p.points.iter().map(|q| q.0));
        let (y0, y1) = bounds(p.points.iter().map(|q| q.1));
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(110)
            // Room below the dent for the legend.
            .build_cartesian_2d(
                padded(x0, x1),
                (y0 - 0.45 * (y1.max(0.0) - y0))..(y1.max(0.0) + 0.05 * (y1.max(0.0) - y0)),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x - x_c (bead units)")
            .y_desc("surface displacement xi (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .y_label_formatter(&|v| format!("{v:.3}"))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(err)?;
        let [d0, d1] = p.window;
        let shade = RGBColor(255, 220, 150).mix(0.35).filled();
        let (ylo, yhi) = (y0 - 0.05 * (y1 - y0).abs(), y1.max(0.0));
        for (a, b) in [(-d1, -d0), (d0, d1)] {
            chart.draw_series(std::iter::once(Rectangle::new([(a, ylo), (b, yhi)], shade))).map_err(err)?;
        }
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(err)?
            .label(format!("fit window {d0:.1} <= |d| <= {d1:.1}"))
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], shade));
        chart
            .draw_series(p.points.iter().map(|&(x, y)| Circle::new((x, y), 4, BLUE.filled())))
            .map_err(err)?
            .label("top-row beads (simulation)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, BLUE.filled()));
        self.fit_curves(&mut chart)?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }

    /// The fitted exponential over the window on both sides, and the legend entry of A and
    /// of Lc's spread over the other windows.
    fn fit_curves<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> DrawResult {
        let p = self.profile;
        let fit = p.fit;
        let spread = p.window_sensitivity.decay_length_range;
        let [d0, d1] = p.window;
        for side in [1.0, -1.0] {
            let curve = (0..=200).map(|k| {
                let d = d0 + (d1 - d0) * k as f64 / 200.0;
                (side * d, fit.eval(d))
            });
            let s = chart.draw_series(LineSeries::new(curve, RED.stroke_width(3))).map_err(err)?;
            if side > 0.0 {
                s.label(format!(
                    "fit -A exp(-|d|/Lc): Lc = {:.2} ± {:.2}, R^2 = {:.4}",
                    fit.decay_length, fit.decay_length_se, fit.r_squared
                ))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(3)));
            }
        }
        let band = RED.mix(0.15).filled();
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(err)?
            .label(format!(
                "A = {:.4} ± {:.4}; Lc {:.2}-{:.2} over other windows",
                fit.amplitude, fit.amplitude_se, spread[0], spread[1]
            ))
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], band));
        Ok(())
    }

    /// Right: local decay length -xi / xi' against d, with the fitted Lc and its spread.
    fn draw_local<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let p = self.profile;
        let fit = p.fit;
        let spread = p.window_sensitivity.decay_length_range;
        let [d0, d1] = p.window;
        let band = RED.mix(0.15).filled();
        let local: Vec<(f64, f64)> = p
            .local_decay_length
            .iter()
            .copied()
            .filter(|&(_, l)| l > 0.0 && l < 5.0 * fit.decay_length)
            .collect();
        let (l0, l1) = bounds(local.iter().map(|q| q.1).chain([fit.decay_length]));
        let dmax = p.points.iter().map(|q| q.0.abs()).fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(area)
            .caption("local decay length", caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..dmax, padded(l0.min(0.0), l1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("d = |x - x_c| (bead units)")
            .y_desc("-xi / (dxi/dd) (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .x_labels(6)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(local.iter().map(|&(d, l)| Circle::new((d, l), 3, BLUE.filled())))
            .map_err(err)?
            .label("local, both sides")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, BLUE.filled()));
        chart
            .draw_series(std::iter::once(Rectangle::new([(d0, spread[0]), (d1, spread[1])], band)))
            .map_err(err)?
            .label("Lc, other windows")
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], band));
        chart
            .draw_series(LineSeries::new(
                [(d0, fit.decay_length), (d1, fit.decay_length)],
                RED.stroke_width(3),
            ))
            .map_err(err)?
            .label("fitted Lc over the window")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::LowerLeft)
    }
}
