//! Two spheres on a slab (docs/analysis-3d.md, "Two spheres"): each sphere's depth under its
//! centre against their horizontal gap over time (the 3D Fig. 2C), and the coalescence law of
//! 2D (`coalescence`: Y = exp(l_inf / Lc) - exp(l / Lc) linear in t) tested on the gaps, with
//! its decay length free and, given the lone sphere's profile, with the lone sphere's Lc.

use serde::Serialize;

use super::coalescence::{fit_free_law, law_y, window_end, FreeLawFit, END_GAP};
use super::fit::{fit_line, LineFit};
use super::radial::RadialProfile;
use super::slab_data::{depth_under, SlabData, SlabFrame};
use crate::io::format::HeightRow;

/// The law holds when the free fit's R^2 of the gaps is at least this (the gaps follow the
/// law's shape to 1 % of their variance)...
pub const HOLDS_R2: f64 = 0.99;
/// ... and, with a lone reference, the law's Lc is within this fraction of the lone sphere's.
pub const HOLDS_LC: f64 = 0.25;

/// One output time of the pair.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct PairDepth {
    /// Output time.
    pub t: f64,
    /// Horizontal gap between the spheres' surfaces.
    pub gap: f64,
    /// Each sphere's depth under its centre (`slab_data::depth_under`), in id order.
    pub depths: [f64; 2],
}

/// The coalescence law of the pair.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SlabCoalescence {
    /// [first, last] output time fitted: from the settled drift to the last gap above
    /// `coalescence::END_GAP`, as in 2D.
    pub window: [f64; 2],
    /// The gap at the window's start (l_inf).
    pub l_inf: f64,
    /// The law with Lc free.
    pub free: FreeLawFit,
    /// The lone sphere's exponential Lc (with a reference).
    pub lone_decay_length: Option<f64>,
    /// The 2D test with the lone Lc: the line fitted to Y(t) (with a reference).
    pub lone_line: Option<LineFit>,
    /// free Lc / lone Lc (with a reference).
    pub decay_length_ratio: Option<f64>,
    /// `free.r_squared >= HOLDS_R2`, and with a reference `|ratio - 1| <= HOLDS_LC`.
    pub holds: bool,
}

/// Both parts of a two-sphere run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SpherePair {
    /// Depths and gap at every output time with a height field.
    pub depth: Vec<PairDepth>,
    /// The lone sphere's settling depth h(0) (with a reference).
    pub lone_depth: Option<f64>,
    /// With a reference, from the settled drift on: (l, l / Lc, (d_last - d(l)) / h(0)), d the
    /// mean of the two depths (how much deeper they sit at the end than at gap l, 2D's ordinate).
    pub relative_depth: Vec<(f64, f64, f64)>,
    /// The largest |depth_0 - depth_1| over the run.
    pub depth_asymmetry: f64,
    /// The coalescence law (None with a note when too few output times).
    pub coalescence: Option<SlabCoalescence>,
}

/// The first output time at which both spheres have settled into a horizontal drift (vertical
/// speed below horizontal), the 2D rule.
pub(crate) fn settled_index(frames: &[SlabFrame]) -> Option<usize> {
    frames.iter().position(|f| f.t > 0.0 && f.rows.iter().all(|r| r.vy.abs() < r.vx.hypot(r.vz)))
}

/// The pair's analysis; `heights` is surface.csv by output time.
pub fn sphere_pair(
    data: &SlabData,
    heights: &[Vec<HeightRow>],
    lone: Option<&RadialProfile>,
    notes: &mut Vec<String>,
) -> SpherePair {
    let width = 0.5 * data.summary.lattice.spacing;
    let periods = data.periods();
    let depth: Vec<PairDepth> = data
        .frames
        .iter()
        .filter_map(|f| {
            let top = heights.iter().find(|h| h[0].t == f.t)?;
            let d = |i: usize| depth_under(top, f.rows[i].x, f.rows[i].z, periods, width);
            Some(PairDepth { t: f.t, gap: data.gap(&f.rows[0], &f.rows[1]), depths: [d(0)?, d(1)?] })
        })
        .collect();
    if depth.len() < data.frames.len() {
        notes.push(format!(
            "depth against gap: {} of {} output times have no height field with beads under both spheres",
            data.frames.len() - depth.len(),
            data.frames.len()
        ));
    }
    let settled = settled_index(&data.frames);
    let relative_depth = match (lone, settled, depth.last()) {
        (Some(p), Some(k), Some(end)) => {
            let mean = |q: &PairDepth| 0.5 * (q.depths[0] + q.depths[1]);
            let from = data.frames[k].t;
            let lc = p.exponential.length;
            depth
                .iter()
                .filter(|q| q.t >= from)
                .map(|q| (q.gap, q.gap / lc, (mean(end) - mean(q)) / p.settling_depth))
                .collect()
        }
        _ => Vec::new(),
    };
    let depth_asymmetry = depth.iter().map(|q| (q.depths[0] - q.depths[1]).abs()).fold(0.0, f64::max);
    let coalescence = match pair_law(data, settled, lone) {
        Ok(c) => Some(c),
        Err(m) => {
            notes.push(format!("coalescence law: {m}"));
            None
        }
    };
    SpherePair {
        depth,
        lone_depth: lone.map(|p| p.settling_depth),
        relative_depth,
        depth_asymmetry,
        coalescence,
    }
}

/// The coalescence law over the 2D window, with Lc free and with the lone Lc.
fn pair_law(
    data: &SlabData,
    settled: Option<usize>,
    lone: Option<&RadialProfile>,
) -> Result<SlabCoalescence, String> {
    let settled = settled.ok_or("the spheres never settled into a horizontal drift")?;
    let gaps: Vec<f64> = data.frames.iter().map(|f| data.gap(&f.rows[0], &f.rows[1])).collect();
    let end = window_end(&gaps, settled);
    let t: Vec<f64> = data.frames[settled..=end].iter().map(|f| f.t).collect();
    let l = &gaps[settled..=end];
    let free = fit_free_law(&t, l).ok_or_else(|| {
        format!(
            "too few output times ({}) between settling and a gap of {END_GAP} to fit (four needed)",
            t.len()
        )
    })?;
    let l_inf = l[0];
    let lone_lc = lone.map(|p| p.exponential.length);
    let lone_line =
        lone_lc.and_then(|lc| fit_line(&t, &l.iter().map(|&g| law_y(l_inf, g, lc)).collect::<Vec<_>>()));
    let ratio = lone_lc.map(|lc| free.decay_length / lc);
    let holds = free.r_squared >= HOLDS_R2 && ratio.is_none_or(|q| (q - 1.0).abs() <= HOLDS_LC);
    Ok(SlabCoalescence {
        window: [t[0], t[t.len() - 1]],
        l_inf,
        free,
        lone_decay_length: lone_lc,
        lone_line,
        decay_length_ratio: ratio,
        holds,
    })
}
