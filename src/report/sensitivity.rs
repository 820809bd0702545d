//! The sensitivity study: the parameters the paper leaves unstated (lattice, spacing and
//! pre-stress, wall conditions, cutoff, domain size) and the stated stiffness, one at a time
//! around the defaults, and what each does to Lc, the settling depth and the two-cylinder
//! coalescence time; `findings` reads the conclusions off the rows.

use serde::Serialize;

use super::paper::LC_FIG2B;
use super::study::{run_study, ReproduceOptions, Study, PAIR, SINGLE};
use crate::analysis::coalescence::frame_gap;
use crate::analysis::disks;
use crate::analysis::run_data::RunData;
use crate::scenario::{LatticeKind, Walls};

/// One variant: a label and the `--set` overrides that make it.
pub struct Variant {
    /// The parameter varied (the table's first column).
    pub parameter: &'static str,
    /// Its value in this variant.
    pub value: &'static str,
    /// The `--set` overrides that make it.
    pub sets: &'static [&'static str],
}

/// The first variant is the defaults; its value label is written from its scenario.
pub const VARIANTS: &[Variant] = &[
    Variant { parameter: "defaults", value: "", sets: &[] },
    Variant { parameter: "lattice", value: "square + diagonals", sets: &["gel.lattice=square"] },
    Variant {
        parameter: "spacing / pre-stress",
        value: "a = L, pre-stressed",
        sets: &["gel.prestressed=true"],
    },
    Variant { parameter: "spacing", value: "L = 0.8 (finer beads)", sets: &["gel.bond_length=0.8"] },
    Variant { parameter: "walls", value: "roller", sets: &["gel.walls=roller"] },
    Variant { parameter: "walls", value: "periodic", sets: &["gel.walls=periodic"] },
    Variant { parameter: "cutoff", value: "1.5 sigma", sets: &["cylinders.cutoff_factor=1.5"] },
    Variant { parameter: "cutoff", value: "3 sigma", sets: &["cylinders.cutoff_factor=3"] },
    Variant { parameter: "depth H", value: "20", sets: &["gel.depth=20"] },
    Variant { parameter: "depth H", value: "60", sets: &["gel.depth=60"] },
    Variant { parameter: "width W", value: "150", sets: &["gel.width=150"] },
    Variant { parameter: "stiffness K (stated)", value: "500", sets: &["gel.stiffness=500"] },
];

/// Run time of the sensitivity pairs: softer dents (square lattice, deep gels) take longer
/// than pair.toml allows.
pub const PAIR_DURATION: f64 = 10_000.0;

/// One row of the sensitivity table: a variant's single- and two-cylinder runs measured.
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityRow {
    /// The parameter varied.
    pub parameter: String,
    /// Its value (for the defaults row, the defaults described).
    pub value: String,
    /// Gel depth H of the variant (from its scenario).
    pub depth: f64,
    /// Gel width W.
    pub width: f64,
    /// Stiffness K.
    pub stiffness: f64,
    /// Lc of the single-cylinder profile.
    pub lc: f64,
    /// Its standard error.
    pub lc_se: f64,
    /// Lc over the alternative fit windows (docs/analysis.md).
    pub lc_window_range: [f64; 2],
    /// A of the single-cylinder profile.
    pub amplitude: f64,
    /// R^2 of that fit.
    pub r_squared: f64,
    /// Settling depth of the single cylinder.
    pub settling_depth: f64,
    /// Gel-only relaxation steps before loading (> 0: the lattice as built is pre-stressed).
    pub relaxation_steps: u64,
    /// Simulated time of the single-cylinder run.
    pub single_duration: f64,
    /// Time for two cylinders at the study's gap to touch (None if they did not).
    pub coalescence_time: Option<f64>,
    /// The pair's initial edge-to-edge gap (`study_gap`).
    pub gap: f64,
    /// Gap at the end of the pair run (the pair may also drift apart).
    pub final_gap: f64,
    /// Last output time of the pair run.
    pub final_time: f64,
    /// The pair run's duration (`PAIR_DURATION`).
    pub pair_duration: f64,
}

/// Edge-to-edge gap of a two-cylinder run at its last output time.
fn final_gap(dir: &std::path::Path) -> Result<f64, String> {
    let data = RunData::read(dir).map_err(|e| e.to_string())?;
    Ok(frame_gap(data.last_cylinders(), [0, 1].map(|i| disks(&data)[i].radius), data.period()))
}

