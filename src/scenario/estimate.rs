//! What a scenario's trajectory will weigh before it runs: `frames.xyz` grows by one line per
//! particle per frame, so a frame setting that fills a disk is caught, with its estimate, before
//! the first step rather than after the last.

use super::limits::bead_count;
use super::Scenario;

/// Bytes of one particle's line in `frames.xyz` (`B x y 0 radius dy 0`, shortest round-trip
/// floats): 86 measured on the bundled scenarios' gels; `tests/run_folder.rs` checks the
/// estimate against a written file.
pub const XYZ_BYTES_PER_PARTICLE: f64 = 86.0;

/// Above this, `run` warns before it starts (README, "Output reference").
pub const LARGE_TRAJECTORY_BYTES: f64 = 200e6;

/// The trajectory a scenario would write, if it writes one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryEstimate {
    /// Frames, if the run goes its whole duration (`stop_when` may end it sooner).
    pub frames: f64,
    /// Particles per frame: beads and cylinders.
    pub particles: f64,
    /// Bytes of `frames.xyz`.
    pub bytes: f64,
}

impl Scenario {
    /// The size of `frames.xyz` this scenario writes over its whole duration, if it writes it.
    pub fn trajectory_estimate(&self) -> Option<TrajectoryEstimate> {
        let interval = self.frame_interval()?;
        let frames = (self.run.duration / interval).floor() + 1.0;
        let particles = bead_count(self) + self.cylinder_specs().len() as f64;
        Some(TrajectoryEstimate { frames, particles, bytes: frames * particles * XYZ_BYTES_PER_PARTICLE })
    }

    /// A warning when the trajectory would exceed `LARGE_TRAJECTORY_BYTES`, with the estimate
    /// and the setting that thins it.
    pub fn trajectory_warning(&self) -> Option<String> {
        let e = self.trajectory_estimate()?;
        (e.bytes > LARGE_TRAJECTORY_BYTES).then(|| {
            let interval = self.frame_interval().unwrap_or(1.0);
            let thinner = interval * (e.bytes / LARGE_TRAJECTORY_BYTES).ceil();
            format!(
                "warning: frames.xyz will be about {:.0} MB ({:.0} frames of {:.0} particles); \
                 --set output.frame_interval={thinner} keeps it under {:.0} MB",
                e.bytes / 1e6,
                e.frames,
                e.particles,
                LARGE_TRAJECTORY_BYTES / 1e6
            )
        })
    }
}
