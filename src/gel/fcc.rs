//! The FCC slab of the 3D gel (docs/model.md, "Three dimensions"): bead positions, wall
//! constraints and bond topology, close-packed layers horizontal in ABC stacking, from which
//! the 3D engine builds its gel (`Gel::from_fcc`; docs/architecture.md, "Two dimensions and
//! three"). Its geometry is checked against the independent LAMMPS reference's
//! (`assets/reference/lammps-3d/geometry.json`, tests/lattice_3d.rs).
//!
//! Axes: x and z horizontal, y up. Layer j lies at y = j a sqrt(2/3); in it, row k runs
//! along x at z = k a sqrt(3)/2 + sz(j), bead i at x = i a + (a/2 if k is odd) + sx(j), with
//! (sx, sz) = (j mod 3) (a/2, a/(2 sqrt 3)) (with walls in x, the shift is taken modulo a, so
//! every row starts at 0 or a/2). Positions are computed from integer counts of
//! a/2 (x) and a/(2 sqrt 3) (z), so a periodic wrap is exact. Ids run layer by layer, row by
//! row, in x order.

use super::lattice::Walls;

/// A row of the slab: beads `first .. first + len` along x, at one (layer, row).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FccRow {
    /// Id of the row's first bead.
    pub first: usize,
    /// Beads in the row.
    pub len: usize,
    /// Its layer j (0 at the bottom).
    pub layer: usize,
    /// Its row k within the layer.
    pub row: usize,
}

/// A built slab.
#[derive(Debug, Clone)]
pub struct FccSlab {
    /// Bead positions [x, y, z], layer by layer, row by row, in x order within a row (after
    /// a periodic wrap, in order of the unwrapped x).
    pub pos: Vec<[f64; 3]>,
    /// Per-component mobility: 1 free, 0 held (the bottom layer pinned; side walls per axis).
    pub mobility: Vec<[f64; 3]>,
    /// Bonded pairs (i < j), sorted.
    pub bonds: Vec<[u32; 2]>,
    /// The rows, bottom layer first.
    pub rows: Vec<FccRow>,
    /// Number of layers.
    pub layers: usize,
    /// y of the top layer (the free surface).
    pub top_y: f64,
    /// Period in x (periodic walls in x).
    pub period_x: Option<f64>,
    /// Period in z (periodic walls in z).
    pub period_z: Option<f64>,
}

/// Why a slab cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum FccError {
    /// A periodic axis that holds no whole period (`axis`, the extent, the period).
    NoWholePeriod(&'static str, f64, f64),
}

impl std::fmt::Display for FccError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FccError::NoWholePeriod(axis, extent, period) => write!(
                f,
                "a periodic {axis} must hold at least one period of the FCC layer ({period:.6}), got {extent}"
            ),
        }
    }
}

/// Builds the slab at spacing `a` filling [0, width] x [0, depth] x [0, length] (x, y, z):
/// the bottom layer pinned, the side walls held per `walls_x` and `walls_z`. A periodic axis
/// takes the whole number of periods nearest its extent (a in x, a sqrt 3 in z).
pub fn build_fcc(
    a: f64,
    width: f64,
    depth: f64,
    length: f64,
    walls_x: Walls,
    walls_z: Walls,
) -> Result<FccSlab, FccError> {
    let eps = 1e-9 * a;
    let (half_x, unit_z) = (0.5 * a, a / (2.0 * 3f64.sqrt()));
    let layer_pitch = a * (2.0f64 / 3.0).sqrt();
    let layers = ((depth + eps) / layer_pitch).floor() as usize + 1;
    let nx = periodic_count(walls_x, width, a, "width (x)")?;
    let nz = periodic_count(walls_z, length, 3f64.sqrt() * a, "length (z)")?.map(|n| 2 * n);
    let period_x = nx.map(|n| n as f64 * a);
    let period_z = nz.map(|n| n as f64 * a * 3f64.sqrt() / 2.0);
    let mut slab = FccSlab {
        pos: Vec::new(),
        mobility: Vec::new(),
        bonds: Vec::new(),
        rows: Vec::new(),
        layers,
        top_y: (layers - 1) as f64 * layer_pitch,
        period_x,
        period_z,
    };
    for j in 0..layers {
        let y = j as f64 * layer_pitch;
        for k in 0.. {
            // z in units of a/(2 sqrt 3): rows are 3 apart, each layer shifted by j mod 3.
            let zt = 3 * k + j % 3;
            let z = match nz {
                Some(n) if k >= n => break,
                Some(n) => (zt % (3 * n)) as f64 * unit_z,
                None if zt as f64 * unit_z > length + eps => break,
                None => zt as f64 * unit_z,
            };
            let first = slab.pos.len();
            // x in units of a/2: beads 2 apart, odd rows and each layer shifted by one (with
            // walls, by one at most: a row starts at 0 or a/2, so that no site near x = 0 is
            // left empty; a periodic row wraps, and keeps the reference's order of ids).
            let shift = if nx.is_some() { k % 2 + j % 3 } else { (k % 2 + j % 3) % 2 };
            for i in 0.. {
                let xh = 2 * i + shift;
                let x = match nx {
                    Some(n) if i >= n => break,
                    Some(n) => (xh % (2 * n)) as f64 * half_x,
                    None if xh as f64 * half_x > width + eps => break,
                    None => xh as f64 * half_x,
                };
                slab.pos.push([x, y, z]);
            }
            let len = slab.pos.len() - first;
            slab.rows.push(FccRow { first, len, layer: j, row: k });
        }
    }
    slab.mobility = mobilities(&slab, walls_x, walls_z);
    slab.bonds = nearest_neighbours(&slab.pos, a, [period_x, None, period_z]);
    Ok(slab)
}

