//! Gel snapshots: beads coloured by vertical displacement (blue down, red up), cylinders drawn
//! at their radius R with the gel's exclusion envelope (the nearest bead's distance, about
//! 1.8 R with sigma = 2R) dashed around them, a scale bar and the time.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{axis_label, caption, err, tick_label, DrawResult, Figure};
use super::FONT;
use crate::analysis::frames::Frame;

/// A snapshot of one frame.
pub struct Snapshot<'a> {
    /// The frame drawn.
    pub frame: &'a Frame,
    /// The figure's caption.
    pub title: String,
    /// |dy| that maps to full colour (fixed over a movie so colours compare between frames).
    pub dy_scale: f64,
    /// Shown range of x.
    pub x_range: (f64, f64),
    /// Shown range of y.
    pub y_range: (f64, f64),
}

/// Pixels reserved around the plot area: axes on the left and bottom, colour bar on the right.
const LEFT: u32 = 110;
const BOTTOM: u32 = 70;
const TOP: u32 = 60;
const RIGHT: u32 = 150;

impl<'a> Snapshot<'a> {
    /// The whole gel and the cylinders above it.
    pub fn whole(frame: &'a Frame, title: String, dy_scale: f64) -> Self {
        let (x0, x1) =
            frame.beads.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let y1 = frame.beads.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let rmax = frame.cylinders.iter().map(|c| c.2).fold(0.0, f64::max);
        // The envelope (about 0.9 sigma) must fit above the cylinders too.
        let top = frame.cylinders.iter().map(|c| c.1 + c.2.max(c.3)).fold(y1, f64::max);
        Self {
            frame,
            title,
            dy_scale,
            x_range: (x0 - 1.0, x1 + 1.0),
            y_range: (-6.0, top.max(y1 + 2.0 * rmax) + 1.0),
        }
    }

    /// A pixel size with equal scales in x and y for a given width.
    pub fn size_for_width(&self, width: u32) -> (u32, u32) {
        let width = width.max(LEFT + RIGHT + 100);
        let plot_w = (width - LEFT - RIGHT) as f64;
        let scale = plot_w / (self.x_range.1 - self.x_range.0);
        (width, (scale * (self.y_range.1 - self.y_range.0)) as u32 + TOP + BOTTOM)
    }
}

/// Diverging colour: blue for v = -1, white for 0, red for +1.
pub(crate) fn diverging(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if v < 0.0 {
        let t = -v;
        RGBColor(mix(245.0, 33.0, t), mix(245.0, 102.0, t), mix(245.0, 172.0, t))
    } else {
        RGBColor(mix(245.0, 178.0, v), mix(245.0, 24.0, v), mix(245.0, 43.0, v))
    }
}

impl Figure for Snapshot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = root.dim_in_pixel();
        let (plot, bar) = root.split_horizontally(w.saturating_sub(RIGHT) + 20);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, caption())
            .margin_right(10)
            .margin_left(15)
            .x_label_area_size(BOTTOM)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(self.x_range.0..self.x_range.1, self.y_range.0..self.y_range.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (bead units)")
            .y_desc("y (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .draw()
            .map_err(err)?;
        let scale = w.saturating_sub(LEFT + RIGHT).max(1) as f64 / (self.x_range.1 - self.x_range.0);
        let f = self.frame;
        let bead_px = ((0.9 * f.bead_radius * scale).round() as i32).max(1);
        let ds = self.dy_scale.max(1e-300);
        chart
            .draw_series(
                f.beads.iter().map(|&(x, y, dy)| Circle::new((x, y), bead_px, diverging(dy / ds).filled())),
            )
            .map_err(err)?;
        for &(cx, cy, r, _) in &f.cylinders {
            draw_cylinder(&mut chart, f, (cx, cy), r)?;
        }
        scale_key(&mut chart, self.x_range, self.y_range)?;
        colour_bar(&bar, h, self.dy_scale)
    }
}

/// The chart of a snapshot: bead units in x and y.
type GelChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One cylinder of radius `r` centred at `c`: filled and outlined at R, and its exclusion
/// envelope (the nearest bead centre of `f`) as a dashed circle.
fn draw_cylinder<'a, DB: DrawingBackend + 'a>(
    chart: &mut GelChart<'a, DB>,
    f: &Frame,
    (cx, cy): (f64, f64),
    r: f64,
) -> DrawResult {
    let envelope = f
        .beads
        .iter()
        .map(|b| ((b.0 - cx).powi(2) + (b.1 - cy).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    let ring = |radius: f64| {
        (0..=120).map(move |k| {
            let a = std::f64::consts::TAU * k as f64 / 120.0;
            (cx + radius * a.cos(), cy + radius * a.sin())
        })
    };
    chart
        .draw_series(std::iter::once(Polygon::new(
            ring(r).collect::<Vec<_>>(),
            RGBColor(120, 120, 120).filled(),
        )))
        .map_err(err)?;
    chart.draw_series(LineSeries::new(ring(r), BLACK.stroke_width(2))).map_err(err)?;
    if envelope.is_finite() {
        chart.draw_series(DashedLineSeries::new(ring(envelope), 6, 5, BLACK.stroke_width(2))).map_err(err)?;
    }
    Ok(())
}

/// Scale bar and key in the strip below the gel (the region starts 6 units below y = 0).
fn scale_key<'a, DB: DrawingBackend + 'a>(
    chart: &mut GelChart<'a, DB>,
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> DrawResult {
    let (x0, y1) = (x_range.0 + 2.0, y_range.0 + 2.5);
    chart.draw_series(LineSeries::new([(x0, y1), (x0 + 10.0, y1)], BLACK.stroke_width(4))).map_err(err)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "10 bead units",
            (x0 + 11.0, y1 + 0.8),
            (FONT, 22).into_font(),
        )))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "solid: radius R;  dashed: exclusion envelope (nearest bead)",
            (x0 + 0.35 * (x_range.1 - x_range.0), y1 + 0.8),
            (FONT, 22).into_font(),
        )))
        .map_err(err)?;
    Ok(())
}

fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, h: u32, scale: f64) -> DrawResult {
    let (top, bottom) = (TOP as i32 + 20, h as i32 - BOTTOM as i32 - 10);
    let x = 10;
    let steps = (bottom - top).max(1);
    for k in 0..steps {
        let v = 1.0 - 2.0 * k as f64 / steps as f64;
        area.draw(&Rectangle::new([(x, top + k), (x + 25, top + k + 1)], diverging(v).filled()))
            .map_err(err)?;
    }
    area.draw(&Rectangle::new([(x, top), (x + 25, bottom)], BLACK.stroke_width(1))).map_err(err)?;
    let font = (FONT, 18).into_font();
    for (v, y) in [(scale, top), (0.0, (top + bottom) / 2), (-scale, bottom - 14)] {
        area.draw(&Text::new(format!("{v:+.3}"), (x + 30, y), font.clone())).map_err(err)?;
    }
    area.draw(&Text::new("dy", (x, top - 45), (FONT, 20).into_font())).map_err(err)?;
    area.draw(&Text::new("(bead units)", (x - 5, top - 24), (FONT, 16).into_font())).map_err(err)
}
