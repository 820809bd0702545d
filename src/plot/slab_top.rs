//! The top view of a 3D run: the top layer's height field over (x, z) in binned colours
//! (viridis, deepest dark), each point of the plane coloured as its nearest bead, the bodies'
//! outlines from above (a sphere's circle of radius R, a rod's capsule), a colour bar in bead
//! units. x runs right and z up, at equal scales.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use super::figure::{axis_label, caption, decimals_for, err, tick_label, DrawResult, Figure};
use super::slab_data::SlabFrame;
use super::FONT;
use crate::io::format::HeightRow;

/// Pixels around the plot area: axes on the left and bottom, caption on top, colour bar right.
pub const LEFT: u32 = 110;
/// Below the plot area (the x axis).
pub const BOTTOM: u32 = 70;
/// Above the plot area (the caption).
pub const TOP: u32 = 60;
/// Right of the plot area (the colour bar).
pub const RIGHT: u32 = 190;

/// Colour bins of the height scale.
pub const BINS: usize = 12;

/// Outline colour of the bodies (not in viridis, so it shows on every height).
pub const OUTLINE: RGBColor = RGBColor(230, 30, 30);

/// The height scale: `BINS` equal bins from the deepest height to the highest (at least 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightScale {
    /// Height of the first bin's lower edge.
    pub lo: f64,
    /// Height of the last bin's upper edge.
    pub hi: f64,
}

impl HeightScale {
    /// The scale that holds every height of `frames`.
    pub fn of<'a>(frames: impl IntoIterator<Item = &'a SlabFrame>) -> Self {
        let (lo, hi) = frames
            .into_iter()
            .flat_map(|f| f.beads.iter().map(|b| b.height))
            .filter(|h| h.is_finite())
            .fold((0.0f64, 0.0f64), |(a, b), h| (a.min(h), b.max(h)));
        if hi > lo {
            Self { lo, hi }
        } else {
            Self { lo: -1e-6, hi: 1e-6 }
        }
    }

    /// The bin of height `h` (0 the deepest).
    pub fn bin(&self, h: f64) -> usize {
        let u = (h - self.lo) / (self.hi - self.lo) * BINS as f64;
        (u.max(0.0) as usize).min(BINS - 1)
    }

    /// The colour of bin `k`: viridis at the bin's middle.
    pub fn bin_colour(k: usize) -> RGBColor {
        ViridisRGB::get_color((k as f64 + 0.5) / BINS as f64)
    }

    /// The colour of height `h`.
    pub fn colour(&self, h: f64) -> RGBColor {
        Self::bin_colour(self.bin(h))
    }
}

/// The plane cut in square cells of half a spacing, each showing its nearest bead: the
/// beads' ids move little, so one map serves a whole movie.
#[derive(Debug, Clone)]
pub struct CellMap {
    /// Lower corner (x, z) of the first cell.
    pub origin: (f64, f64),
    /// Cell side.
    pub cell: f64,
    /// Cells along x and along z.
    pub n: (usize, usize),
    /// Index into the frame's beads of each cell's nearest bead, row by row in z.
    nearest: Vec<usize>,
}

impl CellMap {
    /// The map of the beads of `beads` over their extent (plus half a spacing).
    pub fn new(beads: &[HeightRow], spacing: f64) -> Self {
        let cell = 0.5 * spacing;
        let (x0, x1) = extent(beads.iter().map(|b| b.x));
        let (z0, z1) = extent(beads.iter().map(|b| b.z));
        let origin = (x0 - 0.5 * spacing, z0 - 0.5 * spacing);
        let n = (((x1 - x0 + spacing) / cell).ceil() as usize, ((z1 - z0 + spacing) / cell).ceil() as usize);
        let buckets = Buckets::new(beads, origin, spacing);
        let mut nearest = Vec::with_capacity(n.0 * n.1);
        for j in 0..n.1 {
            for i in 0..n.0 {
                let p = (origin.0 + (i as f64 + 0.5) * cell, origin.1 + (j as f64 + 0.5) * cell);
                nearest.push(buckets.nearest(beads, p));
            }
        }
        Self { origin, cell, n, nearest }
    }

