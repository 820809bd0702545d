//! 3D run folders: `cheerios run` of a scenario with `dimensions = 3` writes `bodies.csv`, the
//! height field `surface.csv`, `frames.xyz`, `summary.json` and checkpoints, each holding what
//! the simulation held; a 3D run stopped and resumed ends with the uninterrupted run's bytes;
//! 2D-only outputs are refused by name; a continued reproduction resumes and reuses its 3D runs.

mod common;

use std::path::Path;

use cheerios::dynamics::Dim3;
use cheerios::io::{has_checkpoint, RunFolder, StopFlag};
use cheerios::ops::{execute, resume_run_of, Continued, RunControl};
use cheerios::pipeline::{SlabObservation, State};
use cheerios::report::three_d::run_3d;
use cheerios::report::ReproduceOptions;
use cheerios::{Observer, RunError, Scenario};
use common::assert_same_folders;

/// Two spheres of radius 2 on a periodic 24 x 20 slab, 3 rows deep (about 3,500 beads: a
/// run of 600 steps takes about a second), a frame every 2 time units.
const PAIR: &str = r#"
name = "sphere-pair-small"
dimensions = 3

[gel]
width = 24.0
depth = 3.0
length = 20.0
walls = "periodic"

[[bodies]]
shape = "sphere"
radius = 2.0
count = 2
gap = 2.0

[run]
duration = 6.0

[output]
interval = 1.0
frames = true
frame_interval = 2.0
"#;

fn pair(sets: &[&str]) -> Scenario {
    let set: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_toml_str(PAIR, Path::new("pair-3d.toml"), Some("pair-3d"), &set)
        .expect("a valid 3D scenario")
}

/// Raises the stop flag after step `at` (the checkpointer sees it after the next step).
struct StopAt {
    at: u64,
    flag: StopFlag,
}

impl Observer<Dim3> for StopAt {
    fn observe(&mut self, _: &SlabObservation) -> Result<(), RunError> {
        Ok(())
    }
    fn after_step(&mut self, state: &State<Dim3>) -> Result<(), RunError> {
        if state.step() == self.at {
            self.flag.request(15);
        }
        Ok(())
    }
}

fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    (header, r.records().map(|rec| rec.unwrap().iter().map(String::from).collect()).collect())
}

/// The files hold what the simulation held: the last rows of bodies.csv are the final state
/// of `summary.json` and of the simulation, every quaternion is a unit one, the height field
/// has every top-layer bead once per output time with height = y - y(unloaded), and every
/// frame of frames.xyz has every bead and body.
#[test]
fn a_3d_run_folder_holds_the_simulation_it_ran() {
    let tmp = tempfile::tempdir().unwrap();
    let s = pair(&[]);
    let mut sim = s.slab_simulation().unwrap();
    let dir = tmp.path().join("run");
    let folder = RunFolder::create(&dir, false).unwrap();
    let report = execute(&folder, &s, &mut sim, &RunControl::default(), &mut [], &mut |_| {}).unwrap();
    let outputs = 7; // t = 0, 1, ..., 6

    let (header, bodies) = rows(&dir.join("bodies.csv"));
    assert_eq!(header, cheerios::io::format::BodyRow::HEADER);
    assert_eq!(bodies.len(), 2 * outputs);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let num = |row: &Vec<String>, name: &str| row[col(name)].parse::<f64>().unwrap();
    for row in &bodies {
        let q: f64 = ["qw", "qx", "qy", "qz"].iter().map(|c| num(row, c).powi(2)).sum();
        // Rapier renormalises its rotations: a unit quaternion to rounding.
        assert!((q - 1.0).abs() < 1e-12, "unit quaternion, |q|^2 = {q}");
    }
    let states = sim.body_states();
    for (i, row) in bodies[bodies.len() - 2..].iter().enumerate() {
        // Written with Rust's shortest round-trip formatting: the same f64 back.
        assert_eq!(num(row, "x"), states[i].pos.x);
        assert_eq!(num(row, "z"), states[i].pos.z);
        assert_eq!(num(row, "x"), report.final_x[i]);
        assert_eq!(num(row, "z"), report.final_z[i]);
        assert_eq!(num(row, "fy_gel"), sim.records()[i].gel_force.y);
    }
    let summary = RunFolder::read_summary(&dir).unwrap().unwrap();
    assert_eq!(summary.bodies.len(), 2);
    assert!(summary.cylinders.is_empty());
    assert_eq!(summary.bodies[0].shape, "sphere");

    let (header, heights) = rows(&dir.join("surface.csv"));
    assert_eq!(header, ["t", "id", "x", "z", "y", "height"]);
    let top = sim.gel().surface();
    assert_eq!(heights.len(), top.len() * outputs);
    for row in &heights[heights.len() - top.len()..] {
        let id: usize = row[1].parse().unwrap();
        let [x, y, z] = sim.gel().position_3d(id);
        let height = y - sim.gel().reference_position_3d(id)[1];
        let got: Vec<f64> = row[2..].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(got, [x, z, y, height]);
    }
    // The spheres dent the slab: the lowest top-layer bead is below its unloaded height.
    let lowest = heights.iter().map(|r| r[5].parse::<f64>().unwrap()).fold(f64::INFINITY, f64::min);
    assert!(lowest < 0.0, "a dent under the spheres, lowest height {lowest}");

    let frames = std::fs::read_to_string(dir.join("frames.xyz")).unwrap();
    let lines: Vec<&str> = frames.lines().collect();
    let atoms = sim.gel().len() + 2;
    assert_eq!(lines.len(), 4 * (atoms + 2), "frames at t = 0, 2, 4, 6");
    for f in 0..4 {
        let at = f * (atoms + 2);
        assert_eq!(lines[at], atoms.to_string());
        assert!(lines[at + 1].contains("pbc=\"T F T\""), "{}", lines[at + 1]);
        // Every atom line has the 12 columns the header declares (species, pos 3, radius, dy,
        // sigma, orientation 4, length).
        assert!(lines[at + 2..at + 2 + atoms].iter().all(|l| l.split(' ').count() == 12));
    }
    assert!(lines.last().unwrap().starts_with("S "));
}

