//! REPORT.md's "Beyond the paper: three dimensions": the five bundled 3D scenarios run
//! in-process into `runs/`, their `analysis::slab` analyses, the findings read off them
//! (`ThreeDFindings`, the only input of the section's text) and the section itself.

use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

use super::study::{copy_figures, write_analysis, ReproduceOptions};
use crate::analysis::slab::{analyze_slab_folder, SlabAnalysis, SlabReference};
use crate::analysis::slab_pair::{HOLDS_LC, HOLDS_R2};
use crate::analysis::slab_rods::RodPair;
use crate::io::StopFlag;
use crate::ops::{run_or_continue, Continued, RunControl};
use crate::plot::figures::draw_for_slab;
use crate::plot::movie::MovieOptions;
use crate::plot::slab_movie::render_slab_gif;
use crate::Scenario;

/// The lone sphere (the dent's law).
pub const SPHERE: &str = "sphere.toml";
/// Two spheres coalescing.
pub const SPHERE_PAIR: &str = "sphere-pair.toml";
/// Two rods 30 degrees apart.
pub const RODS: &str = "rods-turn.toml";
/// The second of the two rods alone: the rods' reference.
pub const ROD_ALONE: &str = "rod-alone.toml";
/// Twelve spheres forming one raft.
pub const RAFT_COMPLETE: &str = "raft-complete.toml";
/// Twelve spheres arrested.
pub const RAFT_ARRESTED: &str = "raft-arrested.toml";
/// The 3D scenarios `reproduce` runs.
pub const SCENARIOS_3D: [&str; 6] = [SPHERE, SPHERE_PAIR, RODS, ROD_ALONE, RAFT_COMPLETE, RAFT_ARRESTED];
/// The lone sphere on sphere-pair.toml's gel (its slab is 40 x 30, sphere.toml's 40 x 40):
/// the pair's reference is a sphere on the same slab.
const ON_PAIR_GEL: &str = "gel.length=30";
/// The lone sphere on rods-turn.toml's gel (sphere.toml's slab 6 deep, not 8) with the rods'
/// radius and density: a sphere's dent set against the rod's on one gel.
const ON_RODS_GEL: [&str; 3] = ["gel.depth=6", "bodies.0.radius=2", "cylinders.density=0.15"];
/// `--quick`: the rods (and the rod alone) stop just past their first swing (the angle peaks
/// near t = 50).
const QUICK_RODS: &str = "run.duration=60";
/// `--quick`: raft-arrested.toml stops at t = 60, past its clusters' forming (6, 3, 3 by t ~ 24);
/// bundled it may run to t = 600 when the arrest is not declared.
const QUICK_RAFT: &str = "run.duration=60";

/// One 3D run and its analysis.
#[derive(Debug, Clone, Serialize)]
pub struct ThreeDRun {
    /// Its folder under `runs/`.
    pub name: String,
    /// The bundled scenario file.
    pub file: String,
    /// The overrides applied (`--set`).
    pub sets: Vec<String>,
    /// Its run folder.
    pub dir: PathBuf,
    /// The scenario as run (every default filled in).
    pub scenario: Scenario,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the run loop, in seconds (its RunReport's; a reused run's from its
    /// summary.json).
    pub run_wall_seconds: f64,
    /// Whether the run was made anew, reused or resumed (continuing a reproduction).
    pub continued: Continued,
    /// The folder's analysis (also its analysis.json).
    pub analysis: SlabAnalysis,
    /// Its figures copied into the report's `figures/` (paths relative to the report).
    pub figures: Vec<String>,
}

/// The lone sphere's dent: both laws over the default window and the shifted ones.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Dent {
    /// The run (folder name) measured.
    pub run: String,
    /// Slab width x length x depth.
    pub slab: [f64; 3],
    /// Sphere radius.
    pub radius: f64,
    /// Exponential Lc and its standard error.
    pub exponential: [f64; 2],
    /// K0 length l and its standard error.
    pub bessel_k0: [f64; 2],
    /// R^2 of the exponential, of K0.
    pub r_squared: [f64; 2],
    /// Residual sums of the exponential, of K0.
    pub residual_sum: [f64; 2],
    /// Windows shifted out (`window_sensitivity`).
    pub shifted_windows: usize,
    /// Of those, the windows where the same law is better.
    pub shifted_agreeing: usize,
    /// Settling depth h(0).
    pub settling_depth: f64,
}

/// A sphere's dent against a rod's on one gel (the rods' slab): both exponential lengths.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DentAgainstRod {
    /// The sphere's run (sphere.toml on the rods' slab, the rods' radius and density).
    pub sphere_run: String,
    /// The rod's run.
    pub rod_run: String,
    /// Slab width x length x depth.
    pub slab: [f64; 3],
    /// The sphere's exponential Lc and its standard error.
    pub sphere_lc: [f64; 2],
    /// The rod's (across its middle) and its standard error.
    pub rod_lc: [f64; 2],
    /// R^2 of the sphere's, of the rod's.
    pub r_squared: [f64; 2],
    /// |sphere - rod| / sqrt(se_sphere^2 + se_rod^2).
    pub difference_in_se: f64,
}

