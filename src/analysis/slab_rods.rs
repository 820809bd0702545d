//! Two rods on a slab (docs/analysis-3d.md, "Two rods"): the signed angle between their axes
//! in the horizontal plane against time (from bodies.csv's quaternions), its rate, the
//! vertical torque on each by term (the gel field's, friction's: the vertical component is
//! what turns a rod lying flat), their closest horizontal gap, and how far each axis tilts
//! out of the plane (a tilted rod's angle in the plane is a projection: noted past
//! `TILT_LIMIT`).

use serde::Serialize;

use super::fit::fit_line;
use super::rod_dent::{push, LoneRod};
use super::slab_data::{axis, SlabData, SlabFrame, SlabRow};

/// Past this tilt (degrees) of an axis out of the horizontal plane the rods are no longer
/// lying on the slab and their angle in the plane is a projection; a note says so.
pub const TILT_LIMIT: f64 = 10.0;

/// One output time of the pair of rods.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct RodPoint {
    /// Output time.
    pub t: f64,
    /// Each axis's heading in the plane: degrees from x towards z (a scenario's `angle`),
    /// in (-90, 90] (an axis is a line).
    pub headings: [f64; 2],
    /// The second rod's heading less the first's, in (-90, 90] degrees.
    pub angle: f64,
    /// d angle / dt, degrees per time unit (central differences; one-sided at the ends).
    pub rate: f64,
    /// Each axis's tilt out of the horizontal plane, degrees.
    pub tilts: [f64; 2],
    /// The gel field's torque about each centre, vertical (y) component.
    pub field_torque: [f64; 2],
    /// Friction's torque, vertical component.
    pub friction_torque: [f64; 2],
    /// Horizontal gap between the rods' surfaces.
    pub gap: f64,
}

/// The rods' analysis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RodPair {
    /// The rods' ids.
    pub ids: [usize; 2],
    /// Every output time.
    pub series: Vec<RodPoint>,
    /// The angle at the first and the last output time, degrees.
    pub angle_range: [f64; 2],
    /// (last - first angle) / (last - first time), degrees per time unit.
    pub mean_rate: f64,
    /// The smallest horizontal gap and its time.
    pub closest_gap: [f64; 2],
    /// The largest tilt of either axis, degrees, and its time.
    pub max_tilt: [f64; 2],
    /// One of the rods run alone from its start (`--reference`), and the neighbour's
    /// predicted push: `None` without a lone-rod reference.
    pub alone: Option<RodAlone>,
}

/// One of the two rods run alone on the same gel from the same start: what it does without
/// its neighbour (the lattice's own pull on a rod's heading), and the superposed dent's
/// prediction of what the neighbour adds (docs/analysis-3d.md, "The rod alone").
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RodAlone {
    /// The reference run's folder.
    pub run: String,
    /// Which of the pair's rods it is (the one starting at its pose).
    pub id: usize,
    /// (t, heading in degrees) of the lone rod at each output time, unwrapped about its start
    /// (within 90 degrees of it).
    pub headings: Vec<[f64; 2]>,
    /// Its smallest and largest heading after t = 0, degrees.
    pub heading_range: [f64; 2],
    /// Mean heading over the output times after t = 0 up to the shorter run's end: [alone,
    /// in the pair], degrees.
    pub mean_heading: [f64; 2],
    /// In the pair less alone, degrees.
    pub measured_shift: f64,
    /// The lone rod's vertical gel torque against its heading, least squares over the output
    /// times after t = 0: `ty = k (heading - heading0)`, as [k per degree, heading0, R²].
    pub stiffness: [f64; 3],
    /// (t, torque) the neighbour's dent (the lone rod's, laid at the neighbour's pose) is
    /// predicted to put on this rod at each output time after t = 0 of the pair
    /// (`rod_dent::push`).
    pub predicted_torque: Vec<[f64; 2]>,
    /// Their mean.
    pub predicted_mean_torque: f64,
    /// The heading shift that torque predicts against the lone rod's stiffness: `-mean / k`,
    /// degrees (a negative torque turns the heading up).
    pub predicted_shift: f64,
}

/// An angle in degrees folded into (-90, 90].
fn fold(a: f64) -> f64 {
    let f = a - 180.0 * (a / 180.0).round();
    if f <= -90.0 {
        f + 180.0
    } else {
        f
    }
}

/// A rod's heading (degrees from x towards z, folded) and its tilt out of the plane.
pub fn heading_and_tilt(r: &SlabRow) -> (f64, f64) {
    let [ax, ay, az] = axis(r);
    (fold(az.atan2(ax).to_degrees()), ay.abs().atan2(ax.hypot(az)).to_degrees())
}

