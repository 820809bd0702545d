//! A uniform cell grid rebuilt by counting sort: O(N) to build, O(cells) per range query.
//!
//! Points outside the bounds given at build time are clamped into the edge cells, and queries
//! clamp the same way, so no point is ever missed (only visited more often than needed).

use rapier2d_f64::math::Vector;

/// A uniform cell grid over points, optionally periodic in x.
#[derive(Debug, Clone, Default)]
pub(crate) struct CellGrid {
    origin: Vector,
    cell: Vector,
    nx: usize,
    ny: usize,
    period: Option<f64>,
    /// `start[c]..start[c + 1]` indexes `items` for cell c.
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// Bins `points` into cells at least `min_cell` wide spanning their bounding box.
    pub(crate) fn build(&mut self, points: &[Vector], min_cell: f64, period: Option<f64>) {
        let (mut lo, mut hi) = (Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY));
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if points.is_empty() {
            lo = Vector::ZERO;
            hi = Vector::ZERO;
        }
        self.period = period;
        let span_x = match period {
            Some(p) => {
                lo.x = 0.0;
                p
            }
            None => hi.x - lo.x,
        };
        // A blown-up state can span any distance: cap the cell count (cells then grow).
        let max_cells = (4 * points.len()).max(1024) as f64;
        let span_y = hi.y - lo.y;
        let mut cell = min_cell;
        let cells = span_x / cell * (span_y / cell);
        if cells.is_nan() || cells > max_cells {
            let grown = (span_x * span_y / max_cells).sqrt();
            cell = if grown.is_finite() { grown.max(min_cell) } else { f64::MAX };
        }
        self.nx = ((span_x / cell) as usize).clamp(1, max_cells as usize);
        self.ny = ((span_y / cell) as usize).clamp(1, max_cells as usize / self.nx);
        self.cell = Vector::new(if period.is_some() { span_x / self.nx as f64 } else { cell }, cell);
        self.origin = lo;
        let ncell = self.nx * self.ny;
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        self.cell_of.clear();
        self.cell_of.reserve(points.len());
        for p in points {
            let c = self.cell_index(*p);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(points.len(), 0);
        let mut fill = self.start[..ncell].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    #[inline]
    fn column(&self, x: f64) -> isize {
        floor_to_isize((x - self.origin.x) / self.cell.x)
    }

    #[inline]
    fn row(&self, y: f64) -> usize {
        floor_to_isize((y - self.origin.y) / self.cell.y).clamp(0, self.ny as isize - 1) as usize
    }

    #[inline]
    fn wrap_column(&self, ix: isize) -> usize {
        match self.period {
            Some(_) => ix.rem_euclid(self.nx as isize) as usize,
            None => ix.clamp(0, self.nx as isize - 1) as usize,
        }
    }

    #[inline]
    fn cell_index(&self, p: Vector) -> usize {
        self.row(p.y) * self.nx + self.wrap_column(self.column(p.x))
    }

    /// Calls `visit(i)` for every point that may lie within `radius` of `centre`
    /// (a superset: the caller tests the distance).
    pub(crate) fn for_each_near(&self, centre: Vector, radius: f64, mut visit: impl FnMut(usize)) {
        if self.items.is_empty() {
            return;
        }
        let (r0, r1) = (self.row(centre.y - radius), self.row(centre.y + radius));
        let (c0, c1) = (self.column(centre.x - radius), self.column(centre.x + radius));
        let columns: Vec<usize> = match self.period {
            Some(_) if (c1 - c0 + 1) as usize >= self.nx => (0..self.nx).collect(),
            Some(_) => (c0..=c1).map(|c| self.wrap_column(c)).collect(),
            None => (self.wrap_column(c0)..=self.wrap_column(c1)).collect(),
        };
        for row in r0..=r1 {
            for &col in &columns {
                let c = row * self.nx + col;
                for &i in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    visit(i as usize);
                }
            }
        }
    }
}

/// floor() without the libm call that baseline x86-64 makes of `f64::floor`.
#[inline(always)]
fn floor_to_isize(v: f64) -> isize {
    let t = v as isize;
    t - ((t as f64) > v) as isize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::separation;
    use crate::util::SplitMix64;

    /// The grid must find exactly the brute-force neighbours, periodic or not.
    #[test]
    fn range_query_matches_brute_force() {
        let mut rng = SplitMix64::new(7);
        let pts: Vec<Vector> =
            (0..500).map(|_| Vector::new(rng.next_f64() * 30.0, rng.next_f64() * 10.0)).collect();
        for period in [None, Some(30.0)] {
            let mut g = CellGrid::default();
            g.build(&pts, 2.0, period);
            for q in 0..40 {
                let c = Vector::new(rng.next_f64() * 34.0 - 2.0, rng.next_f64() * 14.0 - 2.0);
                let r = 0.5 + 4.0 * (q as f64 / 40.0);
                let mut found = Vec::new();
                g.for_each_near(c, r, |i| {
                    if separation(c, pts[i], period).length() < r {
                        found.push(i)
                    }
                });
                found.sort();
                found.dedup();
                let brute: Vec<usize> =
                    (0..pts.len()).filter(|&i| separation(c, pts[i], period).length() < r).collect();
                assert_eq!(found, brute, "period {period:?}, query {q}");
            }
        }
    }

    /// A blown-up state (points 1e12 apart, or not finite) must neither panic nor lose points.
    #[test]
    fn huge_or_non_finite_extents_are_safe() {
        let pts = vec![
            Vector::new(0.0, 0.0),
            Vector::new(1.0, 0.5),
            Vector::new(1e12, -1e12),
            Vector::new(f64::NAN, 0.0),
        ];
        let mut g = CellGrid::default();
        g.build(&pts, 1.0, None);
        let mut found = Vec::new();
        g.for_each_near(Vector::new(0.5, 0.0), 1.5, |i| found.push(i));
        assert!(found.contains(&0) && found.contains(&1));
    }
}
