//! Settling depth against gap for two cylinders (paper Fig. 2C).
//!
//! How we read the paper's axes: `xi0(l)` is the extra depth delta(l) a cylinder sinks below
//! a lone cylinder because its neighbour's dent reaches it at gap l, and `h(0)` is the lone
//! cylinder's own settling depth. The ordinate `(xi0(0) - xi0(l)) / h(0)` is then how much
//! deeper a cylinder sits at contact than at gap l, in units of a lone cylinder's dent: an
//! interaction-energy curve, 0 at contact, rising to a plateau. Superposing two lone profiles
//! `xi = -A exp(-d/Lc)` (d from the centre, so the neighbour's dent at a centre is at d = l + 2R)
//! predicts `A exp(-2R/Lc) (1 - exp(-l/Lc)) / h(0)`. delta is read from the cylinders' centre
//! heights (the gel holds each at a fixed stand-off, so the centre sinks with the dent).

use serde::Serialize;

use super::coalescence::{frame_gap, settled_index};
use super::reference::LONE_SETTLE_TIME;
use super::run_data::CylinderFrame;

/// Fig. 2C of a two-cylinder run.
#[derive(Debug, Clone, Serialize)]
pub struct DepthVsGap {
    /// The lone cylinder's settling depth h(0).
    pub lone_depth: f64,
    /// The lone cylinder's centre height.
    pub lone_centre_y: f64,
    /// Lc of the lone-cylinder profile.
    pub decay_length: f64,
    /// Extra depth at the last output time (contact, if they coalesced).
    pub delta_at_contact: f64,
    /// (l, l/Lc, measured ordinate, superposition prediction), from the lone reference's settling
    /// time on.
    pub series: Vec<(f64, f64, f64, f64)>,
}

/// What Fig. 2C is computed from.
pub struct DepthInput<'a> {
    /// The run's output times, each with both cylinders.
    pub frames: &'a [CylinderFrame],
    /// The two radii.
    pub radius: [f64; 2],
    /// The lone cylinder's settling depth h(0).
    pub lone_depth: f64,
    /// The lone cylinder's centre height.
    pub lone_centre_y: f64,
    /// Lc of the lone-cylinder profile.
    pub decay_length: f64,
    /// A of the lone-cylinder profile.
    pub amplitude: f64,
    /// The gel's period, with periodic walls.
    pub period: Option<f64>,
}

/// Fig. 2C of a two-cylinder run, from the lone reference's settling time on.
pub fn depth_vs_gap(input: &DepthInput) -> Result<DepthVsGap, String> {
    // Compare at the settling age of the lone reference: earlier the dents are still deepening.
    let settled = settled_index(input.frames).ok_or("the cylinders never settled")?;
    let t_ref = input.frames[0].t + LONE_SETTLE_TIME;
    let start = (settled..input.frames.len())
        .find(|&k| input.frames[k].t >= t_ref)
        .ok_or_else(|| format!("the run ends before t = {t_ref}, the settling time of the lone reference"))?;
    let frames = &input.frames[start..];
    let delta = |f: &CylinderFrame| input.lone_centre_y - 0.5 * (f.rows[0].y + f.rows[1].y);
    let at_contact = delta(frames.last().ok_or("no settled output time")?);
    let (lc, h0) = (input.decay_length, input.lone_depth);
    let r = 0.5 * (input.radius[0] + input.radius[1]);
    let scale = input.amplitude * (-2.0 * r / lc).exp() / h0;
    let series = frames
        .iter()
        .map(|f| {
            let l = frame_gap(f, input.radius, input.period);
            (l, l / lc, (at_contact - delta(f)) / h0, scale * (1.0 - (-l.max(0.0) / lc).exp()))
        })
        .collect();
    Ok(DepthVsGap {
        lone_depth: h0,
        lone_centre_y: input.lone_centre_y,
        decay_length: lc,
        delta_at_contact: at_contact,
        series,
    })
}