/// Stopped at a step that is not an output time and at one that is, resumed on one kernel
/// thread and then by `cheerios resume`, the run ends with every file of the uninterrupted
/// run's bytes.
#[test]
fn a_stopped_3d_run_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let s = pair(&[]);
    let full = tmp.path().join("full");
    let folder = RunFolder::create(&full, false).unwrap();
    execute(&folder, &s, &mut s.slab_simulation().unwrap(), &RunControl::default(), &mut [], &mut |_| {})
        .unwrap();
    drop(folder);

    let cut = tmp.path().join("cut");
    let folder = RunFolder::create(&cut, false).unwrap();
    let flag = StopFlag::new();
    let control = RunControl { stop: Some(flag.clone()), threads: None };
    let mut stop = StopAt { at: 237, flag };
    let err =
        execute(&folder, &s, &mut s.slab_simulation().unwrap(), &control, &mut [&mut stop], &mut |_| {})
            .expect_err("the stop flag stops the run");
    assert!(matches!(err, RunError::Interrupted { step: 238, .. }), "{err}");
    assert!(has_checkpoint(&cut));
    drop(folder);
    let flag = StopFlag::new();
    let control = RunControl { stop: Some(flag.clone()), threads: Some(1) };
    let mut stop = StopAt { at: 399, flag };
    let err =
        resume_run_of::<Dim3>(&cut, &control, &mut [&mut stop], &mut |_| {}).expect_err("stopped again");
    assert!(matches!(err, RunError::Interrupted { step: 400, .. }), "{err}");
    // The last leg through the command line: `cheerios resume` finds the folder is 3D.
    let (code, _, stderr) = common::cheerios(&["resume", cut.to_str().unwrap(), "-q"]);
    assert_eq!(code, 0, "{stderr}");
    assert_same_folders(&full, &cut);
}

/// `cheerios run` of a 3D scenario, end to end: it exits 0 with a 3D summary; a 2D-only output is refused with exit 2, naming `output` and the file.
#[test]
fn the_cli_runs_3d_scenarios_and_refuses_2d_only_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("pair-3d.toml");
    std::fs::write(&file, PAIR.replace("duration = 6.0", "duration = 1.0")).unwrap();
    let out = tmp.path().join("run");
    let (code, stdout, stderr) =
        common::cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("2 bodies") && stdout.contains("final x, z"), "{stdout}");
    assert!(out.join("bodies.csv").is_file() && !out.join("cylinders.csv").exists());

    let bad = tmp.path().join("bad");
    let (code, _, stderr) = common::cheerios(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        bad.to_str().unwrap(),
        "--set",
        "output.gsd=true",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("field `output`") && stderr.contains("frames.gsd"), "{stderr}");
    assert!(!bad.exists(), "no folder for a refused scenario");
}

