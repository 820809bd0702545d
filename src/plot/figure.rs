//! The shared machinery of figures: a `Figure` draws itself on any plotters backend, and
//! `save` writes it as PNG and SVG with the sizes and fonts all figures share.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use super::{init_fonts, FONT};

/// What drawing a figure returns: the error as text.
pub type DrawResult = Result<(), String>;

/// A figure that draws itself on any plotters backend (`save` writes PNG and SVG).
pub trait Figure {
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Writes `stem.png` and `stem.svg`; returns both paths.
pub fn save<F: Figure>(fig: &F, stem: &Path, size: (u32, u32)) -> Result<Vec<PathBuf>, String> {
    init_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(|e| format!("{}: {e}", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(|e| format!("{}: {e}", svg.display()))?;
    }
    Ok(vec![png, svg])
}

/// A plotters error as text.
pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Text style of captions. The text styles are sized to stay readable when a 1200-pixel
/// figure is shown half size.
pub(crate) fn caption() -> TextStyle<'static> {
    (FONT, 34).into_font().into()
}
/// Text style of axis labels.
pub(crate) fn axis_label() -> TextStyle<'static> {
    (FONT, 28).into_font().into()
}
/// Text style of tick labels.
pub(crate) fn tick_label() -> TextStyle<'static> {
    (FONT, 22).into_font().into()
}
/// Text style of legends.
pub(crate) fn legend_font() -> TextStyle<'static> {
    (FONT, 22).into_font().into()
}

/// A range padded by 5 % on each side (and widened when empty).
pub(crate) fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    (lo - 0.05 * span)..(hi + 0.05 * span)
}

/// min and max of an iterator of finite values.
pub(crate) fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// Colours of several series, distinguishable in print.
pub fn series_colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// Draws the legend box of a chart in the given corner.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(legend_font())
        .draw()
        .map_err(err)
}
