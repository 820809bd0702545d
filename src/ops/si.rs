//! `summary_si.json`: a finished run's headline results in SI units, for a scenario with
//! `[units]` (`scenario::UnitsConfig`): lengths in m, times in s, by the scales of the unit
//! map (`crate::units`), which it echoes, with how far the scenario's own K, rho and H are
//! from the ones the map gives for that system (a scenario not built from the map converts
//! by the same scales, but then simulates another system).

use serde_json::{json, Value};

use crate::io::RunFolder;
use crate::pipeline::RunReport;
use crate::scenario::Scenario;
use crate::units::UnitMap;

/// The file's name in a run folder.
pub const SUMMARY_SI_FILE: &str = "summary_si.json";

/// Relative difference above which the scenario's value is reported as not the map's.
const MISMATCH: f64 = 0.01;

/// The content of `summary_si.json` for `report`, a run of `scenario` whose `[units]` map to
/// `m`.
pub fn summary_si(scenario: &Scenario, m: &UnitMap, report: &RunReport) -> Value {
    let (len, time) = (m.length_scale, m.time_scale);
    let metres = |v: &[f64]| v.iter().map(|x| x * len).collect::<Vec<f64>>();
    let contacts: Vec<Value> = report
        .predicted_contacts
        .iter()
        .map(|c| json!({"pair": c.pair, "gap_m": c.gap * len, "time_s": c.time.map(|t| t * time)}))
        .collect();
    let radii: Vec<f64> = scenario.cylinder_specs().iter().map(|c| c.radius * len).collect();
    json!({
        "scenario": scenario.name,
        "units": scenario.units,
        "map": m,
        "scenario_vs_map": consistency(scenario, m),
        "results": {
            "outcome": report.outcome,
            "simulated_time_s": report.simulated_time * time,
            "outcome_time_s": report.outcome_time.map(|t| t * time),
            "final_x_m": metres(&report.final_x),
            "final_gaps_m": metres(&report.final_gaps),
            "cylinder_radius_m": radii,
            "gel_width_m": scenario.gel.width * len,
            "gel_depth_m": scenario.gel.depth * len,
            "predicted_contacts": contacts,
        },
    })
}

/// The scenario's K, rho and H beside the map's, each with whether they agree within 1 %.
fn consistency(scenario: &Scenario, m: &UnitMap) -> Value {
    let rows = [
        ("stiffness", scenario.gel.stiffness, m.stiffness),
        ("rho", scenario.cylinders.density, m.rho),
        ("depth", scenario.gel.depth, m.depth),
    ];
    let mut out = serde_json::Map::new();
    for (key, own, mapped) in rows {
        let agrees = ((own - mapped) / mapped).abs() <= MISMATCH;
        out.insert(key.into(), json!({"scenario": own, "map": mapped, "agrees": agrees}));
    }
    Value::Object(out)
}

/// Writes `summary_si.json` into `folder` when `scenario` has `[units]` (nothing otherwise).
pub fn write_summary_si(
    folder: &RunFolder,
    scenario: &Scenario,
    report: &RunReport,
) -> Result<(), crate::error::RunError> {
    let Some(Ok(m)) = scenario.unit_map() else {
        return Ok(());
    };
    let text =
        serde_json::to_string_pretty(&summary_si(scenario, &m, report)).expect("JSON values serialise");
    crate::io::atomic::write_text_atomically(&folder.dir.join(SUMMARY_SI_FILE), &(text + "\n"))
}