/// Two spheres' approach against the 2D coalescence law.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Approach {
    /// The lone sphere's run used as reference (on the pair's slab).
    pub reference: String,
    /// The reference's exponential Lc and its standard error.
    pub lone_lc: [f64; 2],
    /// The law's free Lc and its standard error.
    pub free_lc: [f64; 2],
    /// R^2 of the free fit.
    pub r_squared: f64,
    /// free Lc / lone Lc.
    pub ratio: Option<f64>,
    /// The analysis's verdict (R^2 >= `HOLDS_R2` and |ratio - 1| <= `HOLDS_LC`).
    pub holds: bool,
    /// `HOLDS_R2`, `HOLDS_LC`.
    pub thresholds: [f64; 2],
    /// [first, last] time fitted.
    pub window: [f64; 2],
    /// The outcome and when (the run stops at contact).
    pub outcome: Option<String>,
    /// Its time.
    pub outcome_time: Option<f64>,
}

/// The rods' turn.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Turn {
    /// (t, angle between the axes in degrees) at the first output, at the largest angle, at the last.
    pub start: [f64; 2],
    /// The largest angle and its time.
    pub max: [f64; 2],
    /// The last output.
    pub end: [f64; 2],
    /// (max - start angle) / (its time - start time): the mean rate of the first swing, degrees per time unit.
    pub first_rate: f64,
    /// One of the rods run alone (`analysis::slab_rods::RodAlone`, without its series).
    pub alone: Option<TurnAlone>,
}

/// The rod alone against the rod in the pair (`analysis::slab_rods::RodAlone`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TurnAlone {
    /// The lone rod's run.
    pub run: String,
    /// Which of the pair's rods it is.
    pub id: usize,
    /// Its start heading, degrees.
    pub start: f64,
    /// Its smallest and largest heading after t = 0.
    pub heading_range: [f64; 2],
    /// Mean heading [alone, in the pair].
    pub mean_heading: [f64; 2],
    /// In the pair less alone.
    pub measured_shift: f64,
    /// [k per degree, heading0, R²] of the lone rod's torque against its heading.
    pub stiffness: [f64; 3],
    /// The neighbour's predicted mean torque.
    pub predicted_mean_torque: f64,
    /// The heading shift it predicts, degrees.
    pub predicted_shift: f64,
    /// The predicted shift as a percentage of the measured one.
    pub predicted_percent: f64,
}

/// One raft scenario's outcome.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Raft {
    /// The run (folder name).
    pub run: String,
    /// Number of spheres.
    pub bodies: usize,
    /// complete / arrested / running.
    pub outcome: Option<String>,
    /// Its time.
    pub outcome_time: Option<f64>,
    /// Final cluster sizes, largest first.
    pub final_sizes: Vec<usize>,
    /// The largest share of mu_s N a body uses (arrested runs).
    pub static_friction_use: Option<f64>,
}

/// What the section says, read off the analyses (None: that part was not measured, `notes`
/// says why).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ThreeDFindings {
    /// The lone sphere's dent.
    pub dent: Option<Dent>,
    /// A sphere's dent against a rod's on the rods' slab.
    pub dent_against_rod: Option<DentAgainstRod>,
    /// The 2D cylinder's exponential Lc and its standard error (single.toml).
    pub cylinder_lc: [f64; 2],
    /// "R = 3, K = 2000, rho = 0.35" of single.toml.
    pub cylinder_gel: String,
    /// Two spheres.
    pub approach: Option<Approach>,
    /// Two rods.
    pub turn: Option<Turn>,
    /// raft-complete, raft-arrested.
    pub rafts: Vec<Raft>,
    /// (run, steps, run-loop wall seconds) of each run.
    pub walls: Vec<(String, u64, f64)>,
    /// The overrides of each run (run, sets), for the commands.
    pub commands: Vec<(String, String, Vec<String>)>,
    /// Whether `--quick` shortened a run.
    pub quick: bool,
    /// Why a part is missing.
    pub notes: Vec<String>,
    /// The figures shown, each after its paragraph.
    pub figures: Vec<SectionFigure>,
}

/// The paragraph of the section a figure goes with.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The lone sphere's dent.
    Dent,
    /// Two spheres.
    Approach,
    /// Two rods.
    Turn,
    /// The rafts.
    Rafts,
}

/// One figure (or movie) of the section.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SectionFigure {
    /// The paragraph it follows.
    pub part: Part,
    /// Its caption.
    pub caption: String,
    /// Its path relative to the report.
    pub path: String,
}

/// The 3D part of the reproduction (reproduction.json's `three_d`).
#[derive(Debug, Clone, Serialize)]
pub struct ThreeD {
    /// The lone sphere as bundled (40 x 40).
    pub sphere: ThreeDRun,
    /// The lone sphere on the pair's slab (40 x 30): the pair's reference.
    pub sphere_on_pair_gel: ThreeDRun,
    /// Two spheres.
    pub pair: ThreeDRun,
    /// Two rods.
    pub rods: ThreeDRun,
    /// The second rod alone: the rods' reference.
    pub rod_alone: ThreeDRun,
    /// A lone sphere of the rods' radius on the rods' slab.
    pub sphere_on_rods_gel: ThreeDRun,
    /// Twelve spheres, one raft.
    pub raft_complete: ThreeDRun,
    /// Twelve spheres, arrested.
    pub raft_arrested: ThreeDRun,
    /// What the section says.
    pub findings: ThreeDFindings,
    /// Wall time of the 3D part, in seconds.
    pub wall_seconds: f64,
}

