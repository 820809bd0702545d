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
    replace_with(&png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)
    })?;
    replace_with(&svg, |tmp| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)
    })?;
    Ok(vec![png, svg])
}

/// Draws a figure file whole or not at all: `draw` writes a temporary file beside `path`
/// (`.NAME.PID.tmp.EXT`: plotters picks the format from the extension), renamed over `path`
/// once it is complete, so a full disk or a crash never leaves a torn figure. The error
/// names `path`.
pub fn replace_with(path: &Path, draw: impl FnOnce(&Path) -> DrawResult) -> DrawResult {
    let stem = path.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{stem}.{}.tmp.{ext}", std::process::id()));
    let done = draw(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(err));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done.map_err(|e| format!("{}: {e}", path.display()))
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

/// Decimals that tell apart ticks about a tenth of `span` apart (at least one).
pub(crate) fn decimals_for(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 1;
    }
    ((-(span / 10.0).log10()).ceil().max(1.0) as usize).min(12)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure whose drawing fails halfway leaves the previous figure as it was and no
    /// temporary file; one that succeeds replaces it whole.
    #[test]
    fn a_failed_figure_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.png");
        std::fs::write(&path, b"old figure").unwrap();
        let failed = replace_with(&path, |tmp| {
            std::fs::write(tmp, b"half a figu").unwrap();
            Err("No space left on device".into())
        });
        let message = failed.unwrap_err();
        assert!(message.contains("sweep.png") && message.contains("No space left"), "{message}");
        assert_eq!(std::fs::read(&path).unwrap(), b"old figure");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "a temporary file was left");
        replace_with(&path, |tmp| std::fs::write(tmp, b"new figure").map_err(err)).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new figure");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
