//! The lone sphere's radial profile (`analysis::radial`): the rings' mean heights with their
//! standard errors, the fit window shaded, the contact radius, and the exponential and K0
//! laws over the window, each labelled with its length ± its standard error and its R^2.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{
    axis_label, bounds, caption, decimals_for, err, legend, padded, tick_label, DrawResult, Figure,
};
use crate::analysis::bessel::k0;
use crate::analysis::radial::{LawFit, RadialProfile};

const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);
const GREEN: RGBColor = RGBColor(44, 160, 44);

/// The radial profile figure.
pub struct RadialFigure<'a> {
    /// The analysed profile.
    pub profile: &'a RadialProfile,
    /// The figure's caption.
    pub title: String,
}

/// A law's legend text: its length ± standard error and R^2 (3 and 4 decimals).
pub fn law_label(f: &LawFit) -> String {
    let (form, name) = if f.law == "bessel_k0" { ("-A K0(r/l)", "l") } else { ("-A exp(-r/Lc)", "Lc") };
    format!("{form}: {name} = {:.3} ± {:.3}, R^2 = {:.4}", f.length, f.length_se, f.r_squared)
}

impl Figure for RadialFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let p = self.profile;
        let rmax = p.rings.iter().map(|g| g.r).fold(p.window[1], f64::max);
        let (y0, y1) = bounds(p.rings.iter().flat_map(|g| [g.height - g.height_se, g.height + g.height_se]));
        let (y0, y1) = (y0.min(0.0), y1.max(0.0));
        let decimals = decimals_for(y1 - y0);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, caption())
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(120)
            // Room below the dent for the legend.
            .build_cartesian_2d(0.0..rmax * 1.03, (y0 - 0.6 * (y1 - y0))..padded(y0, y1).end)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("r, distance from the sphere's centre in the plane (bead units)")
            .y_desc("ring mean height xi (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .y_label_formatter(&|v| format!("{v:.*}", decimals, v = v))
            .draw()
            .map_err(err)?;
        let [w0, w1] = p.window;
        let shade = RGBColor(255, 220, 150).mix(0.35).filled();
        chart
            .draw_series(std::iter::once(Rectangle::new([(w0, y0), (w1, y1)], shade)))
            .map_err(err)?
            .label(format!("fit window {w0:.2} <= r <= {w1:.2}"))
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], shade));
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(
                [(p.contact_radius, y0), (p.contact_radius, y1)],
                8,
                6,
                grey.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("contact radius {:.2}", p.contact_radius))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
        // Each ring's bar spans mean ± standard error (plotters' ErrorBar needs a feature).
        let bars = p.rings.iter().map(|g| {
            PathElement::new(
                [(g.r, g.height - g.height_se), (g.r, g.height + g.height_se)],
                BLUE.stroke_width(2),
            )
        });
        chart.draw_series(bars).map_err(err)?;
        chart
            .draw_series(p.rings.iter().map(|g| Circle::new((g.r, g.height), 4, BLUE.filled())))
            .map_err(err)?
            .label(format!("rings of width {:.2} (mean ± standard error)", p.ring_width))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, BLUE.filled()));
        self.curves(&mut chart)?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A law's curve: xi at r for a fit.
type Law = fn(f64, &LawFit) -> f64;

impl RadialFigure<'_> {
    /// Both laws over the window, and the verdict as a legend line.
    fn curves<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> DrawResult {
        let p = self.profile;
        let [w0, w1] = p.window;
        let laws: [(&LawFit, RGBColor, Law); 2] = [
            (&p.exponential, RED, |r, f| -f.amplitude * (-r / f.length).exp()),
            (&p.bessel_k0, GREEN, |r, f| -f.amplitude * k0(r / f.length)),
        ];
        for (fit, colour, eval) in laws {
            let curve = (0..=200).map(|k| {
                let r = w0 + (w1 - w0) * k as f64 / 200.0;
                (r, eval(r, fit))
            });
            // The K0 curve dashed: the two laws often lie on each other.
            let style = colour.stroke_width(3);
            let drawn = if fit.law == "bessel_k0" {
                chart.draw_series(DashedLineSeries::new(curve, 10, 8, style))
            } else {
                chart.draw_series(LineSeries::new(curve, style))
            };
            drawn
                .map_err(err)?
                .label(law_label(fit))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(err)?
            .label(format!("better (smaller residual sum): {}", p.better))
            .legend(|(x, y)| Circle::new((x + 10, y), 0, WHITE));
        Ok(())
    }
}