/// "R = 3, K = 2000, rho = 0.35" of a scenario (its first cylinder and its gel).
pub fn gel_label(s: &Scenario) -> String {
    let c = &s.cylinders;
    let radius = c.list.first().and_then(|e| e.radius).unwrap_or(c.radius);
    let density = c.list.first().and_then(|e| e.density).unwrap_or(c.density);
    format!("R = {radius}, K = {}, rho = {density}", s.gel.stiffness)
}

/// Runs `file` with `sets` into `runs/NAME/` in-process (the run folder of `cheerios run`),
/// analyses it (writing its analysis.json), `lone` as the two spheres' reference, draws its
/// figures into it and copies their PNGs into the report's `figures/` as `NAME-FIGURE.png`.
/// Continuing an interrupted reproduction (`opts.resume`), a finished run of the same resolved
/// scenario is reused and an interrupted one resumed from its checkpoint
/// (`ops::run_or_continue`, as the 2D studies); the analysis and figures are made again from
/// the folder either way.
pub fn run_3d(
    opts: &ReproduceOptions,
    name: &str,
    file: &str,
    sets: &[&str],
    lone: Option<&SlabReference>,
) -> Result<ThreeDRun, String> {
    if let Some(signal) = opts.stop.as_ref().and_then(StopFlag::requested) {
        return Err(format!("interrupted by {} before {name}", crate::error::signal_name(signal)));
    }
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let path = opts.scenarios.join(file);
    let scenario = Scenario::load(&path, &sets).map_err(|e| e.to_string())?;
    let mut sim = scenario.slab_simulation().map_err(|e| e.to_string())?;
    let dir = opts.out.join("runs").join(name);
    let control = RunControl { stop: opts.stop.clone(), threads: None };
    let (run, continued) =
        run_or_continue(&dir, &scenario, &mut sim, &control, opts.resume).map_err(|e| {
            format!("{} ({name}) failed: {e} (output so far in {})", path.display(), dir.display())
        })?;
    let analysis = analyze_slab_folder(&dir, lone).map_err(|e| e.to_string())?;
    write_analysis(&dir, &analysis)?;
    let figures = copy_figures(opts, name, &draw_for_slab(&analysis, &dir)?)?;
    Ok(ThreeDRun {
        name: name.into(),
        file: file.into(),
        sets,
        dir,
        scenario: scenario.resolved(),
        steps: run.steps,
        run_wall_seconds: run.wall_seconds,
        continued,
        analysis,
        figures,
    })
}

/// Runs the five 3D scenarios (and the lone sphere on the pair's slab); `cylinder` is the 2D
/// single cylinder's (Lc, se, gel label) the dent is set against.
pub fn three_d(
    opts: &ReproduceOptions,
    cylinder: ([f64; 2], String),
    log: &mut dyn FnMut(&str),
) -> Result<ThreeD, String> {
    let started = Instant::now();
    log("3D: sphere.toml");
    let sphere = run_3d(opts, "sphere", SPHERE, &[], None)?;
    log("3D: sphere.toml on sphere-pair.toml's slab");
    let on_pair = run_3d(opts, "sphere-on-pair-gel", SPHERE, &[ON_PAIR_GEL], None)?;
    log("3D: sphere-pair.toml");
    let lone_sphere = on_pair.analysis.radial.clone().map(|p| SlabReference::Sphere(Box::new(p)));
    let pair = run_3d(opts, "sphere-pair", SPHERE_PAIR, &[], lone_sphere.as_ref())?;
    let rods_sets: &[&str] = if opts.quick { &[QUICK_RODS] } else { &[] };
    log("3D: rod-alone.toml");
    let rod_alone = run_3d(opts, "rod-alone", ROD_ALONE, rods_sets, None)?;
    log("3D: sphere.toml on rods-turn.toml's slab");
    let on_rods = run_3d(opts, "sphere-on-rods-gel", SPHERE, &ON_RODS_GEL, None)?;
    log("3D: rods-turn.toml");
    let lone_rod = SlabReference::read(&rod_alone.dir).map_err(|e| e.to_string())?;
    let rods = run_3d(opts, "rods-turn", RODS, rods_sets, Some(&lone_rod))?;
    log("3D: raft-complete.toml");
    let raft_complete = run_3d(opts, "raft-complete", RAFT_COMPLETE, &[], None)?;
    log("3D: raft-arrested.toml");
    let raft_sets: &[&str] = if opts.quick { &[QUICK_RAFT] } else { &[] };
    let raft_arrested = run_3d(opts, "raft-arrested", RAFT_ARRESTED, raft_sets, None)?;
    let mut t = ThreeD {
        sphere,
        sphere_on_pair_gel: on_pair,
        pair,
        rods,
        rod_alone,
        sphere_on_rods_gel: on_rods,
        raft_complete,
        raft_arrested,
        findings: ThreeDFindings {
            dent: None,
            dent_against_rod: None,
            cylinder_lc: cylinder.0,
            cylinder_gel: cylinder.1,
            approach: None,
            turn: None,
            rafts: Vec::new(),
            walls: Vec::new(),
            commands: Vec::new(),
            quick: opts.quick,
            notes: Vec::new(),
            figures: Vec::new(),
        },
        wall_seconds: 0.0,
    };
    fill_findings(&mut t);
    log("3D: rendering raft-arrested.toml's movie");
    let movie = raft_movie(opts, &t.raft_arrested)?;
    t.findings.figures.push(movie);
    t.wall_seconds = started.elapsed().as_secs_f64();
    Ok(t)
}

