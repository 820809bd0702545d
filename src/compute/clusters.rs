//! Gaps and clusters: gap = centre distance minus both radii (edge to edge; in 3D between the
//! closest points of the bodies' axes); bodies whose gap is below a contact tolerance belong
//! to one cluster (transitively).

use rapier2d_f64::math::Vector;
use rapier3d_f64::math::Vector as Vector3;

use crate::force::soft_contact::closest_points;
use crate::force::Body;
use crate::geometry::separation;

/// Edge-to-edge gap of two cylinders (centres `a`, `b`, radii `ra`, `rb`): centre distance, by
/// minimum image with a period, minus both radii.
pub fn pair_gap(a: Vector, ra: f64, b: Vector, rb: f64, period: Option<f64>) -> f64 {
    separation(a, b, period).length() - ra - rb
}

/// Neighbours in order of x with their gap (n - 1 pairs; with periodic walls n pairs for
/// n >= 2, the last one across the seam, from the rightmost cylinder to the leftmost).
pub fn neighbour_pairs(pos: &[Vector], radius: &[f64], period: Option<f64>) -> Vec<([usize; 2], f64)> {
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by(|&a, &b| pos[a].x.total_cmp(&pos[b].x));
    // Neighbours in x are measured directly (not by minimum image, which for two cylinders
    // would give the seam gap twice).
    let mut pairs: Vec<([usize; 2], f64)> = order
        .windows(2)
        .map(|w| ([w[0], w[1]], pair_gap(pos[w[0]], radius[w[0]], pos[w[1]], radius[w[1]], None)))
        .collect();
    if let (Some(p), true) = (period, pos.len() > 1) {
        let (first, last) = (order[0], order[pos.len() - 1]);
        let wrapped = pos[first] + Vector::new(p, 0.0);
        pairs.push(([last, first], pair_gap(pos[last], radius[last], wrapped, radius[first], None)));
    }
    pairs
}

/// The gaps of `neighbour_pairs`.
pub fn neighbour_gaps(pos: &[Vector], radius: &[f64], period: Option<f64>) -> Vec<f64> {
    neighbour_pairs(pos, radius, period).into_iter().map(|(_, g)| g).collect()
}

/// A cluster label per cylinder: 0, 1, ... numbered by each cluster's leftmost member.
pub fn cluster_labels(pos: &[Vector], radius: &[f64], tolerance: f64, period: Option<f64>) -> Vec<usize> {
    labels_by(
        pos.len(),
        |i| pos[i].x,
        |i, j| pair_gap(pos[i], radius[i], pos[j], radius[j], period),
        tolerance,
    )
}

/// Edge-to-edge gap of two 3D bodies (spheres, rods): the distance between the closest points
/// of their axis segments, by minimum image in each periodic horizontal axis (`periods`: x,
/// z), minus both radii.
pub fn body_gap(a: &Body<Vector3>, b: &Body<Vector3>, periods: [Option<f64>; 2]) -> f64 {
    let mut d = b.pos - a.pos;
    for (c, period) in [(&mut d.x, periods[0]), (&mut d.z, periods[1])] {
        if let Some(period) = period {
            *c -= period * (*c / period).round();
        }
    }
    let (p, q) = closest_points(a.half_axis, d, b.half_axis);
    (q - p).length() - a.radius - b.radius
}

/// A cluster label per 3D body (gaps by `body_gap`): 0, 1, ... numbered by each cluster's
/// member of least x.
pub fn body_cluster_labels(
    bodies: &[Body<Vector3>],
    tolerance: f64,
    periods: [Option<f64>; 2],
) -> Vec<usize> {
    labels_by(bodies.len(), |i| bodies[i].pos.x, |i, j| body_gap(&bodies[i], &bodies[j], periods), tolerance)
}

