//! `analyze`: a run folder read and measured whole, into one serialisable `Analysis`.

use serde::Serialize;
use std::path::Path;

use super::coalescence::{coalescence_law, CoalescenceLaw, LawInput};
use super::depth::{depth_vs_gap, DepthInput, DepthVsGap};
use super::error::AnalysisError;
use super::history::{cluster_history, ClusterHistory};
use super::profile::{analyse_profile, settling_depth, Disk};
use super::reference::LoneReference;
use super::run_data::RunData;
use crate::compute::SurfacePoint;
use crate::scenario::Walls;

/// Each cylinder at the last output time.
#[derive(Debug, Clone, Serialize)]
pub struct CylinderDepth {
    /// Cylinder id.
    pub id: usize,
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// -xi under the cylinder's centre.
    pub settling_depth: f64,
    /// Centre height above the unloaded surface.
    pub centre_height: f64,
}

/// Everything `analyze` measures on a run folder (analysis.json).
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// The run's name.
    pub run: String,
    /// Number of cylinders.
    pub cylinders: usize,
    /// The last output time.
    pub final_time: f64,
    /// The outcome from summary.json (`complete`, `arrested`, `running`), if it is there.
    pub outcome: Option<String>,
    /// When the outcome was reached (summary.json).
    pub outcome_time: Option<f64>,
    /// Arrested runs: the largest fraction of static friction a cylinder uses (summary.json).
    pub static_friction_use: Option<f64>,
    /// The lone-cylinder profile: the run's own for one cylinder, else a reference.
    pub reference: LoneReference,
    /// Each cylinder's settling depth at the last output time.
    pub settling: Vec<CylinderDepth>,
    /// Two cylinders: the coalescence law (Fig. 2D).
    pub coalescence: Option<CoalescenceLaw>,
    /// Two cylinders: settling depth against gap (Fig. 2C).
    pub depth_vs_gap: Option<DepthVsGap>,
    /// Two or more cylinders: the cluster history (Fig. 3).
    pub clusters: Option<ClusterHistory>,
    /// Parts that could not be computed, and why (the rest of the analysis stands).
    pub notes: Vec<String>,
}

/// The cylinders of the last output time as analysis disks.
pub(crate) fn disks(data: &RunData) -> Vec<Disk> {
    let specs = data.scenario.cylinder_specs();
    data.last_cylinders()
        .rows
        .iter()
        .zip(&specs)
        .map(|(r, s)| Disk {
            x: r.x,
            y: r.y,
            radius: s.radius,
            sigma: s.sigma,
            cutoff: s.cutoff,
            weight: s.weight,
        })
        .collect()
}

fn surface_points(data: &RunData) -> Vec<SurfacePoint> {
    data.final_surface.iter().map(|r| SurfacePoint { x: r.x, y: r.y, xi: r.xi }).collect()
}

/// The profile of a single-cylinder run folder, as a lone reference (`source` names it).
pub fn own_profile(data: &RunData, source: &str) -> Result<LoneReference, AnalysisError> {
    let d = disks(data);
    if d.len() != 1 {
        return Err(AnalysisError::new(
            &data.dir,
            &format!("{} cylinders: a reference needs exactly one", d.len()),
        ));
    }
    let g = &data.scenario.gel;
    let profile = analyse_profile(&surface_points(data), &d[0], g.width, g.walls == Walls::Periodic)
        .map_err(|m| AnalysisError::new(&data.dir.join("surface.csv"), &m))?;
    Ok(LoneReference { source: source.into(), profile, centre_y: d[0].y })
}