    /// The shown range of x and of z.
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (x0, z0) = self.origin;
        ((x0, x0 + self.n.0 as f64 * self.cell), (z0, z0 + self.n.1 as f64 * self.cell))
    }
}

/// The beads in square buckets of one spacing, to find a point's nearest bead among a few.
struct Buckets {
    origin: (f64, f64),
    side: f64,
    n: (usize, usize),
    members: Vec<Vec<usize>>,
}

impl Buckets {
    fn new(beads: &[HeightRow], origin: (f64, f64), side: f64) -> Self {
        let (x1, z1) = (extent(beads.iter().map(|b| b.x)).1, extent(beads.iter().map(|b| b.z)).1);
        let n = (((x1 - origin.0) / side) as usize + 2, ((z1 - origin.1) / side) as usize + 2);
        let mut b = Self { origin, side, n, members: vec![Vec::new(); n.0 * n.1] };
        for (k, bead) in beads.iter().enumerate() {
            let (i, j) = b.index((bead.x, bead.z));
            b.members[j * n.0 + i].push(k);
        }
        b
    }

    fn index(&self, (x, z): (f64, f64)) -> (usize, usize) {
        let i = ((x - self.origin.0) / self.side).max(0.0) as usize;
        let j = ((z - self.origin.1) / self.side).max(0.0) as usize;
        (i.min(self.n.0 - 1), j.min(self.n.1 - 1))
    }

    /// The nearest bead to `p` within the buckets around it, widening until one is found.
    fn nearest(&self, beads: &[HeightRow], p: (f64, f64)) -> usize {
        let (i, j) = self.index(p);
        let dist = |k: &usize| (beads[*k].x - p.0).powi(2) + (beads[*k].z - p.1).powi(2);
        for reach in 2..self.n.0.max(self.n.1) + 1 {
            let (i0, j0) = (i.saturating_sub(reach), j.saturating_sub(reach));
            let (i1, j1) = ((i + reach).min(self.n.0 - 1), (j + reach).min(self.n.1 - 1));
            let best = (j0..=j1)
                .flat_map(|jj| (i0..=i1).map(move |ii| (ii, jj)))
                .flat_map(|(ii, jj)| self.members[jj * self.n.0 + ii].iter())
                .min_by(|a, b| dist(a).total_cmp(&dist(b)));
            if let Some(&k) = best {
                return k;
            }
        }
        0
    }
}

/// min and max of finite values (0, 0 when there are none).
fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (a, b) = super::figure::bounds(values);
    if a <= b {
        (a, b)
    } else {
        (0.0, 0.0)
    }
}

/// The top view of one frame.
pub struct TopView<'a> {
    /// The frame drawn.
    pub frame: &'a SlabFrame,
    /// Which bead colours each cell (built from this frame or the movie's first).
    pub cells: &'a CellMap,
    /// The colour scale (fixed over a movie).
    pub scale: HeightScale,
    /// The figure's caption.
    pub title: String,
}

impl TopView<'_> {
    /// A pixel size of `width` with equal scales in x and z.
    pub fn size_for_width(&self, width: u32) -> (u32, u32) {
        let width = width.max(LEFT + RIGHT + 100);
        let ((x0, x1), (z0, z1)) = self.cells.ranges();
        let plot_w = f64::from(width - LEFT - RIGHT);
        (width, (plot_w * (z1 - z0) / (x1 - x0)).round() as u32 + TOP + BOTTOM)
    }

    /// The plot area's pixels, [left, right) and [top, bottom), in a figure of `size`.
    pub fn plot_pixels(size: (u32, u32)) -> ([i32; 2], [i32; 2]) {
        ([LEFT as i32, (size.0 - RIGHT) as i32], [TOP as i32, (size.1 - BOTTOM) as i32])
    }
}