/// One body in 3D asks no coalescence question: `summary.json` says `not_applicable` with no
/// time, `cheerios run` and `cheerios analyze` print why; a 2D run of one cylinder keeps
/// `complete (1 cluster) at t = 0.00`, as its files always said.
#[test]
fn one_body_in_3d_has_no_outcome_to_report() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("lone-3d.toml");
    std::fs::write(&file, PAIR.replace("count = 2", "count = 1").replace("duration = 6.0", "duration = 1.0"))
        .unwrap();
    let out = tmp.path().join("lone");
    let (code, stdout, stderr) =
        common::cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let why = "not applicable (one body: no coalescence question)";
    assert!(stdout.contains(&format!("outcome    {why}\n")), "{stdout}");
    assert!(!stdout.contains("cluster"), "{stdout}");
    let summary = common::read_json(&out.join("summary.json"));
    assert_eq!(summary["outcome"], "not_applicable", "{summary}");
    assert!(summary["outcome_time"].is_null(), "{summary}");
    assert_eq!(summary["cluster_count"], 1, "the clusters themselves are still counted");
    let (code, stdout, stderr) = common::cheerios(&["analyze", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains(&format!("outcome {why})")), "{stdout}");
    let analysis = common::read_json(&out.join("analysis.json"));
    assert_eq!(analysis["outcome"], "not_applicable", "{analysis}");

    let single = common::scenario_path("single.toml");
    let out2 = tmp.path().join("single");
    let (code, stdout, stderr) = common::cheerios(&[
        "run",
        single.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--set",
        "run.duration=1",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("outcome    complete (1 cluster) at t = 0.00\n"), "{stdout}");
    let summary = common::read_json(&out2.join("summary.json"));
    assert_eq!(
        (summary["outcome"].as_str(), summary["outcome_time"].as_f64()),
        (Some("complete"), Some(0.0))
    );
}

/// Continuing an interrupted `cheerios reproduce` continues its 3D runs (`report::three_d::run_3d`,
/// `opts.resume`): a run stopped part-way by the stop flag (through `ops::execute`, as the report
/// runs it) is resumed and ends with the uninterrupted run's files, analysis.json and figures
/// included; run again, the finished run is reused (no file of the run rewritten); other
/// overrides, or a reproduction not continued, run it anew.
#[test]
fn a_continued_reproduction_resumes_and_reuses_its_3d_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = tmp.path().join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::write(scenarios.join("pair-3d.toml"), PAIR).unwrap();
    let opts = |out: &str, resume: bool| ReproduceOptions {
        out: tmp.path().join(out),
        quick: true,
        scenarios: scenarios.clone(),
        stop: None,
        resume,
    };
    let run = |out: &str, resume: bool, sets: &[&str]| {
        run_3d(&opts(out, resume), "pair", "pair-3d.toml", sets, None).expect("the 3D run")
    };
    let full = run("full", false, &[]);
    assert_eq!(full.continued, Continued::New);
    assert!(full.figures.iter().any(|f| f == "figures/pair-fig3d_topview.png"), "{:?}", full.figures);

    let dir = tmp.path().join("cut/runs/pair");
    std::fs::create_dir_all(dir.parent().unwrap()).unwrap();
    let s = Scenario::load(&scenarios.join("pair-3d.toml"), &[]).unwrap();
    let folder = RunFolder::create(&dir, false).unwrap();
    let flag = StopFlag::new();
    let control = RunControl { stop: Some(flag.clone()), threads: None };
    let mut stop = StopAt { at: 237, flag };
    execute(&folder, &s, &mut s.slab_simulation().unwrap(), &control, &mut [&mut stop], &mut |_| {})
        .expect_err("the stop flag stops the run");
    drop(folder);
    assert!(has_checkpoint(&dir));
    let resumed = run("cut", true, &[]);
    assert_eq!(resumed.continued, Continued::Resumed);
    assert_eq!(resumed.steps, full.steps);
    assert_same_folders(&full.dir, &dir);
    let json = |r: &cheerios::report::three_d::ThreeDRun| serde_json::to_string(&r.analysis).unwrap();
    assert_eq!(json(&resumed), json(&full));

    let run_files = ["bodies.csv", "surface.csv", "summary.json", "scenario.toml", "checksums.json"];
    let stamps = || run_files.map(|f| std::fs::metadata(dir.join(f)).unwrap().modified().unwrap());
    let before = stamps();
    let reused = run("cut", true, &[]);
    assert_eq!(reused.continued, Continued::Reused);
    assert_eq!(stamps(), before, "a reused run's files are not written again");
    assert_eq!((reused.steps, json(&reused)), (full.steps, json(&full)));
    assert_same_folders(&full.dir, &dir);

    let other = run("cut", true, &["run.duration=3"]);
    assert_eq!(other.continued, Continued::New);
    assert!(other.steps < full.steps);
    assert_eq!(run("cut", false, &[]).continued, Continued::New);
    assert_same_folders(&full.dir, &dir);
}
