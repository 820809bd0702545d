//! A uniform cell grid rebuilt by counting sort: O(N) to build, O(cells) per range query.
//!
//! Points outside the bounds given at build time are clamped into the edge cells, and queries
//! clamp the same way, so no point is ever missed (only visited more often than needed).

use super::SpaceVector;

/// A uniform cell grid over points of either dimension, on axes (x, y, z): periodic or
/// clamped in x and z, clamped in y; a 2D grid has one cell along z.
#[derive(Debug, Clone, Default)]
pub(crate) struct CellGrid {
    origin: [f64; 3],
    cell: [f64; 3],
    n: [usize; 3],
    period: [Option<f64>; 3],
    /// `start[c]..start[c + 1]` indexes `items` for cell c.
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// Bins `points` into cells at least `min_cell` wide spanning their bounding box (and the
    /// whole period along a periodic axis).
    pub(crate) fn build<V: SpaceVector>(&mut self, points: &[V], min_cell: f64, periods: V::Periods) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in points {
            for (a, v) in p.xyz().into_iter().enumerate() {
                lo[a] = lo[a].min(v);
                hi[a] = hi[a].max(v);
            }
        }
        if points.is_empty() {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        self.period = V::axis_periods(periods);
        let mut span = [0.0; 3];
        for a in 0..3 {
            span[a] = match self.period[a] {
                Some(p) => {
                    lo[a] = 0.0;
                    p
                }
                None => hi[a] - lo[a],
            };
        }
        let axes = V::DIM as i32;
        let spanned: Vec<usize> = if axes == 2 { vec![0, 1] } else { vec![0, 1, 2] };
        // A blown-up state can span any distance: cap the cell count (cells then grow).
        let max_cells = (4 * points.len()).max(1024) as f64;
        let mut cell = min_cell;
        let cells: f64 = spanned.iter().map(|&a| span[a] / cell).product();
        if cells.is_nan() || cells > max_cells {
            let volume: f64 = spanned.iter().map(|&a| span[a]).product();
            let grown = (volume / max_cells).powf(1.0 / axes as f64);
            cell = if grown.is_finite() { grown.max(min_cell) } else { f64::MAX };
        }
        let mut left = max_cells as usize;
        self.n = [1; 3];
        for &a in &spanned {
            self.n[a] = ((span[a] / cell) as usize).clamp(1, left.max(1));
            left /= self.n[a];
            self.cell[a] = if self.period[a].is_some() { span[a] / self.n[a] as f64 } else { cell };
        }
        self.origin = lo;
        self.fill(points);
    }

    /// The counting sort of `points` into the cells.
    fn fill<V: SpaceVector>(&mut self, points: &[V]) {
        let ncell = self.n.iter().product::<usize>();
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        self.cell_of.clear();
        self.cell_of.reserve(points.len());
        for p in points {
            let p = p.xyz();
            let c = self.cell_index([self.cell_on(0, p[0]), self.cell_on(1, p[1]), self.cell_on(2, p[2])]);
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

    /// The unwrapped, unclamped cell of coordinate `v` on `axis`.
    #[inline]
    fn raw_cell(&self, axis: usize, v: f64) -> isize {
        if self.n[axis] == 1 && self.period[axis].is_none() {
            return 0;
        }
        floor_to_isize((v - self.origin[axis]) / self.cell[axis])
    }

    /// Cell `i` on `axis`, wrapped on a periodic axis and clamped on another.
    #[inline]
    fn wrap(&self, axis: usize, i: isize) -> usize {
        match self.period[axis] {
            Some(_) => i.rem_euclid(self.n[axis] as isize) as usize,
            None => i.clamp(0, self.n[axis] as isize - 1) as usize,
        }
    }

    #[inline]
    fn cell_on(&self, axis: usize, v: f64) -> usize {
        self.wrap(axis, self.raw_cell(axis, v))
    }

    #[inline]
    fn cell_index(&self, [x, y, z]: [usize; 3]) -> usize {
        (z * self.n[1] + y) * self.n[0] + x
    }

    /// The (unwrapped) cells a query from `lo` to `hi` covers on `axis`: every cell once.
    fn cell_range(&self, axis: usize, lo: f64, hi: f64) -> (isize, isize) {
        let (c0, c1) = (self.raw_cell(axis, lo), self.raw_cell(axis, hi));
        match self.period[axis] {
            Some(_) if (c1 - c0 + 1) as usize >= self.n[axis] => (0, self.n[axis] as isize - 1),
            Some(_) => (c0, c1),
            None => (self.wrap(axis, c0) as isize, self.wrap(axis, c1) as isize),
        }
    }

    /// Calls `visit(i)` for every point that may lie within `radius` of `centre`
    /// (a superset: the caller tests the distance).
    pub(crate) fn for_each_near<V: SpaceVector>(&self, centre: V, radius: f64, mut visit: impl FnMut(usize)) {
        if self.items.is_empty() {
            return;
        }
        let c = centre.xyz();
        let range = |a: usize| self.cell_range(a, c[a] - radius, c[a] + radius);
        let ((x0, x1), (y0, y1), (z0, z1)) = (range(0), range(1), range(2));
        for z in z0..=z1 {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let cell = self.cell_index([self.wrap(0, x), self.wrap(1, y), self.wrap(2, z)]);
                    for &i in &self.items[self.start[cell] as usize..self.start[cell + 1] as usize] {
                        visit(i as usize);
                    }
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
    use rapier2d_f64::math::Vector;
    use rapier3d_f64::math::Vector as Vector3;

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

    /// In 3D, periodic in x, z, both or neither: exactly the brute-force neighbours.
    #[test]
    fn range_query_matches_brute_force_in_3d() {
        let mut rng = SplitMix64::new(8);
        let pts: Vec<Vector3> = (0..800)
            .map(|_| Vector3::new(rng.next_f64() * 20.0, rng.next_f64() * 6.0, rng.next_f64() * 14.0))
            .collect();
        for periods in [[None, None], [Some(20.0), None], [None, Some(14.0)], [Some(20.0), Some(14.0)]] {
            let mut g = CellGrid::default();
            g.build(&pts, 1.5, periods);
            for q in 0..40 {
                let c = Vector3::new(
                    rng.next_f64() * 24.0 - 2.0,
                    rng.next_f64() * 8.0,
                    rng.next_f64() * 18.0 - 2.0,
                );
                let r = 0.5 + 5.0 * (q as f64 / 40.0);
                let mut found = Vec::new();
                g.for_each_near(c, r, |i| {
                    if separation(c, pts[i], periods).length() < r {
                        found.push(i)
                    }
                });
                found.sort();
                let before = found.len();
                found.dedup();
                assert_eq!(before, found.len(), "a point visited twice: periods {periods:?}, query {q}");
                let brute: Vec<usize> =
                    (0..pts.len()).filter(|&i| separation(c, pts[i], periods).length() < r).collect();
                assert_eq!(found, brute, "periods {periods:?}, query {q}");
            }
        }
    }
}
