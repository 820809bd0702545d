//! The paper's simulated results as studies: Fig. 2B (single.toml), Figs. 2C and 2D and
//! Movie 4 (pair.toml), Fig. 3 and Movie 6 (five.toml), Movies 5 and 6
//! (arrested.toml, complete.toml), the FIRE check on single.toml, and the
//! sensitivity study, then the 3D runs (`three_d`); `reproduce` runs them all in that order.

use serde::Serialize;
use std::time::Instant;

use super::sensitivity::{sensitivity, SensitivityRow};
use super::study::{run_study, ReproduceOptions, Study, ARRESTED, COMPLETE, FIVE, PAIR, SINGLE};
use super::three_d::{three_d, ThreeD};
use crate::analysis::run_data::{RunData, SurfaceRow};
use crate::compute::surface_profile;
use crate::io::RunFolder;
use crate::io::StopFlag;
use crate::ops::write_relaxed;
use crate::plot::movie::{render_gif, MovieOptions};
use crate::relax::{relax_until, RelaxOptions};

/// The dynamics counts as having reached FIRE's minimum once its profile is within this
/// fraction of the dent depth of FIRE's (max |xi_FIRE - xi_dynamics| / max |xi_FIRE|).
pub const MATCH_TOLERANCE: f64 = 1e-5;

/// FIRE against the damped dynamics of single.toml.
#[derive(Debug, Clone, Serialize)]
pub struct RelaxCheck {
    /// FIRE steps taken.
    pub fire_steps: u64,
    /// FIRE's wall time, in seconds.
    pub fire_wall: f64,
    /// Whether FIRE converged.
    pub fire_converged: bool,
    /// FIRE stops when every free force component is below this.
    pub fire_force_tolerance: f64,
    /// Steps of the single.toml run.
    pub dynamics_steps: u64,
    /// Wall time of its run loop, in seconds.
    pub dynamics_wall: f64,
    /// The first output step of the single.toml run at which its profile is within
    /// `MATCH_TOLERANCE` of FIRE's (None if it never is); outputs come every
    /// `dynamics_output_steps` steps, so this is counted to that resolution.
    pub dynamics_steps_to_match: Option<u64>,
    /// Steps between its output times.
    pub dynamics_output_steps: u64,
    /// The `MATCH_TOLERANCE` used.
    pub match_tolerance: f64,
    /// max |xi_FIRE - xi_dynamics| / max |xi| over the top row at the end of the run.
    pub max_rel_diff: f64,
    /// Lc of FIRE's profile.
    pub lc_fire: f64,
    /// Its standard error.
    pub lc_fire_se: f64,
    /// Lc of the dynamics' profile at the end of the run.
    pub lc_dynamics: f64,
    /// Its standard error.
    pub lc_dynamics_se: f64,
}

/// Every study of `reproduce` (reproduction.json holds it).
#[derive(Debug, Clone, Serialize)]
pub struct Reproduction {
    /// Whether this is the reduced `--quick` version.
    pub quick: bool,
    /// Fig. 2B: single.toml.
    pub single: Study,
    /// Figs. 2C, 2D and Movie 4: pair.toml.
    pub pair: Study,
    /// Fig. 3: five.toml.
    pub five: Study,
    /// Movie 6: complete.toml.
    pub complete: Study,
    /// Movie 5: arrested.toml.
    pub arrested: Study,
    /// FIRE against the dynamics of single.toml.
    pub relax: RelaxCheck,
    /// The sensitivity table, the defaults first.
    pub sensitivity: Vec<SensitivityRow>,
    /// (caption, path relative to the report) of each movie.
    pub movies: Vec<(String, String)>,
    /// Beyond the paper: the 3D runs and what they show.
    pub three_d: ThreeD,
    /// Wall time of the whole reproduction, in seconds.
    pub wall_seconds: f64,
}

fn frames_every(interval: f64) -> Vec<String> {
    vec!["output.frames=true".into(), format!("output.frame_interval={interval}")]
}