/// The analysis of the rods `ids` of `data`.
pub fn rod_pair(data: &SlabData, ids: [usize; 2], notes: &mut Vec<String>) -> RodPair {
    let mut series: Vec<RodPoint> = data
        .frames
        .iter()
        .map(|f| {
            let (a, b) = (&f.rows[ids[0]], &f.rows[ids[1]]);
            let ((ha, ta), (hb, tb)) = (heading_and_tilt(a), heading_and_tilt(b));
            RodPoint {
                t: f.t,
                headings: [ha, hb],
                angle: fold(hb - ha),
                rate: 0.0,
                tilts: [ta, tb],
                field_torque: [a.ty_field, b.ty_field],
                friction_torque: [a.ty_friction, b.ty_friction],
                gap: data.gap(a, b),
            }
        })
        .collect();
    rates(&mut series);
    let (first, last) = (series[0], series[series.len() - 1]);
    let span = last.t - first.t;
    let closest = series.iter().min_by(|p, q| p.gap.total_cmp(&q.gap)).expect("one frame at least");
    let tilt = |p: &RodPoint| p.tilts[0].max(p.tilts[1]);
    let tilted = series.iter().max_by(|p, q| tilt(p).total_cmp(&tilt(q))).expect("one frame at least");
    if tilt(tilted) > TILT_LIMIT {
        let from = series.iter().find(|p| tilt(p) > TILT_LIMIT).map_or(f64::NAN, |p| p.t);
        notes.push(format!(
            "rods: an axis tilts {:.1} degrees out of the horizontal plane at t = {} (more than {TILT_LIMIT} from \
             t = {from} on): the rods no longer lie on the slab, and their angle in the plane is a projection",
            tilt(tilted),
            tilted.t
        ));
    }
    RodPair {
        ids,
        angle_range: [first.angle, last.angle],
        mean_rate: if span > 0.0 { (last.angle - first.angle) / span } else { 0.0 },
        closest_gap: [closest.gap, closest.t],
        max_tilt: [tilt(tilted), tilted.t],
        series,
        alone: None,
    }
}

/// The rod of `pair` that `lone` (a run of one rod on the same gel) starts as, compared with
/// it alone; `None`, with a note, when the lone rod starts at neither rod's pose or on
/// another gel.
pub fn rod_alone(
    data: &SlabData,
    pair: &RodPair,
    lone: &LoneRod,
    notes: &mut Vec<String>,
) -> Option<RodAlone> {
    let ldata = &lone.data;
    let (id, other) = matching_rod(data, pair, ldata, notes)?;
    let b = &data.bodies()[id];
    let end = data.frames[data.frames.len() - 1].t.min(ldata.frames[ldata.frames.len() - 1].t);
    // Headings unwrapped about the start's (folded ones would jump by 180 degrees at +-90).
    let start = heading_and_tilt(&ldata.frames[0].rows[0]).0;
    let heading = |r: &SlabRow| start + fold(heading_and_tilt(r).0 - start);
    let headings: Vec<[f64; 2]> = ldata.frames.iter().map(|f| [f.t, heading(&f.rows[0])]).collect();
    let after: Vec<&SlabFrame> = ldata.frames.iter().filter(|f| f.t > 0.0 && f.t <= end).collect();
    let pair_after: Vec<&SlabFrame> = data.frames.iter().filter(|f| f.t > 0.0 && f.t <= end).collect();
    if after.len() < 3 || pair_after.is_empty() {
        notes.push(
            "rods: the lone-rod reference has fewer than three output times after t = 0: not compared".into(),
        );
        return None;
    }
    let lone_h: Vec<f64> = after.iter().map(|f| heading(&f.rows[0])).collect();
    let lone_t: Vec<f64> = after.iter().map(|f| f.rows[0].ty_field).collect();
    let pair_h: Vec<f64> = pair_after.iter().map(|f| heading(&f.rows[id])).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let Some(line) = fit_line(&lone_h, &lone_t) else {
        notes.push("rods: the lone rod's torque against its heading has no line to fit: not compared".into());
        return None;
    };
    let (k_deg, h0, r2) = (line.slope, -line.intercept / line.slope, line.r_squared);
    let predicted: Vec<[f64; 2]> = pair_after
        .iter()
        .filter_map(|f| {
            push(&lone.dent, &f.rows[other], &f.rows[id], b.weight, b.length, data.periods())
                .map(|(_, t)| [f.t, t])
        })
        .collect();
    if predicted.len() < pair_after.len() {
        notes.push("rods: the neighbour's axis leaves the lone rod's sampled slab at some output times: their predicted torque is left out".into());
    }
    let predicted_mean = mean(&predicted.iter().map(|p| p[1]).collect::<Vec<_>>());
    let lo = lone_h.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = lone_h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(RodAlone {
        run: ldata.dir.display().to_string(),
        id,
        headings,
        heading_range: [lo, hi],
        mean_heading: [mean(&lone_h), mean(&pair_h)],
        measured_shift: mean(&pair_h) - mean(&lone_h),
        stiffness: [k_deg, h0, r2],
        predicted_torque: predicted,
        predicted_mean_torque: predicted_mean,
        predicted_shift: -predicted_mean / k_deg,
    })
}