/// Reads and analyses a run folder. A single-cylinder run is its own lone reference; a
/// many-cylinder run needs `lone`, the profile of its cylinder alone on the same gel
/// (`crate::analysis::lone::reference_for` makes one), and is refused without it.
pub fn analyze(dir: &Path, lone: Option<&LoneReference>) -> Result<Analysis, AnalysisError> {
    let data = RunData::read(dir)?;
    let s = &data.scenario;
    let disks = disks(&data);
    let n = disks.len();
    let lone = lone_for(&data, n, lone)?;
    let settling = settling_of(&data, &disks);
    // What reading dropped (a torn row, an incomplete last interval) comes first.
    let mut notes = data.warnings.clone();
    let (coalescence, depth_vs_gap) =
        if n == 2 { pair_measures(&data, &disks, &lone, &mut notes) } else { (None, None) };
    let radii: Vec<f64> = disks.iter().map(|d| d.radius).collect();
    let clusters = (n >= 2).then(|| cluster_history(&data.cylinders, &radii));
    let summary = data.summary.as_ref();
    Ok(Analysis {
        run: s.name.clone(),
        cylinders: n,
        final_time: data.last_cylinders().t,
        outcome: summary.and_then(|s| s.report.as_ref()).map(|r| r.outcome.to_string()),
        outcome_time: summary.and_then(|s| s.report.as_ref()).and_then(|r| r.outcome_time),
        static_friction_use: summary.and_then(|s| s.report.as_ref()).and_then(|r| r.static_friction_use),
        reference: lone,
        settling,
        coalescence,
        depth_vs_gap,
        clusters,
        notes,
    })
}

/// The lone reference of a run with `n` cylinders: its own profile for one cylinder, else
/// `lone`, which a many-cylinder run cannot do without.
fn lone_for(data: &RunData, n: usize, lone: Option<&LoneReference>) -> Result<LoneReference, AnalysisError> {
    match (n, lone) {
        (1, _) => own_profile(data, "this run"),
        (_, Some(lone)) => Ok(lone.clone()),
        (_, None) => Err(AnalysisError::new(
            &data.dir,
            &format!("{n} cylinders: the analysis needs the lone-cylinder reference of this gel"),
        )),
    }
}

/// Each cylinder's settling depth and centre height at the last output time.
fn settling_of(data: &RunData, disks: &[Disk]) -> Vec<CylinderDepth> {
    let top_y =
        data.summary.as_ref().map(|s| s.lattice.top_y).unwrap_or_else(|| {
            data.final_surface.iter().map(|r| r.y - r.xi).fold(f64::NEG_INFINITY, f64::max)
        });
    let surface = surface_points(data);
    disks
        .iter()
        .enumerate()
        .map(|(id, d)| CylinderDepth {
            id,
            x: d.x,
            y: d.y,
            settling_depth: settling_depth(&surface, d.x),
            centre_height: d.y - top_y,
        })
        .collect()
}

/// Two cylinders: the coalescence law and the depth against gap, each `None` with a note
/// when it cannot be computed.
fn pair_measures(
    data: &RunData,
    disks: &[Disk],
    lone: &LoneReference,
    notes: &mut Vec<String>,
) -> (Option<CoalescenceLaw>, Option<DepthVsGap>) {
    let s = &data.scenario;
    let fit = &lone.profile.fit;
    let radius = [disks[0].radius, disks[1].radius];
    let variants: Vec<(f64, f64)> = lone
        .profile
        .window_sensitivity
        .variants
        .iter()
        .map(|v| (v.fit.decay_length, v.fit.amplitude))
        .collect();
    let law = coalescence_law(&LawInput {
        frames: &data.cylinders,
        radius,
        weight: 0.5 * (disks[0].weight + disks[1].weight),
        zeta: s.friction.number("zeta").unwrap_or(f64::NAN),
        decay_length: fit.decay_length,
        amplitude: fit.amplitude,
        window_variants: &variants,
        cluster_gap: s.cluster_gap(),
        period: data.period(),
    });
    let depth = depth_vs_gap(&DepthInput {
        frames: &data.cylinders,
        radius,
        lone_depth: lone.profile.settling_depth,
        lone_centre_y: lone.centre_y,
        decay_length: fit.decay_length,
        amplitude: fit.amplitude,
        period: data.period(),
    });
    if let Some(model) = Some(s.friction.model().name()).filter(|&m| m != "viscous") {
        notes.push(format!(
            "the predicted Fig. 2D slope assumes viscous friction (drift F / zeta); this run uses {model}"
        ));
    }
    (keep(law, "coalescence law", notes), keep(depth, "depth against gap", notes))
}

fn keep<T>(r: Result<T, String>, what: &str, notes: &mut Vec<String>) -> Option<T> {
    r.map_err(|m| notes.push(format!("{what}: {m}"))).ok()
}
