//! The paper's simulated results as studies: Fig. 2B (single.toml), Figs. 2C and 2D and
//! Movie 4 (pair.toml), Fig. 3 and Movie 6 (five.toml), Movies 5 and 6
//! (arrested.toml, complete.toml), the FIRE check on single.toml, and the
//! sensitivity study; `reproduce` runs them all in that order.

use std::time::Instant;

use super::sensitivity::{sensitivity, SensitivityRow};
use super::{run_study, ReproduceOptions, Study};
use crate::analysis::run_data::RunData;
use crate::analysis::{analyze, ReferenceSource};
use crate::compute::surface_profile;
use crate::output::RunFolder;
use crate::plot::movie::{render_gif, MovieOptions};
use crate::relax::output::write_relaxed;
use crate::relax::{relax, RelaxOptions};
use crate::Scenario;

/// FIRE against the damped dynamics of single.toml.
pub struct RelaxCheck {
    pub fire_steps: u64,
    pub fire_wall: f64,
    pub dynamics_steps: u64,
    pub dynamics_wall: f64,
    /// max |xi_FIRE - xi_dynamics| / max |xi| over the top row.
    pub max_rel_diff: f64,
    pub lc_fire: f64,
    pub lc_dynamics: f64,
}

pub struct Reproduction {
    pub quick: bool,
    pub single: Study,
    pub pair: Study,
    pub five: Study,
    pub complete: Study,
    pub arrested: Study,
    pub relax: RelaxCheck,
    pub sensitivity: Vec<SensitivityRow>,
    /// (caption, path relative to the report) of each movie.
    pub movies: Vec<(String, String)>,
    pub wall_seconds: f64,
}

fn frames_every(interval: f64) -> Vec<String> {
    vec!["output.frames=true".into(), format!("output.frame_interval={interval}")]
}

pub fn reproduce(opts: &ReproduceOptions, log: &mut dyn FnMut(&str)) -> Result<Reproduction, String> {
    let started = Instant::now();
    std::fs::create_dir_all(opts.out.join("movies")).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    log("Fig. 2B: single.toml");
    let single = run_study(opts, "single", "single.toml", &[], true)?;
    log("FIRE relaxation of single.toml");
    let relax = relax_check(opts, &single)?;
    log("Figs. 2C, 2D, Movie 4: pair.toml");
    let pair = run_study(opts, "pair", "pair.toml", &frames_every(20.0), true)?;
    log("Fig. 3, Movie 6: five.toml");
    let five = run_study(opts, "five", "five.toml", &frames_every(10.0), true)?;
    log("Movie 6: complete.toml");
    let complete = run_study(opts, "complete", "complete.toml", &frames_every(10.0), true)?;
    log("Movie 5: arrested.toml");
    let arrested = run_study(opts, "arrested", "arrested.toml", &frames_every(1.0), true)?;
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
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

fn relax_check(opts: &ReproduceOptions, single: &Study) -> Result<RelaxCheck, String> {
    let s = Scenario::load(&opts.scenarios.join("single.toml"), &[]).map_err(|e| e.to_string())?;
    let mut sim = s.simulation().map_err(|e| e.to_string())?;
    let report = relax(&mut sim, RelaxOptions::default()).map_err(|e| e.to_string())?;
    let folder = RunFolder::create(&opts.out.join("runs").join("single-relaxed"), true)?;
    write_relaxed(&s, &sim, &folder, &report).map_err(|e| e.to_string())?;
    let relaxed = analyze(&folder.dir, ReferenceSource::Simulate).map_err(|e| e.to_string())?;
    let dynamics = RunData::read(&single.dir).map_err(|e| e.to_string())?;
    let fire_xi = surface_profile(sim.gel());
    let scale = fire_xi.iter().map(|p| p.xi.abs()).fold(0.0, f64::max);
    let diff =
        fire_xi.iter().zip(&dynamics.final_surface).map(|(p, q)| (p.xi - q.xi).abs()).fold(0.0, f64::max);
    let summary = dynamics.summary.as_ref();
    Ok(RelaxCheck {
        fire_steps: report.steps,
        fire_wall: report.wall_seconds,
        dynamics_steps: summary.and_then(|v| v["steps"].as_u64()).unwrap_or(0),
        dynamics_wall: summary.and_then(|v| v["wall_seconds"].as_f64()).unwrap_or(f64::NAN),
        max_rel_diff: diff / scale,
        lc_fire: relaxed.reference.profile.fit.decay_length,
        lc_dynamics: single.analysis.reference.profile.fit.decay_length,
    })
}