/// The number of periods of `period` a periodic axis of `extent` holds (None: not periodic).
fn periodic_count(
    walls: Walls,
    extent: f64,
    period: f64,
    axis: &'static str,
) -> Result<Option<usize>, FccError> {
    if walls != Walls::Periodic {
        return Ok(None);
    }
    let n = (extent / period).round();
    if n < 1.0 || !n.is_finite() {
        return Err(FccError::NoWholePeriod(axis, extent, period));
    }
    Ok(Some(n as usize))
}

/// The bottom layer pinned; per axis, a wall holds the first and last bead of every row (x)
/// or every bead of the first and last row of each layer (z): pinned holds all components,
/// roller the one across the wall.
fn mobilities(slab: &FccSlab, walls_x: Walls, walls_z: Walls) -> Vec<[f64; 3]> {
    let mut mobility = vec![[1.0; 3]; slab.pos.len()];
    let hold = |m: &mut [f64; 3], walls: Walls, axis: usize| match walls {
        Walls::Pinned => *m = [0.0; 3],
        Walls::Roller => m[axis] = 0.0,
        Walls::Free | Walls::Periodic => {}
    };
    let last_row = |layer: usize| slab.rows.iter().filter(|r| r.layer == layer).map(|r| r.row).max();
    for r in &slab.rows {
        let ids = r.first..r.first + r.len;
        if r.layer == 0 {
            ids.for_each(|i| mobility[i] = [0.0; 3]);
            continue;
        }
        if r.len > 0 {
            hold(&mut mobility[r.first], walls_x, 0);
            hold(&mut mobility[r.first + r.len - 1], walls_x, 0);
        }
        if r.row == 0 || Some(r.row) == last_row(r.layer) {
            ids.for_each(|i| hold(&mut mobility[i], walls_z, 2));
        }
    }
    mobility
}

/// Every pair of beads at distance `a` (to 1e-6 a, minimum image on the periodic axes), found
/// by a cell search, not by formula: the slab's stencil is a result this checks, not an input.
fn nearest_neighbours(pos: &[[f64; 3]], a: f64, period: [Option<f64>; 3]) -> Vec<[u32; 2]> {
    // A periodic axis's positions are wrapped into [0, period): its cells start at 0.
    let lo: Vec<f64> =
        (0..3)
            .map(|c| {
                if period[c].is_some() {
                    0.0
                } else {
                    pos.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min)
                }
            })
            .collect();
    let hi: Vec<f64> = (0..3).map(|c| pos.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let cells: Vec<usize> = (0..3)
        .map(|c| match period[c] {
            Some(p) => ((p / (1.01 * a)).floor() as usize).max(1),
            None => ((hi[c] - lo[c]) / (1.01 * a)).floor() as usize + 1,
        })
        .collect();
    let size: Vec<f64> = (0..3)
        .map(|c| match period[c] {
            Some(p) => p / cells[c] as f64,
            None => ((hi[c] - lo[c]) / cells[c] as f64).max(1.01 * a),
        })
        .collect();
    let cell_of = |p: &[f64; 3]| -> [usize; 3] {
        std::array::from_fn(|c| (((p[c] - lo[c]) / size[c]).floor().max(0.0) as usize).min(cells[c] - 1))
    };
    let index = |c: [usize; 3]| (c[0] * cells[1] + c[1]) * cells[2] + c[2];
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); cells.iter().product()];
    for (i, p) in pos.iter().enumerate() {
        grid[index(cell_of(p))].push(i as u32);
    }
    let mut bonds = Vec::new();
    for (i, p) in pos.iter().enumerate() {
        let home = cell_of(p);
        let mut seen: Vec<u32> = Vec::new();
        for d in 0..27 {
            let step = [d / 9, (d / 3) % 3, d % 3];
            let Some(cell) = neighbour_cell(home, step, &cells, &period) else { continue };
            for &q in &grid[index(cell)] {
                if q as usize <= i || seen.contains(&q) {
                    continue;
                }
                let r = image_distance(p, &pos[q as usize], &period);
                if (r / a - 1.0).abs() < 1e-6 {
                    seen.push(q);
                    bonds.push([i as u32, q]);
                }
            }
        }
    }
    bonds.sort_unstable();
    bonds
}

/// The distance from `p` to `q`, by minimum image on the periodic axes.
fn image_distance(p: &[f64; 3], q: &[f64; 3], period: &[Option<f64>; 3]) -> f64 {
    let squares = (0..3).map(|c| {
        let d = q[c] - p[c];
        let d = period[c].map_or(d, |per| d - per * (d / per).round());
        d * d
    });
    squares.sum::<f64>().sqrt()
}

/// The cell one `step` (each component 0, 1, 2 for -1, 0, +1) from `home`, wrapped on a
/// periodic axis; None past a non-periodic edge.
fn neighbour_cell(
    home: [usize; 3],
    step: [usize; 3],
    cells: &[usize],
    period: &[Option<f64>; 3],
) -> Option<[usize; 3]> {
    let mut out = [0; 3];
    for c in 0..3 {
        let k = home[c] as isize + step[c] as isize - 1;
        let n = cells[c] as isize;
        out[c] = match period[c] {
            Some(_) => k.rem_euclid(n) as usize,
            None if (0..n).contains(&k) => k as usize,
            None => return None,
        };
    }
    Some(out)
}