/// Labels of the transitive clusters of `n` bodies, two joined when `gap(i, j) < tolerance`,
/// numbered in order of `x`.
fn labels_by(
    n: usize,
    x: impl Fn(usize) -> f64,
    gap: impl Fn(usize, usize) -> f64,
    tolerance: f64,
) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if gap(i, j) < tolerance {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x(a).total_cmp(&x(b)));
    let mut label_of_root = vec![usize::MAX; n];
    let mut labels = vec![0; n];
    let mut next = 0;
    for &i in &order {
        let r = root(&mut parent, i);
        if label_of_root[r] == usize::MAX {
            label_of_root[r] = next;
            next += 1;
        }
        labels[i] = label_of_root[r];
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clusters_are_transitive_and_numbered_left_to_right() {
        let r = [1.0; 4];
        // 2-3 touch, 3-0 touch (chain), 1 is alone on the left.
        let pos =
            [Vector::new(6.05, 0.0), Vector::new(-10.0, 0.0), Vector::new(2.0, 0.0), Vector::new(4.02, 0.0)];
        let labels = cluster_labels(&pos, &r, 0.1, None);
        assert_eq!(labels, vec![1, 0, 1, 1]);
        let gaps = neighbour_gaps(&pos, &r, None);
        assert_eq!(gaps.len(), 3);
        assert!((gaps[1] - 0.02).abs() < 1e-12 && (gaps[2] - 0.03).abs() < 1e-12);
        // Across a periodic seam, x = 0.5 and x = 19.6 in a period of 20 are 0.9 apart.
        let p = [Vector::new(0.5, 0.0), Vector::new(19.6, 0.0)];
        assert_eq!(cluster_labels(&p, &[0.4, 0.4], 0.2, Some(20.0)), vec![0, 0]);
        assert_eq!(cluster_labels(&p, &[0.4, 0.4], 0.2, None), vec![0, 1]);
    }

    fn body(x: f64, z: f64, half_axis: Vector3, radius: f64) -> Body<Vector3> {
        Body {
            pos: Vector3::new(x, 1.0, z),
            half_axis,
            radius,
            mass: 1.0,
            weight: 1.0,
            sigma: 0.0,
            cutoff: 0.0,
        }
    }

    #[test]
    fn body_gaps_are_between_axes_and_across_both_seams() {
        // Two spheres of radius 1, centres 2.5 apart: gap 0.5 (exact in binary).
        let (a, b) = (body(0.0, 0.0, Vector3::ZERO, 1.0), body(1.5, 2.0, Vector3::ZERO, 1.0));
        assert_eq!(body_gap(&a, &b, [None, None]), 0.5);
        // A rod along x from -2 to 2 and a sphere 1.5 above its axis's middle in z: the
        // closest point is the middle, not the centre-to-centre line's end.
        let rod = body(0.0, 0.0, Vector3::new(2.0, 0.0, 0.0), 0.5);
        let s = body(1.0, 1.5, Vector3::ZERO, 0.5);
        assert_eq!(body_gap(&rod, &s, [None, None]), 0.5);
        // Across the z seam of a period 10: z = 0.5 and z = 9.0 are 1.5 apart.
        let (c, d) = (body(0.0, 0.5, Vector3::ZERO, 0.5), body(0.0, 9.0, Vector3::ZERO, 0.5));
        assert_eq!(body_gap(&c, &d, [None, Some(10.0)]), 0.5);
        assert_eq!(body_gap(&c, &d, [None, None]), 7.5);
        // Transitive clusters, numbered by least x: 2-0 touch, 1 alone.
        let bodies = [body(3.0, 0.0, Vector3::ZERO, 1.0), body(-9.0, 0.0, Vector3::ZERO, 1.0), s_at(5.01)];
        assert_eq!(body_cluster_labels(&bodies, 0.1, [None, None]), vec![1, 0, 1]);
    }

    fn s_at(x: f64) -> Body<Vector3> {
        body(x, 0.0, Vector3::ZERO, 1.0)
    }
}
