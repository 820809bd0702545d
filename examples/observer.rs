//! The library API in one page: load a bundled scenario with overrides, watch every output
//! interval through an observer, then read the final state.
//!
//! `cargo run --release --example observer`

use cheerios::{Observation, Observer, RunError, Scenario};
use std::path::Path;

/// Prints the gap between the two cylinders and the gel's pull on the left one.
struct GapLog;

impl Observer for GapLog {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if obs.is_output {
            println!(
                "t = {:6.1}  gap = {:.4}  pull = {:+.5}",
                obs.time, obs.gaps[0], obs.records[0].gel_force.x
            );
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pair.toml");
    let overrides = ["run.duration=100".to_string(), "output.interval=10".to_string()];
    let scenario = Scenario::load(&path, &overrides)?;
    let mut sim = scenario.simulation()?;
    println!("{} beads; dt = {} (bound {:.4})", sim.gel().len(), sim.dt(), sim.dt_bound());
    let report = sim.run(&scenario.run_plan(), &mut [&mut GapLog], &mut |_| {})?;
    let deepest =
        cheerios::compute::surface_profile(sim.gel()).iter().map(|p| p.xi).fold(f64::INFINITY, f64::min);
    println!("{} after {} steps; deepest dent {deepest:.4}", report.outcome, report.steps);
    Ok(())
}