fn runs(t: &ThreeD) -> [&ThreeDRun; 8] {
    [
        &t.sphere,
        &t.sphere_on_pair_gel,
        &t.pair,
        &t.rod_alone,
        &t.sphere_on_rods_gel,
        &t.rods,
        &t.raft_complete,
        &t.raft_arrested,
    ]
}

/// Reads the findings off the analyses.
fn fill_findings(t: &mut ThreeD) {
    let mut f = t.findings.clone();
    f.dent = dent(&t.sphere);
    f.dent_against_rod = dent_against_rod(&t.sphere_on_rods_gel, &t.rod_alone);
    f.approach = approach(&t.pair, &t.sphere_on_pair_gel);
    f.turn = t.rods.analysis.rods.as_ref().and_then(|r| turn(r, &t.rod_alone.name));
    f.rafts = [&t.raft_complete, &t.raft_arrested].iter().map(|r| raft(r)).collect();
    for r in runs(t) {
        f.walls.push((r.name.clone(), r.steps, r.run_wall_seconds));
        f.commands.push((r.name.clone(), r.file.clone(), r.sets.clone()));
        f.notes.extend(r.analysis.notes.iter().map(|n| format!("{}: {n}", r.name)));
    }
    f.figures = section_figures(t);
    t.findings = f;
}

/// The figures the section shows, each from its run's copied figures (none when the run drew
/// no such figure: a part not measured).
fn section_figures(t: &ThreeD) -> Vec<SectionFigure> {
    let picks = [
        (Part::Dent, &t.sphere, "fig3d_radial", "The lone sphere's dent (sphere.toml): the azimuthally averaged height against the distance r from its centre, with the exponential and K0 fits over the window"),
        (Part::Approach, &t.pair, "fig3d_topview", "Two spheres (sphere-pair.toml) from above at the end of the run: the height field and the bodies"),
        (Part::Approach, &t.pair, "fig3d_depth", "Two spheres (sphere-pair.toml): each one's depth under its centre against the gap between them, with the lone sphere's settling depth on the same slab (the 3D Fig. 2C)"),
        (Part::Turn, &t.rods, "rod_angle", "Two rods (rods-turn.toml): the angle between their axes and each rod's heading against time"),
        (Part::Rafts, &t.raft_complete, "fig3d_topview", "raft-complete.toml from above at the end of the run: the height field and the bodies"),
        (Part::Rafts, &t.raft_arrested, "fig3d_topview", "raft-arrested.toml from above at the end of the run: the height field and the bodies"),
    ];
    let mut out = Vec::new();
    for (part, run, stem, caption) in picks {
        if let Some(path) = run.figures.iter().find(|f| f.contains(stem)) {
            out.push(SectionFigure { part, caption: caption.into(), path: path.clone() });
        }
    }
    out
}

/// The movie of raft-arrested's height field with the bodies moving (every output time),
/// rendered into the report's `movies/`.
fn raft_movie(opts: &ReproduceOptions, run: &ThreeDRun) -> Result<SectionFigure, String> {
    let rel = format!("movies/{}.gif", run.name);
    let gif = opts.out.join(&rel);
    std::fs::create_dir_all(opts.out.join("movies")).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    render_slab_gif(&run.dir, &gif, &run.name, &MovieOptions::default(), &mut |_, _| {})?;
    Ok(SectionFigure {
        part: Part::Rafts,
        caption: "Movie: raft-arrested.toml's height field from above with the spheres moving, one frame per output time".into(),
        path: rel,
    })
}

fn dent(run: &ThreeDRun) -> Option<Dent> {
    let p = run.analysis.radial.as_ref()?;
    let g = &run.scenario.gel;
    let radius = run.scenario.bodies.first().and_then(|b| b.radius).unwrap_or(run.scenario.cylinders.radius);
    let (e, k) = (&p.exponential, &p.bessel_k0);
    Some(Dent {
        run: run.name.clone(),
        slab: [g.width, g.length.unwrap_or(g.width), g.depth],
        radius,
        exponential: [e.length, e.length_se],
        bessel_k0: [k.length, k.length_se],
        r_squared: [e.r_squared, k.r_squared],
        residual_sum: [e.residual_sum, k.residual_sum],
        shifted_windows: p.window_sensitivity.len(),
        shifted_agreeing: p.window_sensitivity.iter().filter(|w| w.better == p.better).count(),
        settling_depth: p.settling_depth,
    })
}

fn dent_against_rod(sphere: &ThreeDRun, rod: &ThreeDRun) -> Option<DentAgainstRod> {
    let (p, q) = (sphere.analysis.radial.as_ref()?, rod.analysis.rod_profile.as_ref()?);
    let g = &rod.scenario.gel;
    let (e, r) = (&p.exponential, &q.exponential);
    Some(DentAgainstRod {
        sphere_run: sphere.name.clone(),
        rod_run: rod.name.clone(),
        slab: [g.width, g.length.unwrap_or(g.width), g.depth],
        sphere_lc: [e.length, e.length_se],
        rod_lc: [r.length, r.length_se],
        r_squared: [e.r_squared, r.r_squared],
        difference_in_se: (e.length - r.length).abs() / e.length_se.hypot(r.length_se),
    })
}