impl TopView<'_> {
    /// The cells as rectangles, each run of one bin along a row of cells merged into one (a
    /// fraction of the rectangles, and of the SVG's size).
    fn cell_runs(&self) -> Vec<Rectangle<(f64, f64)>> {
        let c = self.cells;
        let bin = |k: usize| self.scale.bin(self.frame.beads[c.nearest[k]].height);
        let mut out = Vec::new();
        for j in 0..c.n.1 {
            let z = c.origin.1 + j as f64 * c.cell;
            let mut start = 0;
            for i in 1..=c.n.0 {
                if i == c.n.0 || bin(j * c.n.0 + i) != bin(j * c.n.0 + start) {
                    let (x0, x1) = (c.origin.0 + start as f64 * c.cell, c.origin.0 + i as f64 * c.cell);
                    let fill = HeightScale::bin_colour(bin(j * c.n.0 + start)).filled();
                    out.push(Rectangle::new([(x0, z), (x1, z + c.cell)], fill));
                    start = i;
                }
            }
        }
        out
    }
}

impl Figure for TopView<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let (w, h) = root.dim_in_pixel();
        let ((x0, x1), (z0, z1)) = self.cells.ranges();
        let area = root.margin(TOP, 0, 0, RIGHT);
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(BOTTOM)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(x0..x1, z0..z1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (bead units)")
            .y_desc("z (bead units)")
            .axis_desc_style(axis_label())
            .label_style(tick_label())
            .draw()
            .map_err(err)?;
        chart.draw_series(self.cell_runs()).map_err(err)?;
        for b in &self.frame.bodies {
            chart
                .draw_series(LineSeries::new(capsule(b.segment(0, 2), b.radius), OUTLINE.stroke_width(3)))
                .map_err(err)?;
        }
        root.draw(&Text::new(self.title.as_str(), (LEFT as i32, 12), caption())).map_err(err)?;
        colour_bar(root, (w, h), self.scale)
    }
}

/// The closed outline of a capsule of radius `r` around the segment `ends` (a circle when
/// both ends are one point): a half circle around each end joined by two straight sides.
pub fn capsule(ends: [(f64, f64); 2], r: f64) -> Vec<(f64, f64)> {
    let [(ax, ay), (bx, by)] = ends;
    let len = (bx - ax).hypot(by - ay);
    let base = if len > 0.0 { (by - ay).atan2(bx - ax) } else { 0.0 };
    let half = |(cx, cy): (f64, f64), from: f64| {
        (0..=60).map(move |k| {
            let a = from + std::f64::consts::PI * k as f64 / 60.0;
            (cx + r * a.cos(), cy + r * a.sin())
        })
    };
    let frac = std::f64::consts::FRAC_PI_2;
    let mut pts: Vec<(f64, f64)> = half((bx, by), base - frac).chain(half((ax, ay), base + frac)).collect();
    pts.push(pts[0]);
    pts
}

/// The colour bar in the right strip: one box per bin, edges labelled in bead units.
fn colour_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (w, h): (u32, u32),
    s: HeightScale,
) -> DrawResult {
    let (x, top, bottom) = (w as i32 - RIGHT as i32 + 30, TOP as i32 + 40, h as i32 - BOTTOM as i32);
    let step = f64::from((bottom - top).max(BINS as i32)) / BINS as f64;
    let font = (FONT, 18).into_font();
    for k in 0..=BINS {
        let y = bottom - (k as f64 * step).round() as i32;
        if k < BINS {
            let y_up = bottom - ((k + 1) as f64 * step).round() as i32;
            let fill = HeightScale::bin_colour(k).filled();
            root.draw(&Rectangle::new([(x, y_up), (x + 25, y)], fill)).map_err(err)?;
        }
        if k % 2 == 0 {
            let v = s.lo + (s.hi - s.lo) * k as f64 / BINS as f64;
            let label = format!("{v:+.*}", decimals_for(s.hi - s.lo), v = v);
            root.draw(&Text::new(label, (x + 32, y - 9), font.clone())).map_err(err)?;
        }
    }
    root.draw(&Rectangle::new([(x, top), (x + 25, bottom)], BLACK.stroke_width(1))).map_err(err)?;
    root.draw(&Text::new("height xi", (x - 10, top - 44), (FONT, 20).into_font())).map_err(err)?;
    root.draw(&Text::new("(bead units)", (x - 10, top - 22), (FONT, 16).into_font())).map_err(err)
}
