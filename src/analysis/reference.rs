//! The lone-cylinder reference of a many-cylinder run: the same gel and the same cylinder,
//! alone at the middle, settled in-process, and its profile analysed. It supplies Lc, A and
//! the lone settling depth that Figs. 2C and 2D scale by.

use serde::Serialize;

use super::profile::{analyse_profile, Disk, ProfileAnalysis};
use crate::compute::surface_profile;
use crate::scenario::{Scenario, StopWhen, Walls};
use crate::Simulation;

/// Settling time of the lone cylinder: the default gel's dent is settled to < 0.1 % by then
/// (single.toml runs this long).
pub const LONE_SETTLE_TIME: f64 = 100.0;

#[derive(Debug, Clone, Serialize)]
pub struct LoneReference {
    /// Where it came from: "this run", "lone-cylinder simulation" or a run folder.
    pub source: String,
    pub profile: ProfileAnalysis,
    pub centre_y: f64,
}

/// The scenario with only its first cylinder, moved to the middle of the gel, held nowhere.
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
pub fn disk_of(sim: &Simulation, i: usize) -> Disk {
    let c = &sim.cylinders()[i];
    let s = sim.cylinder_state(i);
    Disk { x: s.pos.x, y: s.pos.y, radius: c.radius, sigma: c.sigma, cutoff: c.cutoff, weight: c.weight }
}

/// Profile analysis of cylinder 0 of a simulation of `s` in its current state.
pub fn profile_of(sim: &Simulation, s: &Scenario) -> Result<ProfileAnalysis, String> {
    analyse_profile(
        &surface_profile(sim.gel()),
        &disk_of(sim, 0),
        s.gel.width,
        s.gel.walls == Walls::Periodic,
    )
}

/// Settles the lone cylinder with the run's own damped dynamics and analyses its profile.
pub fn simulate_lone(s: &Scenario) -> Result<LoneReference, String> {
    let lone = lone_scenario(s)?;
    let mut sim = lone.simulation().map_err(|e| e.to_string())?;
    sim.run(&lone.run_plan(), &mut [], &mut |_| {}).map_err(|e| format!("lone-cylinder run failed: {e}"))?;
    let profile = profile_of(&sim, &lone)?;
    Ok(LoneReference {
        source: "lone-cylinder simulation".into(),
        profile,
        centre_y: sim.cylinder_state(0).pos.y,
    })
}