/// The pair's rod that `ldata`'s lone rod starts as, and the other: `None`, with a note,
/// when it starts at neither rod's pose, or is another rod on another gel.
fn matching_rod(
    data: &SlabData,
    pair: &RodPair,
    ldata: &SlabData,
    notes: &mut Vec<String>,
) -> Option<(usize, usize)> {
    let start = &ldata.frames[0].rows[0];
    let matches = |r: &SlabRow| {
        let (h, l) = (heading_and_tilt(r).0, heading_and_tilt(start).0);
        (r.x - start.x).abs() < 1e-9 && (r.z - start.z).abs() < 1e-9 && fold(h - l).abs() < 1e-6
    };
    let Some(k) = (0..2).find(|&k| matches(&data.frames[0].rows[pair.ids[k]])) else {
        notes.push(format!(
            "rods: the lone-rod reference {} starts at (x, z) = ({}, {}), at neither rod's start: not compared",
            ldata.dir.display(),
            start.x,
            start.z
        ));
        return None;
    };
    let (id, other) = (pair.ids[k], pair.ids[1 - k]);
    let (b, lb) = (&data.bodies()[id], &ldata.bodies()[0]);
    let same_gel =
        serde_json::to_value(&data.summary.lattice).ok() == serde_json::to_value(&ldata.summary.lattice).ok();
    if !same_gel || (b.radius, b.length, b.weight) != (lb.radius, lb.length, lb.weight) {
        notes.push(format!(
            "rods: the lone-rod reference {} has another gel or another rod: not compared",
            ldata.dir.display()
        ));
        return None;
    }
    Some((id, other))
}

/// The angle's rate by central differences (one-sided at the ends; 0 for a single frame).
fn rates(series: &mut [RodPoint]) {
    let n = series.len();
    if n < 2 {
        return;
    }
    for k in 0..n {
        let (i, j) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let (a, b) = (&series[i], &series[j]);
        series[k].rate = fold(b.angle - a.angle) / (b.t - a.t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(angle_deg: f64, tilt_deg: f64) -> SlabRow {
        // A turn about y by -angle (`dynamics::rigid3::lying_at`), then about the new z by the tilt.
        let (h, p) = (-0.5 * angle_deg.to_radians(), 0.5 * tilt_deg.to_radians());
        // q = q_y(h) q_z(p) = (cos h cos p, sin h sin p, sin h cos p, cos h sin p).
        let (qw, qx, qy, qz) = (h.cos() * p.cos(), h.sin() * p.sin(), h.sin() * p.cos(), h.cos() * p.sin());
        SlabRow {
            t: 0.0,
            id: 0,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            qw,
            qx,
            qy,
            qz,
            vx: 0.0,
            vy: 0.0,
            vz: 0.0,
            ty_field: 0.0,
            ty_friction: 0.0,
            cluster: 0,
        }
    }

    /// A rod laid at a scenario's angle has that heading and no tilt; tilted, the heading is
    /// kept and the tilt is read back (to rounding, 1e-12 degrees); an axis is a line, so
    /// headings fold into (-90, 90].
    #[test]
    fn headings_and_tilts_are_read_from_the_quaternion() {
        for a in [0.0, 30.0, -45.0, 89.0] {
            let (h, t) = heading_and_tilt(&row(a, 0.0));
            assert!((h - a).abs() < 1e-12 && t.abs() < 1e-12, "{a}: {h} {t}");
            let (h, t) = heading_and_tilt(&row(a, 20.0));
            assert!((h - a).abs() < 1e-12 && (t - 20.0).abs() < 1e-12, "{a}: {h} {t}");
        }
        assert!((heading_and_tilt(&row(150.0, 0.0)).0 + 30.0).abs() < 1e-12);
        assert_eq!((fold(90.0), fold(-90.0), fold(180.0)), (90.0, 90.0, 0.0));
    }
}