fn approach(pair: &ThreeDRun, reference: &ThreeDRun) -> Option<Approach> {
    let c = pair.analysis.pair.as_ref()?.coalescence.as_ref()?;
    let lone = reference.analysis.radial.as_ref()?;
    Some(Approach {
        reference: reference.name.clone(),
        lone_lc: [lone.exponential.length, lone.exponential.length_se],
        free_lc: [c.free.decay_length, c.free.decay_length_se],
        r_squared: c.free.r_squared,
        ratio: c.decay_length_ratio,
        holds: c.holds,
        thresholds: [HOLDS_R2, HOLDS_LC],
        window: c.window,
        outcome: pair.analysis.outcome.clone(),
        outcome_time: pair.analysis.outcome_time,
    })
}

/// The first, largest and last angle of the rods' series, and the rod alone (the run
/// `alone_run`) if the analysis has it.
pub fn turn(rods: &RodPair, alone_run: &str) -> Option<Turn> {
    let series = &rods.series;
    let (first, last) = (series.first()?, series.last()?);
    let max = series.iter().fold(first, |m, p| if p.angle > m.angle { p } else { m });
    let dt = max.t - first.t;
    Some(Turn {
        start: [first.t, first.angle],
        max: [max.t, max.angle],
        end: [last.t, last.angle],
        first_rate: if dt > 0.0 { (max.angle - first.angle) / dt } else { 0.0 },
        alone: rods.alone.as_ref().map(|a| TurnAlone {
            run: alone_run.into(),
            id: a.id,
            start: a.headings.first().map_or(f64::NAN, |h| h[1]),
            heading_range: a.heading_range,
            mean_heading: a.mean_heading,
            measured_shift: a.measured_shift,
            stiffness: a.stiffness,
            predicted_mean_torque: a.predicted_mean_torque,
            predicted_shift: a.predicted_shift,
            predicted_percent: 100.0 * a.predicted_shift / a.measured_shift,
        }),
    })
}

fn raft(run: &ThreeDRun) -> Raft {
    let a = &run.analysis;
    Raft {
        run: run.name.clone(),
        bodies: a.bodies,
        outcome: a.outcome.clone(),
        outcome_time: a.outcome_time,
        final_sizes: a.clusters.as_ref().map(|c| c.final_sizes.clone()).unwrap_or_default(),
        static_friction_use: a.static_friction_use,
    }
}

fn law_name(law: &str) -> &str {
    match law {
        "exponential" => "the exponential -A exp(-r/Lc)",
        "bessel_k0" => "the K0 law -A K0(r/l) (a point load on a thin layer)",
        other => other,
    }
}

/// The section "Beyond the paper: three dimensions" of REPORT.md, every number and verdict
/// read from `f`.
pub fn section(f: &ThreeDFindings) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "## Beyond the paper: three dimensions\n");
    let _ = writeln!(
        o,
        "Spheres and rods on a periodic FCC gel slab (`dimensions = 3`), run in-process as the 2D studies{}. \
         Lengths are in bead units; each run's folder under `runs/` holds its `analysis.json` \
         (docs/analysis-3d.md has the definitions).\n",
        if f.quick { " (`--quick`: rod-alone.toml, rods-turn.toml and raft-arrested.toml stop at the run.duration of the commands below)" } else { "" }
    );
    dent_paragraph(&mut o, f);
    against_rod_sentence(&mut o, f);
    figures(&mut o, f, Part::Dent);
    approach_paragraph(&mut o, f);
    figures(&mut o, f, Part::Approach);
    turn_paragraph(&mut o, f);
    figures(&mut o, f, Part::Turn);
    raft_paragraph(&mut o, f);
    figures(&mut o, f, Part::Rafts);
    if !f.notes.is_empty() {
        let _ = writeln!(o, "Notes of the analyses: {}.\n", f.notes.join("; "));
    }
    commands_paragraph(&mut o, f);
    o
}

/// The figures of `part`, each as an image with its caption below.
fn figures(o: &mut String, f: &ThreeDFindings, part: Part) {
    for fig in f.figures.iter().filter(|g| g.part == part) {
        let _ = writeln!(o, "![{}]({})\n\n*{}*\n", fig.caption, fig.path, fig.caption);
    }
}

