//! The sensitivity study: the parameters the paper leaves unstated (lattice, spacing and
//! pre-stress, wall conditions, cutoff, domain size), one at a time around the defaults, and
//! what each does to Lc, the settling depth and the two-cylinder coalescence time.

use serde::Serialize;

use super::{run_study, ReproduceOptions};
use crate::analysis::disks;
use crate::analysis::run_data::RunData;

/// One variant: a label and the `--set` overrides that make it.
pub struct Variant {
    pub parameter: &'static str,
    pub value: &'static str,
    pub sets: &'static [&'static str],
}

pub const VARIANTS: &[Variant] = &[
    Variant {
        parameter: "defaults",
        value: "triangular, a = r0, pinned, cutoff 2 sigma, 100 x 40",
        sets: &[],
    },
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

#[derive(Debug, Clone, Serialize)]
pub struct SensitivityRow {
    pub parameter: String,
    pub value: String,
    pub lc: f64,
    pub r_squared: f64,
    pub settling_depth: f64,
    /// Time for two cylinders at the study's gap to touch (None if they did not).
    pub coalescence_time: Option<f64>,
    pub gap: f64,
    /// Gap and time at the end of the pair run (the pair may also drift apart).
    pub final_gap: f64,
    pub final_time: f64,
}

/// Edge-to-edge gap of a two-cylinder run at its last output time.
fn final_gap(dir: &std::path::Path) -> Result<f64, String> {
    let data = RunData::read(dir).map_err(|e| e.to_string())?;
    let d = disks(&data);
    Ok(((d[1].x - d[0].x).powi(2) + (d[1].y - d[0].y).powi(2)).sqrt() - d[0].radius - d[1].radius)
}

/// The pair gap of the coalescence-time column: pair.toml's 10, or 4 with --quick.
pub fn pair_gap(quick: bool) -> f64 {
    if quick {
        4.0
    } else {
        10.0
    }
}

pub fn sensitivity(
    opts: &ReproduceOptions,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<SensitivityRow>, String> {
    let gap = pair_gap(opts.quick);
    let mut rows = Vec::new();
    for (k, v) in VARIANTS.iter().enumerate() {
        log(&format!("  sensitivity {}/{}: {} = {}", k + 1, VARIANTS.len(), v.parameter, v.value));
        let sets: Vec<String> = v.sets.iter().map(|s| s.to_string()).collect();
        let single = run_study(opts, &format!("sens-{k:02}-single"), "single.toml", &sets, false)?;
        let mut pair_sets = sets.clone();
        pair_sets.push(format!("cylinders.gap={gap}"));
        // Softer dents (square lattice, deep gels) take longer than pair.toml allows.
        pair_sets.push("run.duration=10000".into());
        let pair = run_study(opts, &format!("sens-{k:02}-pair"), "pair.toml", &pair_sets, false)?;
        let p = &single.analysis.reference.profile;
        rows.push(SensitivityRow {
            parameter: v.parameter.into(),
            value: v.value.into(),
            lc: p.fit.decay_length,
            r_squared: p.fit.r_squared,
            settling_depth: p.settling_depth,
            coalescence_time: pair.analysis.coalescence.as_ref().and_then(|c| c.contact_time),
            gap,
            final_gap: final_gap(&pair.dir)?,
            final_time: pair.analysis.final_time,
        });
    }
    Ok(rows)
}
