//! `analyze_slab_folder`: a 3D run folder measured whole into one serialisable `SlabAnalysis`
//! (`cheerios analyze` writes it to analysis.json; definitions in docs/analysis-3d.md): the
//! lone sphere's radial profile (`radial`), two spheres' depth against gap and coalescence
//! law (`slab_pair`), two rods' angle and torques (`slab_rods`), and the clusters in the
//! plane with their history. A part that cannot be computed is left out with a note.

use std::collections::BTreeSet;
use std::path::Path;

use serde::Serialize;

use super::history::{events_of, first_times, partition_of, ClusterEvent};
use super::radial::{analyze_slab, RadialProfile};
use super::rod_dent::{LoneRod, RodProfile};
use super::slab_data::{read_heights, SlabData};
use super::slab_pair::{sphere_pair, SpherePair};
use super::slab_rods::{rod_alone, rod_pair, RodPair};
use super::AnalysisError;

/// The clusters of a run with two or more bodies, from the run's own `cluster` column
/// (bodies closer than `run.cluster_gap`, transitively: `compute::body_cluster_labels`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SlabClusters {
    /// (t, number of clusters) at every output time.
    pub count: Vec<(f64, usize)>,
    /// Every cluster of two or more that formed (a merge), in time order, with its size.
    pub events: Vec<ClusterEvent>,
    /// (size, first time a cluster of at least that size existed), for sizes 2..=n.
    pub first_time_of_size: Vec<(usize, Option<f64>)>,
    /// The sizes of the final clusters, largest first.
    pub final_sizes: Vec<usize>,
}

/// Everything `analyze_slab_folder` measures (a 3D run's analysis.json).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SlabAnalysis {
    /// The run's scenario name.
    pub run: String,
    /// Number of bodies.
    pub bodies: usize,
    /// Each body's shape (`sphere`, `rod`), in id order.
    pub shapes: Vec<String>,
    /// The last complete output time of bodies.csv.
    pub final_time: f64,
    /// The outcome from summary.json (`complete`, `arrested`, `running`; `not_applicable` for
    /// one body).
    pub outcome: Option<String>,
    /// When the outcome was reached.
    pub outcome_time: Option<f64>,
    /// Arrested runs: the largest fraction of static friction a body uses.
    pub static_friction_use: Option<f64>,
    /// One sphere: its radial profile.
    pub radial: Option<RadialProfile>,
    /// A lone rod's dent across its middle (one rod only).
    pub rod_profile: Option<RodProfile>,
    /// Two spheres: depth against gap and the coalescence law.
    pub pair: Option<SpherePair>,
    /// Two rods: their angle, its rate, the torques by term, the closest gap.
    pub rods: Option<RodPair>,
    /// Two or more bodies: clusters in the plane and their history.
    pub clusters: Option<SlabClusters>,
    /// Parts that could not be computed, and why; what reading dropped comes first.
    pub notes: Vec<String>,
}

/// A 3D run of one body on the gel of a run of two (`--reference`): a lone sphere's profile,
/// which two spheres' law and depths are compared with, or a lone rod, which two rods' turn
/// is set against.
pub enum SlabReference {
    /// A lone sphere's radial profile.
    Sphere(Box<RadialProfile>),
    /// A lone rod's run and dent.
    Rod(Box<LoneRod>),
}

impl SlabReference {
    /// Reads the run folder `dir` of one sphere or one rod.
    pub fn read(dir: &Path) -> Result<SlabReference, AnalysisError> {
        let data = SlabData::read(dir)?;
        match data.bodies().iter().map(|b| b.shape.as_str()).collect::<Vec<_>>().as_slice() {
            ["rod"] => Ok(SlabReference::Rod(Box::new(LoneRod::read(dir)?))),
            _ => Ok(SlabReference::Sphere(Box::new(analyze_slab(dir)?))),
        }
    }

    /// The lone sphere's profile, if this is one.
    pub fn sphere(&self) -> Option<&RadialProfile> {
        match self {
            SlabReference::Sphere(p) => Some(p),
            SlabReference::Rod(_) => None,
        }
    }

    /// The lone rod, if this is one.
    pub fn rod(&self) -> Option<&LoneRod> {
        match self {
            SlabReference::Rod(r) => Some(r),
            SlabReference::Sphere(_) => None,
        }
    }
}