fn dent_paragraph(o: &mut String, f: &ThreeDFindings) {
    let Some(d) = &f.dent else {
        let _ = writeln!(o, "**The lone sphere's dent**: not measured (see the notes).\n");
        return;
    };
    // The law with the smaller residual sum (the analysis's `better`, recomputed from the sums).
    let (b, other) = if d.residual_sum[0] <= d.residual_sum[1] { (0, 1) } else { (1, 0) };
    let better = ["exponential", "bessel_k0"][b];
    let [lc, lc_se] = if b == 0 { d.exponential } else { d.bessel_k0 };
    let symbol = if b == 0 { "Lc" } else { "l" };
    let windows = if d.shifted_windows == 0 {
        "and no window with the start moved out fits on this slab".to_string()
    } else if d.shifted_agreeing == d.shifted_windows {
        format!("and in all {} windows with the start moved out", d.shifted_windows)
    } else {
        format!(
            "but in only {} of the {} windows with the start moved out",
            d.shifted_agreeing, d.shifted_windows
        )
    };
    let [cl, cl_se] = f.cylinder_lc;
    let _ = writeln!(
        o,
        "**The lone sphere's dent** ({}, R = {}, slab {} x {} x {}, settling depth {:.4}) follows {} better: \
         residual sum {:.3e} against {:.3e} for the other law over the default window, {windows}. \
         Its length is {symbol} = {lc:.2} ± {lc_se:.2} (R^2 = {:.4}; the exponential's Lc = {:.2} ± {:.2}, \
         the K0 law's l = {:.2} ± {:.2}), against the exponential Lc = {cl:.2} ± {cl_se:.2} of the 2D \
         cylinder ({}): a different gel, body and geometry, so the two are stated as measured, not \
         compared.\n",
        d.run,
        d.radius,
        d.slab[0],
        d.slab[1],
        d.slab[2],
        d.settling_depth,
        law_name(better),
        d.residual_sum[b],
        d.residual_sum[other],
        d.r_squared[b],
        d.exponential[0],
        d.exponential[1],
        d.bessel_k0[0],
        d.bessel_k0[1],
        f.cylinder_gel
    );
}

fn approach_paragraph(o: &mut String, f: &ThreeDFindings) {
    let Some(a) = &f.approach else {
        let _ = writeln!(o, "**Two spheres**: the coalescence law was not fitted (see the notes).\n");
        return;
    };
    let [r2_min, lc_tol] = a.thresholds;
    let ratio = a.ratio.map_or_else(|| "no ratio".into(), |r| format!("ratio {r:.3}"));
    let mut why = Vec::new();
    if a.r_squared < r2_min {
        why.push(format!("R^2 is below {r2_min}"));
    }
    if a.ratio.is_some_and(|r| (r - 1.0).abs() > lc_tol) {
        why.push(format!("the free Lc differs from the lone sphere's by more than a fraction {lc_tol}"));
    }
    // The analysis's `holds`, recomputed from the numbers it is defined by.
    let holds = why.is_empty();
    let verdict = if holds {
        format!("**holds**: R^2 is at least {r2_min} and the free Lc is within a fraction {lc_tol} of the lone sphere's")
    } else {
        format!("**does not hold**: {}", why.join(" and "))
    };
    let contact = match (&a.outcome, a.outcome_time) {
        (Some(o), Some(t)) => format!("outcome {o} at t = {t:.1}"),
        (Some(o), None) => format!("outcome {o}"),
        _ => "no outcome".into(),
    };
    let _ = writeln!(
        o,
        "**Two spheres** (sphere-pair.toml, {contact}): fitted from t = {:.1} to {:.1}, the 2D law \
         exp(l_inf/Lc) - exp(l/Lc) linear in t gives a free Lc = {:.2} ± {:.2} with R^2 = {:.4}, against \
         the lone sphere's exponential Lc = {:.2} ± {:.2} on the same slab ({}; {ratio}). The 2D law {verdict}.\n",
        a.window[0],
        a.window[1],
        a.free_lc[0],
        a.free_lc[1],
        a.r_squared,
        a.lone_lc[0],
        a.lone_lc[1],
        a.reference
    );
}

/// The sphere's dent against the rod's on the rods' slab.
fn against_rod_sentence(o: &mut String, f: &ThreeDFindings) {
    let Some(d) = &f.dent_against_rod else {
        let _ = writeln!(o, "A sphere's dent against a rod's on one gel: not measured (see the notes).\n");
        return;
    };
    let verdict = if d.difference_in_se <= 2.0 {
        "the two agree within two standard errors of their difference: on one gel a sphere's dent decays over the length a rod's does"
    } else {
        "they differ by more than two standard errors of their difference: on one gel a sphere's dent and a rod's decay over different lengths"
    };
    let _ = writeln!(
        o,
        "**Against a rod's dent on one gel** (the rods' slab, {} x {} x {}): a lone sphere of the rods' radius \
         ({}) has the exponential Lc = {:.2} ± {:.2} (R^2 = {:.4}), and the lone rod ({}) across the middle half \
         of its axis Lc = {:.2} ± {:.2} (R^2 = {:.4}); they differ by {:.1} standard errors, so {verdict}.\n",
        d.slab[0],
        d.slab[1],
        d.slab[2],
        d.sphere_run,
        d.sphere_lc[0],
        d.sphere_lc[1],
        d.r_squared[0],
        d.rod_run,
        d.rod_lc[0],
        d.rod_lc[1],
        d.r_squared[1],
        d.difference_in_se
    );
}

fn turn_paragraph(o: &mut String, f: &ThreeDFindings) {
    let Some(t) = &f.turn else {
        let _ = writeln!(o, "**Two rods**: no angle series (see the notes).\n");
        return;
    };
    let turned = t.max[1] - t.start[1];
    let verb =
        if turned > 1.0 { "turn away from parallel" } else { "do not turn measurably (under 1 degree)" };
    let _ = write!(
        o,
        "**Two rods** (rods-turn.toml) {verb}: the angle between their axes is {:.1} degrees at t = {:.0}, \
         at most {:.1} at t = {:.0}, and {:.1} at t = {:.0}; over the first swing it grows at \
         {:.3} degrees per time unit on average. ",
        t.start[1], t.start[0], t.max[1], t.max[0], t.end[1], t.end[0], t.first_rate
    );
    let Some(a) = &t.alone else {
        let _ = writeln!(
            o,
            "No lone-rod reference was analysed, so how much of the turn is the neighbour's is not measured.\n"
        );
        return;
    };
    alone_sentences(o, a);
}

