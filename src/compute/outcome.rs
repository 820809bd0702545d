//! The outcome of a many-cylinder run (docs/model.md, "Outcome"):
//!
//! - `complete`: one cluster;
//! - `arrested`: several clusters in a state that cannot change: every cylinder held by static
//!   friction (the exact stick state of `coulomb` / `stribeck`), static friction carrying a
//!   load (the gel pulls and friction resists), and the gel and the cylinders at rest;
//! - `running`: anything else. With drag-only friction a run that has not coalesced is always
//!   `running` (nothing ever stops exactly); the run reports when each open pair is predicted
//!   to touch instead (`compute::prediction`);
//! - `not_applicable`: a 3D run of one body, which asks no coalescence question. A 2D run of
//!   one cylinder keeps `complete` (its files are unchanged).

use serde::{Deserialize, Serialize};

/// The outcome of a run (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Neither complete nor arrested (yet).
    Running,
    /// One cluster.
    Complete,
    /// Several clusters, each cylinder held by static friction, everything at rest.
    Arrested,
    /// One body in 3D: no coalescence question (last, so that the checkpoints' encoding of
    /// the others is unchanged).
    NotApplicable,
}

impl Outcome {
    /// How the run's summary prints it (the serde word but for `not_applicable`, which says
    /// why).
    pub fn describe(&self) -> String {
        match self {
            Outcome::NotApplicable => "not applicable (one body: no coalescence question)".into(),
            other => other.to_string(),
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Outcome::Running => "running",
            Outcome::Complete => "complete",
            Outcome::Arrested => "arrested",
            Outcome::NotApplicable => "not_applicable",
        })
    }
}

/// What the outcome is decided from, at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutcomeInput {
    /// Number of clusters.
    pub clusters: usize,
    /// Every cylinder is held by static friction this step.
    pub all_held: bool,
    /// Some cylinder's static friction carries a non-zero tangential load (without one,
    /// nothing is being held back: no attraction to arrest).
    pub friction_loaded: bool,
    /// Largest bead speed (the last leap-frog step).
    pub gel_speed: f64,
    /// Largest cylinder speed.
    pub cylinder_speed: f64,
    /// False while the cylinders' x is still held by the scenario (`release_time`).
    pub released: bool,
    /// A 3D run of one body (`Outcome::NotApplicable`); false in 2D.
    pub lone_body: bool,
}

/// The outcome over a run: decided step by step, with the time it was first reached (a
/// checkpoint holds it whole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeTracker {
    /// The gel and the cylinders are at rest when nothing moves faster than this.
    pub rest_speed: f64,
    /// When the current outcome was first reached (None while running).
    pub decided_at: Option<f64>,
    current: Outcome,
}

impl OutcomeTracker {
    /// A tracker starting at `Running`; beads and cylinders slower than `rest_speed` are at rest.
    pub fn new(rest_speed: f64) -> Self {
        Self { rest_speed, decided_at: None, current: Outcome::Running }
    }

    /// Updates with the state at time t.
    pub fn update(&mut self, t: f64, s: &OutcomeInput) -> Outcome {
        let at_rest = s.gel_speed <= self.rest_speed && s.cylinder_speed <= self.rest_speed;
        let outcome = if s.lone_body {
            Outcome::NotApplicable
        } else if s.clusters <= 1 {
            Outcome::Complete
        } else if s.released && s.all_held && s.friction_loaded && at_rest {
            Outcome::Arrested
        } else {
            Outcome::Running
        };
        if outcome != self.current {
            let decided = matches!(outcome, Outcome::Complete | Outcome::Arrested);
            self.decided_at = decided.then_some(t);
            self.current = outcome;
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(clusters: usize, all_held: bool, loaded: bool, speed: f64) -> OutcomeInput {
        OutcomeInput {
            clusters,
            all_held,
            friction_loaded: loaded,
            gel_speed: speed,
            cylinder_speed: speed,
            released: true,
            lone_body: false,
        }
    }

    /// Each clause of the arrest is necessary: held, loaded, at rest; one cluster is complete
    /// whatever else holds, and the decision time is when the outcome was first reached.
    #[test]
    fn arrest_needs_every_clause() {
        let mut t = OutcomeTracker::new(1e-9);
        assert_eq!(t.update(0.0, &input(2, true, true, 1e-6)), Outcome::Running, "gel moving");
        assert_eq!(t.update(1.0, &input(2, false, true, 0.0)), Outcome::Running, "not held");
        assert_eq!(t.update(2.0, &input(2, true, false, 0.0)), Outcome::Running, "nothing pulls");
        assert_eq!(t.decided_at, None);
        assert_eq!(t.update(3.0, &input(2, true, true, 0.0)), Outcome::Arrested);
        assert_eq!(t.update(4.0, &input(2, true, true, 0.0)), Outcome::Arrested);
        assert_eq!(t.decided_at, Some(3.0));
        let held = OutcomeInput { released: false, ..input(2, true, true, 0.0) };
        assert_eq!(
            OutcomeTracker::new(1e-9).update(0.0, &held),
            Outcome::Running,
            "still held by the scenario"
        );
        assert_eq!(t.update(5.0, &input(1, false, false, 1.0)), Outcome::Complete);
        assert_eq!(t.decided_at, Some(5.0));
    }

    /// One body in 3D is not applicable from the first step, never decided, whatever its
    /// clusters (one) say; its encoding is a fourth variant, the others' unchanged.
    #[test]
    fn one_body_in_3d_is_not_applicable() {
        let mut t = OutcomeTracker::new(1e-9);
        let lone = OutcomeInput { lone_body: true, ..input(1, false, false, 1.0) };
        assert_eq!(t.update(0.0, &lone), Outcome::NotApplicable);
        assert_eq!(t.update(1.0, &lone), Outcome::NotApplicable);
        assert_eq!(t.decided_at, None);
        assert_eq!(serde_json::to_string(&Outcome::NotApplicable).unwrap(), "\"not_applicable\"");
        let codes: Vec<Vec<u8>> =
            [Outcome::Running, Outcome::Complete, Outcome::Arrested, Outcome::NotApplicable]
                .iter()
                .map(|o| postcard::to_allocvec(o).unwrap())
                .collect();
        assert_eq!(codes, [[0], [1], [2], [3]]);
    }
}
