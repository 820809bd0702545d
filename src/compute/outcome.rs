//! The outcome of a many-cylinder run: `complete` (one cluster), `arrested` (several clusters,
//! every cylinder slower than the arrest speed for the arrest time), or `running`.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Running,
    Complete,
    Arrested,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Outcome::Running => "running",
            Outcome::Complete => "complete",
            Outcome::Arrested => "arrested",
        })
    }
}

#[derive(Debug, Clone)]
pub struct OutcomeTracker {
    pub arrest_speed: f64,
    pub arrest_time: f64,
    slow_since: Option<f64>,
    /// When the current outcome was first reached.
    pub decided_at: Option<f64>,
}

impl OutcomeTracker {
    pub fn new(arrest_speed: f64, arrest_time: f64) -> Self {
        Self { arrest_speed, arrest_time, slow_since: None, decided_at: None }
    }

    /// Updates with the state at time t; `active` is false while cylinders are held.
    pub fn update(&mut self, t: f64, clusters: usize, max_speed: f64, active: bool) -> Outcome {
        if active && max_speed < self.arrest_speed {
            self.slow_since.get_or_insert(t);
        } else {
            self.slow_since = None;
        }
        let outcome = if clusters <= 1 {
            Outcome::Complete
        } else if self.slow_since.is_some_and(|t0| t - t0 >= self.arrest_time) {
            Outcome::Arrested
        } else {
            Outcome::Running
        };
        match outcome {
            Outcome::Running => self.decided_at = None,
            Outcome::Complete if self.decided_at.is_none() => self.decided_at = Some(t),
            Outcome::Arrested if self.decided_at.is_none() => self.decided_at = self.slow_since,
            _ => {}
        }
        outcome
    }
}