/// What the rod alone does, and what the neighbour's superposed dent predicts it adds.
fn alone_sentences(o: &mut String, a: &TurnAlone) {
    let [k, h0, r2] = a.stiffness;
    let own = (a.heading_range[1] - a.start).max(a.start - a.heading_range[0]);
    let alone_turns = if own > 1.0 { "turns as well" } else { "does not turn (under 1 degree)" };
    let _ = writeln!(
        o,
        "Alone ({}.toml: rod {} on the same gel from the same start, {:.1} degrees, without its neighbour) the rod \
         {alone_turns}: its heading ranges over {:.1} to {:.1} degrees about a mean of {:.2}, a pull on its heading \
         that is the lattice's, not the neighbour's (its gel torque follows k (heading - {h0:.2}) with k = {k:.2e} \
         per degree, R^2 = {r2:.2}). In the pair its mean heading is {:.2}: the neighbour shifts it by {:.2} \
         degrees. Laying the lone rod's dent at the neighbour's pose and pushing the rod down its slope (its \
         weight per unit length, the two dents superposed) predicts a mean torque of {:.2e}, which against the \
         lone rod's k shifts the heading by {:.2} degrees: {:.0} % of the measured shift. No rate is predicted: \
         the turn is damped only by the gel (the drag acts on the centres), so no rotational drag turns a \
         torque into a rate.\n",
        a.run,
        a.id,
        a.start,
        a.heading_range[0],
        a.heading_range[1],
        a.mean_heading[0],
        a.mean_heading[1],
        a.measured_shift,
        a.predicted_mean_torque,
        a.predicted_shift,
        a.predicted_percent
    );
}

fn raft_paragraph(o: &mut String, f: &ThreeDFindings) {
    let mut parts = Vec::new();
    for r in &f.rafts {
        let outcome = r.outcome.as_deref().unwrap_or("no outcome");
        let when = r.outcome_time.map_or_else(String::new, |t| format!(" at t = {t:.1}"));
        let sizes: Vec<String> = r.final_sizes.iter().map(|s| s.to_string()).collect();
        let friction = r
            .static_friction_use
            .map_or_else(String::new, |u| format!(", the largest share of mu_s N used {u:.2}"));
        parts.push(format!(
            "{} ({} spheres): {outcome}{when}, {} final cluster(s) of {}{friction}",
            r.run,
            r.bodies,
            r.final_sizes.len(),
            sizes.join(", ")
        ));
    }
    let differ = match f.rafts.as_slice() {
        [a, b] if a.outcome != b.outcome => "the same physics from two starts ends differently",
        [_, _] => "the two starts end alike",
        _ => "",
    };
    let _ = writeln!(
        o,
        "**Rafts** (same spheres and Coulomb friction, different starts; {differ}): {}.\n",
        parts.join("; ")
    );
}