/// Reads and analyses the 3D run folder `dir`; `reference` is the lone body (from
/// `--reference`) that two spheres or two rods are compared with.
pub fn analyze_slab_folder(
    dir: &Path,
    reference: Option<&SlabReference>,
) -> Result<SlabAnalysis, AnalysisError> {
    let lone = reference.and_then(SlabReference::sphere);
    let data = SlabData::read(dir)?;
    let mut notes = data.warnings.clone();
    let shapes: Vec<String> = data.bodies().iter().map(|b| b.shape.clone()).collect();
    let spheres: Vec<usize> = (0..shapes.len()).filter(|&i| shapes[i] == "sphere").collect();
    let rod_ids: Vec<usize> = (0..shapes.len()).filter(|&i| shapes[i] == "rod").collect();
    let radial = match shapes.len() {
        1 if spheres.len() == 1 => {
            keep(analyze_slab(dir).map_err(|e| e.to_string()), "radial profile", &mut notes)
        }
        _ => None,
    };
    let rod_profile = match shapes.len() {
        1 if rod_ids.len() == 1 => {
            let profile = LoneRod::read(dir).map_err(|e| e.to_string()).and_then(|r| r.profile);
            keep(profile, "the dent across the rod", &mut notes)
        }
        _ => None,
    };
    let pair = if shapes.len() == 2 && spheres.len() == 2 {
        if lone.is_none() {
            notes.push(
                "two spheres: no lone-sphere reference (--reference LONE_SPHERE_RUN), so the coalescence law's Lc is not \
                 compared with the lone sphere's and the depths are not scaled by its settling depth"
                    .into(),
            );
        }
        let heights = read_heights(dir, &mut notes);
        keep(heights, "depth against gap", &mut notes).map(|h| sphere_pair(&data, &h, lone, &mut notes))
    } else {
        None
    };
    let rods = match rod_ids.as_slice() {
        &[a, b] => Some(two_rods(&data, [a, b], reference.and_then(SlabReference::rod), &mut notes)),
        _ => None,
    };
    let clusters = (shapes.len() >= 2).then(|| slab_clusters(&data));
    let report = data.summary.report.as_ref();
    Ok(SlabAnalysis {
        run: data.summary.scenario.clone(),
        bodies: shapes.len(),
        final_time: data.frames[data.frames.len() - 1].t,
        outcome: report.map(|r| r.outcome.to_string()),
        outcome_time: report.and_then(|r| r.outcome_time),
        static_friction_use: report.and_then(|r| r.static_friction_use),
        shapes,
        radial,
        rod_profile,
        pair,
        rods,
        clusters,
        notes,
    })
}

/// Two rods' analysis, set against the rod alone when `lone` is given.
fn two_rods(data: &SlabData, ids: [usize; 2], lone: Option<&LoneRod>, notes: &mut Vec<String>) -> RodPair {
    let mut rods = rod_pair(data, ids, notes);
    match lone {
        Some(lone) => rods.alone = rod_alone(data, &rods, lone, notes),
        None => notes.push(
            "two rods: no lone-rod reference (--reference LONE_ROD_RUN), so the turn is not set against the rod \
             alone and the neighbour's push is not predicted"
                .into(),
        ),
    }
    rods
}

/// The cluster history from the `cluster` column of every output time.
fn slab_clusters(data: &SlabData) -> SlabClusters {
    let partitions: Vec<(f64, BTreeSet<Vec<usize>>)> =
        data.frames.iter().map(|f| (f.t, partition_of(f.rows.iter().map(|r| (r.id, r.cluster))))).collect();
    let events = events_of(&partitions);
    let mut final_sizes: Vec<usize> =
        partitions.last().map_or_else(Vec::new, |p| p.1.iter().map(Vec::len).collect());
    final_sizes.sort_unstable_by(|a, b| b.cmp(a));
    SlabClusters {
        count: partitions.iter().map(|(t, p)| (*t, p.len())).collect(),
        first_time_of_size: first_times(&events, data.bodies().len()),
        events,
        final_sizes,
    }
}

fn keep<T, E: std::fmt::Display>(r: Result<T, E>, what: &str, notes: &mut Vec<String>) -> Option<T> {
    r.map_err(|m| notes.push(format!("{what}: {m}"))).ok()
}
