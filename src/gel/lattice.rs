//! Lattice construction (docs/model.md, "Lattice"): bead positions, wall constraints, bond
//! topology.

use rapier2d_f64::math::Vector;
use serde::{Deserialize, Serialize};

/// The lattice the beads sit on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKind {
    /// Six nearest neighbours.
    Triangular,
    /// Four nearest neighbours and the two diagonals of each cell.
    Square,
}

/// The side walls (the bottom row is always pinned).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Walls {
    /// The first and last bead of every row are fixed.
    Pinned,
    /// They keep their x; y is free.
    Roller,
    /// Nothing holds them.
    Free,
    /// Periodic in x (the period is a whole number of spacings).
    Periodic,
}

/// What the builder made, echoed into `summary.json` so a run's geometry is on record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeInfo {
    /// Triangular or square.
    pub kind: LatticeKind,
    /// Lattice spacing a the beads were placed at.
    pub spacing: f64,
    /// Number of rows.
    pub rows: usize,
    /// Number of beads.
    pub beads: usize,
    /// Number of bonds.
    pub bonds: usize,
    /// y of the top (free-surface) row.
    pub top_y: f64,
    /// Period in x when the walls are periodic (a whole number of spacings).
    pub period: Option<f64>,
}

/// One row of beads as the builder laid it out: beads `first .. first + len` (ids are row-major,
/// bottom row first), at y = its row's height and x = x0 + k a for k in 0..len, where `shifted`
/// says whether x0 carries the odd rows' half-spacing shift. Structured kernels read their
/// stencil from this instead of rediscovering it from positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LatticeRow {
    /// Id of the row's first bead.
    pub first: usize,
    /// Beads in the row.
    pub len: usize,
    /// Whether the row is offset by half a spacing (odd triangular rows).
    pub shifted: bool,
}

/// A built lattice: positions, per-component mobility (1 free, 0 fixed), bonds and the surface.
pub struct Lattice {
    /// Bead positions, row by row from the bottom, each row in order of x.
    pub pos: Vec<Vector>,
    /// Per-component mobility of each bead: 1 free, 0 held by a wall or the dish.
    pub mobility: Vec<Vector>,
    /// Bonded pairs (i < j).
    pub bonds: Vec<[u32; 2]>,
    /// Each bond's spring rest length, in units of the spacing (1, or sqrt 2 for a square
    /// lattice's diagonals).
    pub bond_scale: Vec<f64>,
    /// Top-row bead indices in order of increasing x.
    pub surface: Vec<usize>,
    /// The rows, bottom first.
    pub rows: Vec<LatticeRow>,
    /// What was built (for summary.json).
    pub info: LatticeInfo,
}

/// Builds a lattice of `kind` at spacing `a` filling `[0, width] x [0, depth]`, centred in x,
/// with the bottom row pinned and the side walls held per `walls`.
pub fn build(kind: LatticeKind, a: f64, width: f64, depth: f64, walls: Walls) -> Lattice {
    let eps = 1e-9 * a;
    let periodic = walls == Walls::Periodic;
    let (row_pitch, odd_shift) = match kind {
        LatticeKind::Triangular => (a * 3f64.sqrt() / 2.0, 0.5 * a),
        LatticeKind::Square => (a, 0.0),
    };
    let rows = ((depth + eps) / row_pitch).floor() as usize + 1;
    // Periodic: a whole number of spacings per row; the period is that many spacings.
    let columns_periodic = (width / a).round().max(1.0) as usize;
    let period = periodic.then_some(columns_periodic as f64 * a);

    // Centre the lattice in [0, W] so that x = W/2 is a mirror line of the gel (the rows end a
    // fraction of a spacing short of W when W is not a whole number of spacings).
    let even_count = ((width + eps) / a).floor() as usize + 1;
    let offset = if periodic { 0.0 } else { 0.5 * (width - (even_count - 1) as f64 * a) };
    let mut pos = Vec::new();
    let mut row_of: Vec<Vec<u32>> = Vec::with_capacity(rows);
    let mut layout = Vec::with_capacity(rows);
    for j in 0..rows {
        let shift = if j % 2 == 1 { odd_shift } else { 0.0 };
        let first = pos.len();
        let count =
            if periodic { columns_periodic } else { ((width - 2.0 * shift + eps) / a).floor() as usize + 1 };
        let y = j as f64 * row_pitch;
        row_of.push(
            (0..count)
                .map(|i| {
                    pos.push(Vector::new(offset + shift + i as f64 * a, y));
                    (pos.len() - 1) as u32
                })
                .collect(),
        );
        layout.push(LatticeRow { first, len: pos.len() - first, shifted: shift != 0.0 });
    }

    let mobility = mobilities(pos.len(), &row_of, walls);
    let (bonds, bond_scale) = topology(&pos, &row_of, kind, a, period);
    let surface: Vec<usize> =
        row_of.last().map(|r| r.iter().map(|&i| i as usize).collect()).unwrap_or_default();
    let info = LatticeInfo {
        kind,
        spacing: a,
        rows,
        beads: pos.len(),
        bonds: bonds.len(),
        top_y: (rows - 1) as f64 * row_pitch,
        period,
    };
    Lattice { pos, mobility, bonds, bond_scale, surface, rows: layout, info }
}