fn commands_paragraph(o: &mut String, f: &ThreeDFindings) {
    let _ = writeln!(o, "Wall time of each run loop (steps, seconds):");
    for (name, steps, wall) in &f.walls {
        let _ = writeln!(o, "- {name}: {steps} steps, {wall:.1} s");
    }
    let _ = writeln!(o, "\nTo regenerate this section alone:\n\n```");
    for (name, file, sets) in &f.commands {
        let set: String = sets.iter().map(|s| format!(" --set {s}")).collect();
        let _ = writeln!(o, "cheerios run scenarios/{file}{set} --out runs/{name}");
    }
    for (name, _, _) in &f.commands {
        let reference = match name.as_str() {
            "sphere-pair" => " --reference runs/sphere-on-pair-gel",
            "rods-turn" => " --reference runs/rod-alone",
            _ => "",
        };
        let _ = writeln!(o, "cheerios analyze runs/{name}{reference}");
    }
    let _ = writeln!(
        o,
        "```\n\nand the whole report: `cheerios reproduce{} --out DIR`.",
        if f.quick { " --quick" } else { "" }
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn findings() -> ThreeDFindings {
        ThreeDFindings {
            dent: Some(Dent {
                run: "sphere".into(),
                slab: [40.0, 40.0, 8.0],
                radius: 3.0,
                exponential: [4.25, 0.11],
                bessel_k0: [6.75, 0.22],
                r_squared: [0.9871, 0.9993],
                residual_sum: [3.5e-3, 2.5e-4],
                shifted_windows: 3,
                shifted_agreeing: 3,
                settling_depth: 1.2345,
            }),
            dent_against_rod: Some(DentAgainstRod {
                sphere_run: "sphere-on-rods-gel".into(),
                rod_run: "rod-alone".into(),
                slab: [40.0, 40.0, 6.0],
                sphere_lc: [1.20, 0.04],
                rod_lc: [1.14, 0.07],
                r_squared: [0.9966, 0.9886],
                difference_in_se: 0.06 / 0.04f64.hypot(0.07),
            }),
            cylinder_lc: [10.1, 0.05],
            cylinder_gel: "R = 3, K = 2000, rho = 0.35".into(),
            approach: Some(Approach {
                reference: "sphere-on-pair-gel".into(),
                lone_lc: [4.25, 0.11],
                free_lc: [4.5, 0.3],
                r_squared: 0.995,
                ratio: Some(4.5 / 4.25),
                holds: true,
                thresholds: [HOLDS_R2, HOLDS_LC],
                window: [10.0, 150.0],
                outcome: Some("complete".into()),
                outcome_time: Some(154.0),
            }),
            turn: Some(Turn {
                start: [0.0, 30.0],
                max: [50.0, 42.7],
                end: [200.0, 42.0],
                first_rate: 0.254,
                alone: Some(TurnAlone {
                    run: "rod-alone".into(),
                    id: 1,
                    start: 30.0,
                    heading_range: [29.98, 38.77],
                    mean_heading: [34.06, 36.35],
                    measured_shift: 2.29,
                    stiffness: [1.39e-3, 33.86, 0.76],
                    predicted_mean_torque: -1.77e-3,
                    predicted_shift: 1.28,
                    predicted_percent: 100.0 * 1.28 / 2.29,
                }),
            }),
            rafts: vec![
                Raft {
                    run: "raft-complete".into(),
                    bodies: 12,
                    outcome: Some("complete".into()),
                    outcome_time: Some(39.0),
                    final_sizes: vec![12],
                    static_friction_use: None,
                },
                Raft {
                    run: "raft-arrested".into(),
                    bodies: 12,
                    outcome: Some("arrested".into()),
                    outcome_time: Some(24.0),
                    final_sizes: vec![6, 3, 3],
                    static_friction_use: Some(0.97),
                },
            ],
            walls: vec![("sphere".into(), 4000, 5.0)],
            commands: vec![("sphere-pair".into(), "sphere-pair.toml".into(), vec![])],
            quick: false,
            notes: vec![],
            figures: vec![
                SectionFigure {
                    part: Part::Dent,
                    caption: "dent".into(),
                    path: "figures/sphere-fig3d_radial.png".into(),
                },
                SectionFigure {
                    part: Part::Rafts,
                    caption: "movie".into(),
                    path: "movies/raft-arrested.gif".into(),
                },
            ],
        }
    }

    /// The verdicts follow the numbers: swapping the residual sums names the other law,
    /// a window that disagrees is counted, a poor R^2 or a far Lc breaks the 2D law, a rod
    /// angle that does not grow is "do not turn", and equal raft outcomes "end alike".
    #[test]
    fn the_sections_verdicts_flip_with_the_numbers() {
        let f = findings();
        let text = section(&f);
        assert!(text.contains("follows the K0 law") && text.contains("in all 3 windows"), "{text}");
        assert!(text.contains("l = 6.75 ± 0.22") && text.contains("Lc = 10.10 ± 0.05"), "{text}");
        assert!(text.contains("The 2D law **holds**"), "{text}");
        assert!(text.contains("turn away from parallel") && text.contains("0.254 degrees"), "{text}");
        assert!(text.contains("the rod turns as well") && text.contains("shifts it by 2.29"), "{text}");
        assert!(text.contains("differ by 0.7 standard errors, so the two agree"), "{text}");
        assert!(text.contains("by 1.28 degrees: 56 % of the measured shift"), "{text}");
        assert!(text.contains("ends differently") && text.contains("final cluster(s) of 6, 3, 3"), "{text}");
        assert!(text.contains("--reference runs/sphere-on-pair-gel"), "{text}");
        // Each figure after its own paragraph.
        let at = |needle: &str| text.find(needle).unwrap_or_else(|| panic!("{needle} missing: {text}"));
        assert!(at("**The lone sphere's dent**") < at("![dent](figures/sphere-fig3d_radial.png)"));
        assert!(at("![dent](") < at("**Two spheres**"));
        assert!(at("**Rafts**") < at("![movie](movies/raft-arrested.gif)"));

        let mut g = f.clone();
        let d = g.dent.as_mut().unwrap();
        d.residual_sum = [2.5e-4, 3.5e-3];
        d.shifted_agreeing = 1;
        let a = g.approach.as_mut().unwrap();
        a.r_squared = 0.95;
        a.ratio = Some(2.0);
        g.turn.as_mut().unwrap().max = [0.0, 30.0];
        g.turn.as_mut().unwrap().alone.as_mut().unwrap().heading_range = [29.9, 30.4];
        g.dent_against_rod.as_mut().unwrap().difference_in_se = 3.0;
        g.rafts[1].outcome = Some("complete".into());
        let flipped = section(&g);
        assert!(
            flipped.contains("follows the exponential") && flipped.contains("Lc = 4.25 ± 0.11"),
            "{flipped}"
        );
        assert!(flipped.contains("but in only 1 of the 3 windows"), "{flipped}");
        assert!(
            flipped.contains("**does not hold**: R^2 is below 0.99 and the free Lc differs from the lone sphere's by more than a fraction 0.25"),
            "{flipped}"
        );
        assert!(flipped.contains("do not turn measurably") && flipped.contains("end alike"), "{flipped}");
        assert!(flipped.contains("the rod does not turn (under 1 degree)"), "{flipped}");
        assert!(flipped.contains("they differ by more than two standard errors"), "{flipped}");
        assert!(!flipped.contains("follows the K0") && !flipped.contains("**holds**"), "{flipped}");
    }
}
