//! The lone-cylinder reference of a many-cylinder run, made: the same gel and its first
//! cylinder alone at the middle, settled by the run's own damped dynamics, and its profile
//! analysed; or read from a single-cylinder run folder. The analysis reads run folders only
//! and takes this reference from its caller (`cheerios analyze`, `reproduce`, the run folder's
//! predicted contacts).

use std::path::Path;

use crate::analysis::profile::{analyse_profile, Disk, ProfileAnalysis};
use crate::analysis::reference::{LoneReference, LONE_SETTLE_TIME};
use crate::analysis::run_data::RunData;
use crate::analysis::{analyze, own_profile, Analysis, AnalysisError};
use crate::compute::prediction::LoneLaw;
use crate::compute::surface_profile;
use crate::scenario::{Scenario, StopWhen};
use crate::Simulation;

/// The scenario with only its first cylinder, moved to the middle of the gel, held nowhere,
/// run for the lone reference's settling time.
pub fn lone_scenario(s: &Scenario) -> Result<Scenario, String> {
    let mut lone = s.resolved();
    let mut first = lone.cylinders.list.first().cloned().ok_or("the scenario has no cylinder")?;
    first.x = 0.5 * lone.gel.width;
    lone.name = format!("{}-lone", s.name);
    lone.cylinders.list = vec![first];
    lone.cylinders.release_time = 0.0;
    lone.run.stop_when = StopWhen::Never;
    lone.run.duration = LONE_SETTLE_TIME;
    Ok(lone)
}

/// The analysis disk of cylinder i of a simulation, where it is now.
pub(crate) fn disk_of(sim: &Simulation, i: usize) -> Disk {
    let c = &sim.cylinders()[i];
    let s = sim.state().bodies().state(i);
    Disk { x: s.pos.x, y: s.pos.y, radius: c.radius, sigma: c.sigma, cutoff: c.cutoff, weight: c.weight }
}

/// Profile analysis of cylinder 0 of a simulation of `s` in its current state.
pub(crate) fn profile_of(sim: &Simulation, s: &Scenario) -> Result<ProfileAnalysis, String> {
    analyse_profile(&surface_profile(sim.gel()), &disk_of(sim, 0), s.gel.width, s.periodic())
}

/// Settles the lone cylinder of `s` with the run's own damped dynamics and analyses its profile.
pub fn simulate(s: &Scenario) -> Result<LoneReference, String> {
    let lone = lone_scenario(s)?;
    let mut sim = lone.simulation().map_err(|e| e.to_string())?;
    sim.run(&lone.run_plan(), &mut [], &mut |_| {}).map_err(|e| format!("lone-cylinder run failed: {e}"))?;
    let profile = profile_of(&sim, &lone)?;
    Ok(LoneReference {
        source: "lone-cylinder simulation".into(),
        profile,
        centre_y: sim.state().bodies().state(0).pos.y,
    })
}

/// The reference `analyze` needs for the run folder `dir`: None for a single-cylinder run (it
/// is its own), else the single-cylinder run folder `reference` if given, else a simulation.
pub fn reference_for(dir: &Path, reference: Option<&Path>) -> Result<Option<LoneReference>, AnalysisError> {
    let data = RunData::read(dir)?;
    if data.scenario.cylinder_specs().len() <= 1 {
        return Ok(None);
    }
    let lone = match reference {
        Some(other) => own_profile(&RunData::read(other)?, &other.display().to_string())?,
        None => simulate(&data.scenario).map_err(|m| AnalysisError::new(&dir.join("scenario.toml"), &m))?,
    };
    Ok(Some(lone))
}

/// `cheerios analyze DIR [--reference R]`: the reference, then the analysis.
pub fn analyze_run(dir: &Path, reference: Option<&Path>) -> Result<Analysis, AnalysisError> {
    let lone = reference_for(dir, reference)?;
    analyze(dir, lone.as_ref())
}

/// The two-body law of a scenario's lone cylinder (its dent's amplitude per unit weight and
/// decay length), for the predicted contacts of a run that has not decided.
pub fn law(scenario: &Scenario) -> Result<LoneLaw, String> {
    let lone = simulate(scenario)?;
    let weight = scenario.cylinder_specs().first().map_or(f64::NAN, |c| c.weight);
    let fit = lone.profile.fit;
    // A weightless cylinder makes no dent: no attraction at all.
    let amplitude_per_weight = if weight > 0.0 { fit.amplitude / weight } else { 0.0 };
    Ok(LoneLaw { amplitude_per_weight, decay_length: fit.decay_length })
}