/// The pair gap of the coalescence-time column: pair.toml's 10, or 4 with --quick.
pub fn study_gap(quick: bool) -> f64 {
    if quick {
        4.0
    } else {
        10.0
    }
}

/// "triangular, a = r0, pinned, cutoff 2 sigma, 100 x 40": the defaults row's label.
fn describe(s: &Study) -> String {
    let g = &s.scenario.gel;
    let lattice = match g.lattice {
        LatticeKind::Triangular => "triangular",
        LatticeKind::Square => "square + diagonals",
    };
    let walls = match g.walls {
        Walls::Pinned => "pinned",
        Walls::Roller => "roller",
        Walls::Free => "free",
        Walls::Periodic => "periodic",
    };
    let spacing = if g.prestressed { "a = L".to_string() } else { format!("a = r0 = {:.5}", s.spacing) };
    format!(
        "{lattice}, {spacing}, {walls} walls, cutoff {} sigma, W x H = {} x {}, K = {}",
        s.scenario.cylinders.cutoff_factor, g.width, g.depth, g.stiffness
    )
}

/// Runs every variant (a single-cylinder run and a pair at `study_gap`) and measures it.
pub fn sensitivity(
    opts: &ReproduceOptions,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<SensitivityRow>, String> {
    let gap = study_gap(opts.quick);
    let mut rows = Vec::new();
    for (k, v) in VARIANTS.iter().enumerate() {
        log(&format!("  sensitivity {}/{}: {} {}", k + 1, VARIANTS.len(), v.parameter, v.value));
        let sets: Vec<String> = v.sets.iter().map(|s| s.to_string()).collect();
        let single = run_study(opts, &format!("sens-{k:02}-single"), SINGLE, &sets, false)?;
        let mut pair_sets = sets.clone();
        pair_sets.push(format!("cylinders.gap={gap}"));
        pair_sets.push(format!("run.duration={PAIR_DURATION}"));
        let pair = run_study(opts, &format!("sens-{k:02}-pair"), PAIR, &pair_sets, false)?;
        let p = &single.analysis.reference.profile;
        let g = &single.scenario.gel;
        rows.push(SensitivityRow {
            parameter: v.parameter.into(),
            value: if k == 0 { describe(&single) } else { v.value.into() },
            depth: g.depth,
            width: g.width,
            stiffness: g.stiffness,
            lc: p.fit.decay_length,
            lc_se: p.fit.decay_length_se,
            lc_window_range: p.window_sensitivity.decay_length_range,
            amplitude: p.fit.amplitude,
            r_squared: p.fit.r_squared,
            settling_depth: p.settling_depth,
            relaxation_steps: single.relaxation_steps,
            single_duration: single.scenario.run.duration,
            coalescence_time: pair.analysis.coalescence.as_ref().and_then(|c| c.contact_time),
            gap,
            final_gap: final_gap(&pair.dir)?,
            final_time: pair.analysis.final_time,
            pair_duration: pair.scenario.run.duration,
        });
    }
    Ok(rows)
}

/// One variant's change of Lc from the defaults.
#[derive(Debug, Clone, Serialize)]
pub struct LcChange {
    /// The parameter varied.
    pub parameter: String,
    /// Its value.
    pub value: String,
    /// The variant's Lc.
    pub lc: f64,
    /// 100 (Lc / Lc_defaults - 1).
    pub percent: f64,
    /// |change| above the defaults' Lc uncertainty (`lc_uncertainty_percent`).
    pub resolved: bool,
}

/// What the stiffness row says: how K moves the dent's depth and its range.
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessEffect {
    /// K of the defaults.
    pub stiffness_defaults: f64,
    /// K of the stiffness row.
    pub stiffness: f64,
    /// settling depth / the defaults' settling depth.
    pub depth_ratio: f64,
    /// 100 (Lc / Lc_defaults - 1).
    pub lc_percent: f64,
    /// The change of Lc is within the defaults' Lc uncertainty.
    pub lc_unresolved: bool,
}

/// The conclusions REPORT.md draws from the sensitivity rows (the first row is the defaults).
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityFindings {
    /// The defaults' Lc uncertainty in % of Lc: the larger of 3 standard errors and the
    /// largest distance of another window's Lc from it.
    pub lc_uncertainty_percent: f64,
    /// Every variant's change of Lc, largest |change| first.
    pub lc_changes: Vec<LcChange>,
    /// The largest change of Lc by a parameter other than the largest one's.
    pub next_parameter: Option<LcChange>,
    /// (H, Lc, Lc / H) of the defaults and every row that changes H, by H.
    pub lc_by_depth: Vec<[f64; 3]>,
    /// The depth H at which this model's Lc would be the paper's Fig. 2B value: linear in the
    /// (H, Lc) rows, between the two that bracket it, else from the nearest two.
    pub depth_for_paper_lc: Option<f64>,
    /// No two rows bracket the paper's Lc: `depth_for_paper_lc` is extrapolated.
    pub depth_for_paper_lc_extrapolated: bool,
    /// What the row that changes K says, if there is one.
    pub stiffness: Option<StiffnessEffect>,
}

/// Reads the findings off the rows (the first row is the defaults).
pub fn findings(rows: &[SensitivityRow]) -> SensitivityFindings {
    let Some(base) = rows.first() else {
        return SensitivityFindings {
            lc_uncertainty_percent: f64::NAN,
            lc_changes: Vec::new(),
            next_parameter: None,
            lc_by_depth: Vec::new(),
            depth_for_paper_lc: None,
            depth_for_paper_lc_extrapolated: false,
            stiffness: None,
        };
    };
    let deviation = (base.lc_window_range[1] - base.lc).max(base.lc - base.lc_window_range[0]);
    let uncertainty = 100.0 * (3.0 * base.lc_se).max(deviation) / base.lc;
    let percent = |r: &SensitivityRow| 100.0 * (r.lc / base.lc - 1.0);
    let mut changes: Vec<LcChange> = rows[1..]
        .iter()
        .map(|r| LcChange {
            parameter: r.parameter.clone(),
            value: r.value.clone(),
            lc: r.lc,
            percent: percent(r),
            resolved: percent(r).abs() > uncertainty,
        })
        .collect();
    changes.sort_by(|a, b| b.percent.abs().total_cmp(&a.percent.abs()));
    let next_parameter =
        changes.first().and_then(|top| changes.iter().find(|c| c.parameter != top.parameter)).cloned();
    let mut by_depth: Vec<[f64; 3]> = std::iter::once(base)
        .chain(rows[1..].iter().filter(|r| r.depth != base.depth))
        .map(|r| [r.depth, r.lc, r.lc / r.depth])
        .collect();
    by_depth.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let (depth_for_paper_lc, extrapolated) = depth_for_lc(&by_depth, LC_FIG2B);
    let stiffness = rows[1..].iter().find(|r| r.stiffness != base.stiffness).map(|r| StiffnessEffect {
        stiffness_defaults: base.stiffness,
        stiffness: r.stiffness,
        depth_ratio: r.settling_depth / base.settling_depth,
        lc_percent: percent(r),
        lc_unresolved: percent(r).abs() <= uncertainty,
    });
    SensitivityFindings {
        lc_uncertainty_percent: uncertainty,
        lc_changes: changes,
        next_parameter,
        lc_by_depth: by_depth,
        depth_for_paper_lc,
        depth_for_paper_lc_extrapolated: extrapolated,
        stiffness,
    }
}

/// H at which Lc(H), linear between consecutive (H, Lc) points sorted by H, equals `lc`; from
/// the nearest two points (flagged) when no pair brackets it.
fn depth_for_lc(points: &[[f64; 3]], lc: f64) -> (Option<f64>, bool) {
    if points.len() < 2 {
        return (None, false);
    }
    let line = |a: &[f64; 3], b: &[f64; 3]| a[0] + (lc - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
    if let Some(w) = points.windows(2).find(|w| (w[0][1] - lc) * (w[1][1] - lc) <= 0.0 && w[0][1] != w[1][1])
    {
        return (Some(line(&w[0], &w[1])), false);
    }
    let mut near: Vec<&[f64; 3]> = points.iter().collect();
    near.sort_by(|a, b| (a[1] - lc).abs().total_cmp(&(b[1] - lc).abs()));
    let (a, b) = (near[0], near[1]);
    ((a[1] != b[1]).then(|| line(a, b)), true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_for_lc_interpolates_between_the_bracketing_rows_and_flags_extrapolation() {
        let pts = [[20.0, 5.0, 0.25], [40.0, 10.0, 0.25], [60.0, 13.0, 0.22]];
        assert_eq!(depth_for_lc(&pts, 7.5), (Some(30.0), false));
        assert_eq!(depth_for_lc(&pts, 11.5), (Some(50.0), false));
        let (h, extrapolated) = depth_for_lc(&pts, 4.0);
        assert!(extrapolated && (h.unwrap() - 16.0).abs() < 1e-12);
    }
}
