//! The sweep's figure: a phase diagram (outcome coloured over the two swept parameters, each
//! cell labelled with the time the outcome was reached) or, for a single axis, a line plot of
//! that time against the parameter with the points coloured by outcome.

use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

use super::{Axis, Row};
use crate::plot::figure::replace_with;
use crate::plot::{init_fonts, FIGURE_SIZE, FONT};

/// The colour of an outcome (and of failed runs).
fn colour(row: &Row) -> RGBColor {
    match (row.status.as_str(), row.outcome.as_str()) {
        ("finished", "complete") => RGBColor(46, 139, 87),
        ("finished", "arrested") => RGBColor(200, 55, 55),
        ("finished", _) => RGBColor(160, 160, 160),
        _ => RGBColor(30, 30, 30),
    }
}

const LEGEND: [(&str, RGBColor); 4] = [
    ("complete", RGBColor(46, 139, 87)),
    ("arrested", RGBColor(200, 55, 55)),
    ("running", RGBColor(160, 160, 160)),
    ("failed", RGBColor(30, 30, 30)),
];

/// Draws `sweep.png` for one or two axes; more axes have no single figure (Ok(false)).
pub fn draw(path: &Path, title: &str, axes: &[Axis], rows: &[Row]) -> Result<bool, String> {
    if !(1..=2).contains(&axes.len()) {
        return Ok(false);
    }
    init_fonts();
    // Whole or not at all (a full disk once left a torn sweep.png).
    replace_with(path, |tmp| {
        let root = BitMapBackend::new(tmp, FIGURE_SIZE).into_drawing_area();
        match axes {
            [x] => line(&root, title, x, rows),
            [x, y] => phase(&root, title, x, y, rows),
            _ => Ok(()), // not reached: one or two axes (checked above)
        }?;
        root.present().map_err(|e| e.to_string())
    })?;
    Ok(true)
}

fn time_label(r: &Row) -> String {
    r.outcome_time.map(|t| format!("{t:.0}")).unwrap_or_else(|| "-".into())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn phase(root: &Area, title: &str, x: &Axis, y: &Axis, rows: &[Row]) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    // Spare room on the right (at least 150 px) holds the legend, clear of the cells.
    let (nx, ny) = (x.values.len(), y.values.len());
    let spare = (nx as f64 * 0.18).max(1.5);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{title} (cell label: time to the outcome)"), (FONT, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..nx as f64 - 0.5 + spare, -0.5..ny as f64 - 0.5)
        .map_err(e)?;
    // Plotters places ticks at round numbers; a category needs one label per cell centre.
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc(x.key.as_str())
        .y_desc(y.key.as_str())
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(e)?;
    let style = |h| (FONT, 18).into_font().color(&BLACK).pos(Pos::new(h, VPos::Center));
    for (i, v) in x.values.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64, -0.5));
        root.draw(&Text::new(v.as_str(), (px, py + 16), style(HPos::Center))).map_err(e)?;
    }
    for (j, v) in y.values.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(-0.5, j as f64));
        root.draw(&Text::new(v.as_str(), (px - 8, py), style(HPos::Right))).map_err(e)?;
    }
    for r in rows {
        let (i, j) = (r.index / ny, r.index % ny);
        let (cx, cy) = (i as f64, j as f64);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(cx - 0.48, cy - 0.48), (cx + 0.48, cy + 0.48)],
                colour(r).filled(),
            )))
            .map_err(e)?;
        let size = (400 / nx.max(ny)).clamp(10, 22) as i32;
        chart
            .draw_series(std::iter::once(Text::new(
                time_label(r),
                (cx - 0.3, cy + 0.1),
                (FONT, size).into_font().color(&WHITE),
            )))
            .map_err(e)?;
    }
    legend(&mut chart)?;
    Ok(())
}

fn legend<'a, X, Y>(chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (name, c) in LEGEND {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], c.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 18))
        .draw()
        .map_err(|e| e.to_string())
}

fn line(root: &Area, title: &str, x: &Axis, rows: &[Row]) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let numbers = x.numbers();
    let xs: Vec<f64> = match &numbers {
        Some(n) => rows.iter().map(|r| n[r.index]).collect(),
        None => rows.iter().map(|r| r.index as f64).collect(),
    };
    // Time to the outcome; runs that reached none are drawn at their end time.
    let ts: Vec<f64> = rows.iter().map(|r| r.outcome_time.or(r.simulated_time).unwrap_or(0.0)).collect();
    let (x0, x1) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let pad = ((x1 - x0) * 0.05).max(0.5);
    let t1 = ts.iter().copied().fold(0.0, f64::max).max(1.0) * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 30))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x0 - pad..x1 + pad, 0.0..t1)
        .map_err(e)?;
    let categorical = numbers.is_none();
    let name = |v: &f64| {
        let i = v.round();
        if (v - i).abs() < 1e-6 && i >= 0.0 {
            x.values.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x.key.as_str())
        .y_desc("time to the outcome (complete / arrested; end time if running)")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22));
    if categorical {
        mesh.x_labels(x.values.len()).x_label_formatter(&name);
    }
    mesh.draw().map_err(e)?;
    // A line through categories (e.g. model names) would suggest an order that is not there.
    if !categorical {
        chart
            .draw_series(LineSeries::new(xs.iter().copied().zip(ts.iter().copied()), BLACK.mix(0.4)))
            .map_err(e)?;
    }
    chart
        .draw_series(
            rows.iter()
                .zip(xs.iter().zip(&ts))
                .map(|(r, (&x, &t))| Circle::new((x, t), 7, colour(r).filled())),
        )
        .map_err(e)?;
    legend(&mut chart)?;
    Ok(())
}
