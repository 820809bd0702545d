//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod markers;

use cheerios::{Observation, Observer, RunError, Scenario, Simulation};
use std::path::Path;

/// A scenario from TOML text, as `cheerios run` would read it.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, Path::new("test.toml"), Some("test"), &[]).expect("a valid test scenario")
}

/// A bundled scenario with overrides.
pub fn bundled(name: &str, overrides: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(&path, &set).expect("a bundled scenario loads")
}

/// Records each output interval: time, cylinder x and y, gaps, cluster count.
#[derive(Default)]
pub struct Recorder {
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    pub y: Vec<Vec<f64>>,
    pub gaps: Vec<Vec<f64>>,
    pub clusters: Vec<usize>,
}

impl Observer for Recorder {
    fn observe(&mut self, _sim: &Simulation, obs: &Observation) -> Result<(), RunError> {
        if obs.is_output {
            self.t.push(obs.time);
            self.x.push(obs.states.iter().map(|s| s.pos.x).collect());
            self.y.push(obs.states.iter().map(|s| s.pos.y).collect());
            self.gaps.push(obs.gaps.to_vec());
            self.clusters.push(obs.cluster_count);
        }
        Ok(())
    }
}

pub fn run(s: &Scenario) -> (Simulation, Recorder, cheerios::RunReport) {
    let mut sim = Simulation::new(s).expect("the scenario builds");
    let mut rec = Recorder::default();
    let report = sim.run(&mut [&mut rec], &mut |_| {}).expect("the run finishes");
    (sim, rec, report)
}