/// Per-component mobility of `beads` beads laid out in `rows`: the bottom row pinned, each
/// other row's end beads held per `walls`, every other bead free.
fn mobilities(beads: usize, rows: &[Vec<u32>], walls: Walls) -> Vec<Vector> {
    let mut mobility = vec![Vector::ONE; beads];
    for (j, row) in rows.iter().enumerate() {
        if j == 0 {
            row.iter().for_each(|&i| mobility[i as usize] = Vector::ZERO);
            continue;
        }
        let wall = match walls {
            Walls::Pinned => Some(Vector::ZERO),
            Walls::Roller => Some(Vector::new(0.0, 1.0)),
            Walls::Free | Walls::Periodic => None,
        };
        if let (Some(m), Some(&first), Some(&last)) = (wall, row.first(), row.last()) {
            mobility[first as usize] = m;
            mobility[last as usize] = m;
        }
    }
    mobility
}

/// Nearest-neighbour bonds (and the square lattice's diagonals), found between adjacent rows
/// by distance, so both lattices and the periodic seam share one rule.
fn topology(
    pos: &[Vector],
    rows: &[Vec<u32>],
    kind: LatticeKind,
    a: f64,
    period: Option<f64>,
) -> (Vec<[u32; 2]>, Vec<f64>) {
    let shells: &[f64] = match kind {
        LatticeKind::Triangular => &[1.0],
        LatticeKind::Square => &[1.0, std::f64::consts::SQRT_2],
    };
    // At most 3 (triangular) or 4 (square) bonds per bead: reserved once, so that a 1M-bead
    // gel's lists do not pass through doubling reallocations (a transient third copy).
    let most = pos.len() * (1 + shells.len() * 2);
    let mut bonds = Vec::with_capacity(most);
    let mut scale = Vec::with_capacity(most);
    for j in 0..rows.len() {
        for dj in 0..=1 {
            let Some(other) = rows.get(j + dj) else { continue };
            let n = other.len() as isize;
            for (col, &p) in rows[j].iter().enumerate() {
                // Columns of one row sit at shift + k a, so neighbours are within two indices.
                for k in col as isize - 2..=col as isize + 2 {
                    let k = match period {
                        Some(_) => k.rem_euclid(n),
                        None if (0..n).contains(&k) => k,
                        None => continue,
                    };
                    let q = other[k as usize];
                    if dj == 0 && q <= p {
                        continue;
                    }
                    let d = crate::geometry::separation(pos[p as usize], pos[q as usize], period);
                    let r = d.length() / a;
                    if let Some(&s) = shells.iter().find(|&&s| (r - s).abs() < 1e-6) {
                        let pair = [p.min(q), p.max(q)];
                        // A narrow periodic row can wrap onto one neighbour twice.
                        if !bonds[bonds.len().saturating_sub(8)..].contains(&pair) {
                            bonds.push(pair);
                            scale.push(s);
                        }
                    }
                }
            }
        }
    }
    (bonds, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/model.md's worked example: W = 100, H = 40, a = 1 gives 47 rows, 4,724 beads, top at
    /// 39.837.
    #[test]
    fn triangular_lattice_matches_model_md_counts() {
        let l = build(LatticeKind::Triangular, 1.0, 100.0, 40.0, Walls::Pinned);
        assert_eq!(l.info.rows, 47);
        assert_eq!(l.info.beads, 4724);
        assert!((l.info.top_y - 39.837).abs() < 5e-4, "top row at {}", l.info.top_y);
        // Bulk beads have 6 bonds; count via degree.
        let mut degree = vec![0; l.pos.len()];
        for b in &l.bonds {
            degree[b[0] as usize] += 1;
            degree[b[1] as usize] += 1;
        }
        assert_eq!(*degree.iter().max().unwrap(), 6);
        let interior = (10 * 101 + 50) as usize; // row 20 (even), column 50
        assert_eq!(degree[interior], 6);
        // Bottom row and wall beads are pinned.
        assert_eq!(l.mobility[0], Vector::ZERO);
        assert_eq!(l.surface.len(), 101);
    }

    #[test]
    fn periodic_rows_wrap_and_every_bead_has_six_bonds_in_the_bulk() {
        let l = build(LatticeKind::Triangular, 1.0, 20.0, 6.0, Walls::Periodic);
        assert_eq!(l.info.period, Some(20.0));
        let mut degree = vec![0; l.pos.len()];
        for b in &l.bonds {
            degree[b[0] as usize] += 1;
            degree[b[1] as usize] += 1;
        }
        let rows = l.info.rows;
        for (i, d) in degree.iter().enumerate() {
            let row = i / 20;
            if row > 0 && row + 1 < rows {
                assert_eq!(*d, 6, "bead {i}");
            }
        }
    }

    #[test]
    fn square_lattice_has_diagonals() {
        let l = build(LatticeKind::Square, 1.0, 10.0, 5.0, Walls::Pinned);
        let diagonals = l.bond_scale.iter().filter(|&&s| s > 1.0).count();
        // 11 x 6 beads: 10*5 cells, two diagonals each; 10*6 + 11*5 straight bonds.
        assert_eq!(diagonals, 2 * 10 * 5);
        assert_eq!(l.bonds.len() - diagonals, 10 * 6 + 11 * 5);
    }
}
