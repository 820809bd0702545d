//! What a scenario's trajectory will weigh before it runs: `frames.xyz` grows by one line per
//! particle per frame (`frames.gsd` by 12 bytes per particle per frame), so a frame setting that
//! fills a disk is caught, with its estimate, before the first step rather than after the last.

use super::limits::bead_count;
use super::Scenario;

/// Bytes of one particle's line in `frames.xyz` (`B x y 0 radius dy 0`, shortest round-trip
/// floats): 86 measured on the bundled scenarios' gels; `tests/run_folder.rs` checks the
/// estimate against a written file.
pub const XYZ_BYTES_PER_PARTICLE: f64 = 86.0;

/// Bytes per particle per frame of `frames.gsd` (three float32 coordinates; the step, time
/// and index add 112 bytes a frame, frame 0 another 8 per particle: `writers::GsdWriter`).
pub const GSD_BYTES_PER_PARTICLE: f64 = 12.0;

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
        self.output.xyz.frames.then(|| self.estimate(XYZ_BYTES_PER_PARTICLE, 0.0))?
    }

    /// The size of `frames.gsd` this scenario writes over its whole duration, if it writes
    /// every bead (the surface only is a small fraction: no estimate).
    pub fn gsd_estimate(&self) -> Option<TrajectoryEstimate> {
        let all = self.output.gsd.gsd_particles.unwrap_or_default() == crate::io::writers::GsdParticles::All;
        let mut e = (self.output.gsd.gsd && all).then(|| self.estimate(GSD_BYTES_PER_PARTICLE, 112.0))??;
        // Frame 0's type ids and diameters, the header and the name list.
        e.bytes += 8.0 * e.particles + 512.0;
        Some(e)
    }

    fn estimate(&self, per_particle: f64, per_frame: f64) -> Option<TrajectoryEstimate> {
        let interval = self.frame_interval()?;
        let frames = (self.run.duration / interval).floor() + 1.0;
        let particles = bead_count(self) + self.cylinder_specs().len() as f64;
        Some(TrajectoryEstimate { frames, particles, bytes: frames * (particles * per_particle + per_frame) })
    }

    /// A warning when a trajectory would exceed `LARGE_TRAJECTORY_BYTES`, with the estimate
    /// and the setting that thins it.
    pub fn trajectory_warning(&self) -> Option<String> {
        let files = [
            ("frames.xyz", "frame_interval", self.trajectory_estimate()),
            ("frames.gsd", "gsd_interval", self.gsd_estimate()),
        ];
        let lines: Vec<String> = files
            .into_iter()
            .filter_map(|(file, key, e)| {
                e.filter(|e| e.bytes > LARGE_TRAJECTORY_BYTES).map(|e| (file, key, e))
            })
            .map(|(file, key, e)| {
                let interval = self.frame_interval().unwrap_or(1.0);
                let thinner = interval * (e.bytes / LARGE_TRAJECTORY_BYTES).ceil();
                format!(
                    "warning: {file} will be about {:.0} MB ({:.0} frames of {:.0} particles); \
                     --set output.{key}={thinner} keeps it under {:.0} MB",
                    e.bytes / 1e6,
                    e.frames,
                    e.particles,
                    LARGE_TRAJECTORY_BYTES / 1e6
                )
            })
            .collect();
        (!lines.is_empty()).then(|| lines.join("\n"))
    }
}
