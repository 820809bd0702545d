//! `checkpoint.bin`: the run's whole state between two steps (`io::checkpoint`), written
//! every `checkpoint_interval` of simulated time (off by default), every
//! `checkpoint_wall_seconds` of wall-clock time (300 by default, so a long run never loses
//! more than a few minutes), and when a signal stops the run. `RunFolder` removes it once a
//! finished run's summary.json is written (a finished run has nothing to resume; a run killed
//! before that is resumed from it), and keeps it when the run fails or is interrupted.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::{WriterContext, WriterParams};
use crate::error::RunError;
use crate::io::checkpoint::{write_checkpoint, PrefixDigests, StopFlag};
use crate::dynamics::{Dim3, Dimension};
use crate::pipeline::{Observation, Observer, SlabObservation, State};
use crate::plugin::PluginParams;

/// The checkpoint settings (keys of `[output]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Checkpoints {
    /// Simulated time between checkpoints; none by default (the wall-clock interval still
    /// applies).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_interval: Option<f64>,
    /// Wall-clock seconds between checkpoints; 0 turns them off (a signal still writes one).
    pub checkpoint_wall_seconds: f64,
}

/// Most wall-clock seconds between checkpoints (a year: a longer interval is no interval).
pub const MAX_WALL_SECONDS: f64 = 3.2e7;

impl Default for Checkpoints {
    fn default() -> Self {
        Self { checkpoint_interval: None, checkpoint_wall_seconds: 300.0 }
    }
}

impl PluginParams for Checkpoints {}

impl WriterParams for Checkpoints {
    const FILE: &'static str = "checkpoint.bin";

    fn enabled(&self) -> bool {
        true
    }

    fn check(&self, dt: f64, out: &mut Vec<(&'static str, String)>) {
        if let Some(v) = self.checkpoint_interval {
            if !(v.is_finite() && v >= dt) {
                out.push(("checkpoint_interval", format!("must be >= {dt} (at least one step), got {v}")));
            }
        }
        let w = self.checkpoint_wall_seconds;
        if !(w.is_finite() && (0.0..=MAX_WALL_SECONDS).contains(&w)) {
            out.push((
                "checkpoint_wall_seconds",
                format!(
                    "must be a number of seconds from 0 (off) to {MAX_WALL_SECONDS:e} (a year), got {}",
                    crate::util::number(w)
                ),
            ));
        }
    }

    const FILE_3D: Option<&'static str> = Some(Self::FILE);

    fn create_3d(&self, ctx: &WriterContext) -> Result<Box<dyn Observer<Dim3>>, RunError> {
        Ok(Box::new(self.checkpointer(ctx)?))
    }

    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError> {
        Ok(Box::new(self.checkpointer(ctx)?))
    }
}

impl Checkpoints {
    fn checkpointer(&self, ctx: &WriterContext) -> Result<Checkpointer, RunError> {
        let scenario_path = ctx.dir.join("scenario.toml");
        let scenario_toml = crate::io::read::read_text(&scenario_path, crate::io::read::TOML_CAP)
            .map_err(|e| RunError::Write { file: scenario_path, message: e.to_string() })?;
        Ok(Checkpointer {
            dir: ctx.dir.to_path_buf(),
            interval: self.checkpoint_interval,
            // Checked to a year (`check`); `try_` so that an unchecked value cannot panic.
            wall: (self.checkpoint_wall_seconds > 0.0)
                .then(|| Duration::try_from_secs_f64(self.checkpoint_wall_seconds).ok())
                .flatten(),
            last: Instant::now(),
            stop: ctx.stop.clone(),
            outputs: ctx.outputs.to_vec(),
            scenario_toml,
            digests: PrefixDigests::default(),
        })
    }
}

/// The writer of `checkpoint.bin`: an observer that acts between steps (`after_step`).
pub struct Checkpointer {
    dir: PathBuf,
    interval: Option<f64>,
    wall: Option<Duration>,
    last: Instant,
    stop: Option<StopFlag>,
    outputs: Vec<&'static str>,
    scenario_toml: String,
    digests: PrefixDigests,
}

impl Observer for Checkpointer {
    fn observe(&mut self, _obs: &Observation) -> Result<(), RunError> {
        Ok(())
    }

    fn after_step(&mut self, state: &State) -> Result<(), RunError> {
        self.save_if_due(state)
    }
}

impl Observer<Dim3> for Checkpointer {
    fn observe(&mut self, _obs: &SlabObservation) -> Result<(), RunError> {
        Ok(())
    }

    fn after_step(&mut self, state: &State<Dim3>) -> Result<(), RunError> {
        self.save_if_due(state)
    }
}

impl Checkpointer {
    /// Writes the checkpoint when one is due (an interval, the wall clock, a signal); a signal
    /// then stops the run.
    fn save_if_due<D: Dimension>(&mut self, state: &State<D>) -> Result<(), RunError> {
        let signal = self.stop.as_ref().and_then(StopFlag::requested);
        let every = |interval: f64| ((interval / state.clock().dt).round() as u64).max(1);
        let due = signal.is_some()
            || self.interval.is_some_and(|i| state.step() % every(i) == 0)
            || self.wall.is_some_and(|w| self.last.elapsed() >= w);
        if due {
            write_checkpoint(&self.dir, state, &self.scenario_toml, &self.outputs, &mut self.digests, None)?;
            self.last = Instant::now();
            if signal.is_some() {
                crate::io::checkpoint::mark_stop_saved();
            }
        }
        match signal {
            Some(signal) => Err(RunError::Interrupted {
                signal,
                step: state.step(),
                time: state.time(),
                checkpoint: self.dir.join(Checkpoints::FILE),
            }),
            None => Ok(()),
        }
    }
}
