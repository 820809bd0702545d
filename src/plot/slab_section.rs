//! A cross-section of a 3D run through one body: the height along x of the top-layer row of
//! beads nearest the body's z, and the body's outline seen along z (its centre height above
//! the unloaded surface, radius R; a rod's axis projected on the x-y plane): above at one
//! scale for both, below the heights magnified with the body's extent in x shaded.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{axis_label, bounds, caption, err, legend, padded, tick_label, DrawResult, Figure};
use super::slab_data::{SlabBody, SlabFrame};
use super::slab_top::{capsule, OUTLINE};
use crate::io::format::HeightRow;

const BLUE: RGBColor = RGBColor(31, 119, 180);

/// The cross-section through `frame.bodies[body]`.
pub struct Section<'a> {
    /// The frame drawn.
    pub frame: &'a SlabFrame,
    /// Index of the body cut through.
    pub body: usize,
    /// The lattice spacing (a row is the beads within a quarter of it in z).
    pub spacing: f64,
    /// The unloaded top layer's y.
    pub surface_y: f64,
    /// The figure's caption.
    pub title: String,
}

impl Section<'_> {
    /// The row of beads nearest the body's z, in x order, and that row's z.
    pub fn row(&self) -> (Vec<&HeightRow>, f64) {
        let zb = self.frame.bodies[self.body].centre[2];
        let beads = &self.frame.beads;
        let z0 =
            beads.iter().map(|b| b.z).min_by(|a, b| (a - zb).abs().total_cmp(&(b - zb).abs())).unwrap_or(zb);
        let mut row: Vec<&HeightRow> =
            beads.iter().filter(|b| (b.z - z0).abs() < 0.25 * self.spacing).collect();
        row.sort_by(|a, b| a.x.total_cmp(&b.x));
        (row, z0)
    }

    /// The outline of `b` seen along z, in (x, height above the unloaded surface).
    fn outline(&self, b: &SlabBody) -> Vec<(f64, f64)> {
        let [p, q] = b.segment(0, 1);
        capsule([(p.0, p.1 - self.surface_y), (q.0, q.1 - self.surface_y)], b.radius)
    }
}

impl Figure for Section<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let h = root.dim_in_pixel().1;
        let titled = root.titled(&self.title, caption()).map_err(err)?;
        let (upper, lower) = titled.split_vertically((h as f64 * 0.36) as u32);
        let (row, z0) = self.row();
        let pts: Vec<(f64, f64)> = row.iter().map(|h| (h.x, h.height)).collect();
        self.side_view(&upper, &pts)?;
        self.profile(&lower, &pts, z0)
    }
}

/// A chart in bead units on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl Section<'_> {
    /// Upper panel: the row and the body's outline at one scale (height axis from the dent
    /// to the body's top), so where the body sits over the surface shows.
    fn side_view<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, pts: &[(f64, f64)]) -> DrawResult {
        let b = &self.frame.bodies[self.body];
        let outline = self.outline(b);
        let (x0, x1) = bounds(pts.iter().map(|p| p.0));
        let (y0, y1) = bounds(pts.iter().map(|p| p.1).chain(outline.iter().map(|p| p.1)));
        let mut chart = axes(area, padded(x0, x1), padded(y0, y1), "height (bead units)", 1)?;
        chart.draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2))).map_err(err)?;
        chart
            .draw_series(LineSeries::new(outline, OUTLINE.stroke_width(3)))
            .map_err(err)?
            .label(format!("body {} seen along z (R = {:.2}), centre z = {:.2}", b.id, b.radius, b.centre[2]))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], OUTLINE.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }

    /// Lower panel: the row's heights magnified, the body's extent in x shaded.
    fn profile<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pts: &[(f64, f64)],
        z0: f64,
    ) -> DrawResult {
        let b = &self.frame.bodies[self.body];
        let (x0, x1) = bounds(pts.iter().map(|p| p.0));
        let (h0, h1) = bounds(pts.iter().map(|p| p.1).chain([0.0]));
        let decimals = crate::plot::figure::decimals_for(h1 - h0);
        let mut chart = axes(
            area,
            padded(x0, x1),
            (h0 - 0.6 * (h1 - h0))..padded(h0, h1).end,
            "height xi (bead units)",
            decimals,
        )?;
        let [(a, _), (c, _)] = b.segment(0, 1);
        let band = OUTLINE.mix(0.12).filled();
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a.min(c) - b.radius, h0), (a.max(c) + b.radius, h1)],
                band,
            )))
            .map_err(err)?
            .label(format!("under body {} (x within R of its axis)", b.id))
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], band));
        chart.draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2))).map_err(err)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
            .map_err(err)?
            .label(format!("top-layer row at z = {z0:.2} ({} beads)", pts.len()))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, BLUE.filled()));
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }
}

/// The axes of a panel: x and `y_desc` in bead units, y ticks with `decimals`.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    y_desc: &str,
    decimals: usize,
) -> Result<Chart<'a, DB>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(120)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (bead units)")
        .y_desc(y_desc)
        .axis_desc_style(axis_label())
        .label_style(tick_label())
        .y_label_formatter(&|v| format!("{v:.*}", decimals, v = v))
        .draw()
        .map_err(err)?;
    Ok(chart)
}