/// Runs every study into `opts.out` (runs, figures, movies), logging each step with `log`.
pub fn reproduce(opts: &ReproduceOptions, log: &mut dyn FnMut(&str)) -> Result<Reproduction, String> {
    let started = Instant::now();
    std::fs::create_dir_all(opts.out.join("movies")).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    log("Fig. 2B: single.toml");
    let single = run_study(opts, "single", SINGLE, &[], true)?;
    log("FIRE relaxation of single.toml");
    let relax = relax_check(opts, &single)?;
    log("Figs. 2C, 2D, Movie 4: pair.toml");
    let pair = run_study(opts, "pair", PAIR, &frames_every(20.0), true)?;
    log("Fig. 3, Movie 6: five.toml");
    let five = run_study(opts, "five", FIVE, &frames_every(10.0), true)?;
    log("Movie 6: complete.toml");
    let complete = run_study(opts, "complete", COMPLETE, &frames_every(10.0), true)?;
    log("Movie 5: arrested.toml");
    let arrested = run_study(opts, "arrested", ARRESTED, &frames_every(1.0), true)?;
    let mut movies = Vec::new();
    for (study, caption) in [
        (&pair, "Movie 4: two cylinders coalescing (pair.toml)"),
        (&arrested, "Movie 5: arrested coalescence (arrested.toml)"),
        (&complete, "Movie 6: complete coalescence (complete.toml)"),
        (&five, "Movie 6 (five cylinders, Fig. 3's run: five.toml)"),
    ] {
        log(&format!("rendering {caption}"));
        let rel = format!("movies/{}.gif", study.name);
        render_gif(
            &study.dir.join("frames.xyz"),
            &opts.out.join(&rel),
            &study.name,
            &MovieOptions::default(),
            &mut |_, _| {},
        )?;
        movies.push((caption.to_string(), rel));
    }
    log("sensitivity study");
    let sensitivity = sensitivity(opts, log)?;
    let p = &single.analysis.reference.profile;
    let cylinder = ([p.fit.decay_length, p.fit.decay_length_se], super::three_d::gel_label(&single.scenario));
    let three_d = three_d(opts, cylinder, log)?;
    Ok(Reproduction {
        quick: opts.quick,
        single,
        pair,
        five,
        complete,
        arrested,
        relax,
        sensitivity,
        movies,
        three_d,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

fn relax_check(opts: &ReproduceOptions, single: &Study) -> Result<RelaxCheck, String> {
    let mut sim = single.scenario.simulation().map_err(|e| e.to_string())?;
    let options = RelaxOptions::default();
    let stop = || opts.stop.as_ref().and_then(StopFlag::requested);
    let report = relax_until(&mut sim, options, &stop).map_err(|e| e.to_string())?;
    if let Some(signal) = report.interrupted_by {
        return Err(format!("interrupted by {} in the FIRE relaxation", crate::error::signal_name(signal)));
    }
    let folder = RunFolder::create(&opts.out.join("runs").join("single-relaxed"), true)?;
    write_relaxed(&single.scenario, &sim, &folder, &report).map_err(|e| e.to_string())?;
    let relaxed = crate::analysis::lone::analyze_run(&folder.dir, None).map_err(|e| e.to_string())?;
    let dynamics = RunData::read(&single.dir).map_err(|e| e.to_string())?;
    let fire_xi = surface_profile(sim.gel());
    let scale = fire_xi.iter().map(|p| p.xi.abs()).fold(0.0, f64::max);
    let rel_diff = |rows: &[SurfaceRow]| {
        fire_xi.iter().zip(rows).map(|(p, q)| (p.xi - q.xi).abs()).fold(0.0, f64::max) / scale
    };
    // Every output time of the dynamics against FIRE's minimum.
    let path = single.dir.join("surface.csv");
    let mut reader = csv::Reader::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let rows: Vec<SurfaceRow> =
        reader.deserialize().collect::<Result<_, _>>().map_err(|e| format!("{}: {e}", path.display()))?;
    let dt = single.scenario.run.dt;
    let steps_to_match = rows
        .chunk_by(|a, b| a.t == b.t)
        .find(|frame| frame.len() == fire_xi.len() && rel_diff(frame) < MATCH_TOLERANCE)
        .map(|frame| (frame[0].t / dt).round() as u64);
    let p = &single.analysis.reference.profile;
    let q = &relaxed.reference.profile;
    Ok(RelaxCheck {
        fire_steps: report.steps,
        fire_wall: report.wall_seconds,
        fire_converged: report.converged,
        fire_force_tolerance: options.force_tolerance,
        dynamics_steps: single.steps,
        dynamics_wall: single.run_wall_seconds,
        dynamics_steps_to_match: steps_to_match,
        dynamics_output_steps: (single.scenario.output.interval / dt).round() as u64,
        match_tolerance: MATCH_TOLERANCE,
        max_rel_diff: rel_diff(&dynamics.final_surface),
        lc_fire: q.fit.decay_length,
        lc_fire_se: q.fit.decay_length_se,
        lc_dynamics: p.fit.decay_length,
        lc_dynamics_se: p.fit.decay_length_se,
    })
}
