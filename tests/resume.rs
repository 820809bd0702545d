//! Checkpoints and bitwise resume: a run stopped anywhere (a signal, SIGKILL, an observer)
//! and resumed with `cheerios resume` (or `ops::resume_run`) leaves every output file with
//! the bytes of the uninterrupted run; summary.json differs only in its wall-clock fields.
//! Also: SIGINT/SIGTERM give exit 130/143, an `interrupted` summary and a resumable
//! checkpoint; a resume refuses a folder that changed since its checkpoint.

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cheerios::io::{has_checkpoint, RunFolder, RunStatus, StopFlag, Summary};
use cheerios::ops::{execute, resume_run, RunControl};
use cheerios::pipeline::State;
use cheerios::{Observation, Observer, RunError};
use common::{assert_same_folders, bundled, scenario_path};

/// Raises the stop flag after step `at` (the checkpointer sees it after the next step).
struct StopAt {
    at: u64,
    flag: StopFlag,
}

impl Observer for StopAt {
    fn observe(&mut self, _: &Observation) -> Result<(), RunError> {
        Ok(())
    }
    fn after_step(&mut self, state: &State) -> Result<(), RunError> {
        if state.step() == self.at {
            self.flag.request(15);
        }
        Ok(())
    }
}

/// In-process: each bundled physics (Rapier contacts; periodic walls with Coulomb static
/// friction and a release time; soft contact) stopped at steps that are and are not output
/// times (step 300 is one: its rows are not yet written when the checkpoint is taken), then
/// resumed, and stopped and resumed again, gives the uninterrupted run's bytes.
#[test]
fn stopped_and_resumed_runs_match_the_uninterrupted_run_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&str, &[&str], &[u64]); 3] = [
        (
            "pair.toml",
            &[
                "run.duration=12",
                "output.frames=true",
                "output.frame_interval=3",
                "output.gsd=true",
                "output.gsd_interval=3",
            ],
            &[299, 352, 799],
        ),
        ("complete.toml", &["run.duration=6", "output.interval=0.5"], &[120, 433]),
        ("reference-lammps.toml", &["run.duration=5"], &[200]),
    ];
    for (name, sets, stops) in cases {
        let s = bundled(name, sets);
        let full = tmp.path().join(format!("{name}-full"));
        let folder = RunFolder::create(&full, false).unwrap();
        execute(&folder, &s, &mut s.simulation().unwrap(), &RunControl::default(), &mut [], &mut |_| {})
            .expect("the full run finishes");
        assert!(!has_checkpoint(&full), "a finished run keeps no checkpoint");

        let cut = tmp.path().join(format!("{name}-cut"));
        let folder = RunFolder::create(&cut, false).unwrap();
        let flag = StopFlag::new();
        let control = RunControl { stop: Some(flag.clone()), threads: None };
        let mut stop = StopAt { at: stops[0], flag: flag.clone() };
        let err = execute(&folder, &s, &mut s.simulation().unwrap(), &control, &mut [&mut stop], &mut |_| {})
            .expect_err("the stop flag stops the run");
        assert!(
            matches!(err, RunError::Interrupted { step, signal: 15, .. } if step == stops[0] + 1),
            "{err}"
        );
        assert_eq!(err.exit_code(), 143);
        let summary = RunFolder::read_summary(&cut).unwrap().expect("an interrupted run writes its summary");
        assert_eq!(summary.status, RunStatus::Interrupted);
        assert!(has_checkpoint(&cut));
        // The folder's writer lets go of its lock (`io::lock`): a resume is a second writer.
        drop(folder);
        // Resume and stop again at the later steps, then run to the end.
        for &at in &stops[1..] {
            let flag = StopFlag::new();
            let control = RunControl { stop: Some(flag.clone()), threads: Some(1) };
            let mut stop = StopAt { at, flag };
            let err = resume_run(&cut, &control, &mut [&mut stop], &mut |_| {}).expect_err("stopped again");
            assert!(matches!(err, RunError::Interrupted { step, .. } if step == at + 1), "{name}: {err}");
        }
        let report =
            resume_run(&cut, &RunControl::default(), &mut [], &mut |_| {}).expect("the resumed run ends");
        let whole: Summary = RunFolder::read_summary(&full).unwrap().unwrap();
        assert_eq!(
            report.steps,
            whole.report.as_ref().unwrap().steps,
            "{name}: steps count from the run's start"
        );
        assert!(!has_checkpoint(&cut));
        assert_same_folders(&full, &cut);
    }
}

fn spawn_run(out: &Path, sets: &[&str]) -> Child {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cheerios"));
    cmd.args(["run", scenario_path("pair.toml").to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    cmd.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("the binary starts")
}

fn spawn_resume(dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_cheerios"))
        .args(["resume", dir.to_str().unwrap(), "-q"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Waits until `dir` holds a checkpoint (the run is inside its loop, the handlers are in
/// place) or the child ends; true when a checkpoint is there.
fn wait_for_checkpoint(child: &mut Child, dir: &Path) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if has_checkpoint(dir) {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("no checkpoint in {} after 120 s", dir.display());
}

const PROCESS_RUN: [&str; 7] = [
    "run.duration=200",
    "output.frames=true",
    "output.frame_interval=10",
    // frames.gsd rewrites its index and header at each frame: a kill inside one is resumed too.
    "output.gsd=true",
    "output.gsd_interval=10",
    // Often, so that a kill finds one recent; the wall-clock checkpoints (every 0.05 s here)
    // land at whatever step the clock says, which is what a long run does.
    "output.checkpoint_interval=0.5",
    "output.checkpoint_wall_seconds=0.05",
];

/// The binary killed with SIGKILL at several random moments (each kill after the run or the
/// resume has checkpointed at least once, so anywhere in a step, a row or a checkpoint's own
/// write), resumed after each, ends with the uninterrupted run's bytes in every file.
#[test]
fn sigkill_at_random_steps_then_resume_gives_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    let mut child = spawn_run(&full, &PROCESS_RUN);
    assert!(child.wait().unwrap().success());

    let seed = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos() as u64;
    eprintln!("kill times drawn with seed {seed}");
    let mut rng = cheerios::util::SplitMix64::new(seed);
    let cut = tmp.path().join("cut");
    let mut child = spawn_run(&cut, &PROCESS_RUN);
    let mut kills = 0;
    for _ in 0..4 {
        if !wait_for_checkpoint(&mut child, &cut) {
            break;
        }
        std::thread::sleep(Duration::from_millis(50 + (rng.next_f64() * 400.0) as u64));
        if child.try_wait().unwrap().is_some() {
            break;
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        kills += 1;
        child = spawn_resume(&cut);
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "the last resume finishes: {}", String::from_utf8_lossy(&out.stderr));
    assert!(kills >= 2, "at least two kills landed inside the run (got {kills}); the run is too short");
    assert_same_folders(&full, &cut);
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(ok.success());
}

/// SIGINT: exit 130, summary.json `interrupted` naming the signal and the step, a checkpoint
/// that `cheerios resume` continues to the uninterrupted run's bytes. SIGTERM: exit 143.
#[test]
fn sigint_and_sigterm_stop_with_a_checkpoint_and_their_exit_status() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    assert!(spawn_run(&full, &PROCESS_RUN).wait().unwrap().success());
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tmp.path().join(name);
        let mut child = spawn_run(&dir, &PROCESS_RUN);
        assert!(wait_for_checkpoint(&mut child, &dir), "the run checkpoints before it ends");
        signal(&child, name);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "SIG{name}: {stderr}");
        assert!(stderr.contains("cheerios resume"), "the message says how to continue: {stderr}");
        let summary = RunFolder::read_summary(&dir).unwrap().expect("summary.json written");
        assert_eq!(summary.status, RunStatus::Interrupted);
        let step = summary.interrupted_at_step.expect("the step it stopped at");
        assert!(summary.error.as_deref().unwrap().contains(&format!("SIG{name} at step {step}")));
        assert!(has_checkpoint(&dir));
        let out = spawn_resume(&dir).wait_with_output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert_same_folders(&full, &dir);
    }
}

/// A resume refuses (exit 2, the file named) a folder without a checkpoint, one whose
/// scenario.toml was edited, and one whose output file is shorter than the checkpoint says.
#[test]
fn resume_refuses_a_folder_that_does_not_match_its_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let s = bundled("pair.toml", &["run.duration=3"]);
    let make = |name: &str| {
        let dir = tmp.path().join(name);
        let flag = StopFlag::new();
        let control = RunControl { stop: Some(flag.clone()), threads: None };
        let mut stop = StopAt { at: 150, flag };
        let folder = RunFolder::create(&dir, false).unwrap();
        execute(&folder, &s, &mut s.simulation().unwrap(), &control, &mut [&mut stop], &mut |_| {})
            .unwrap_err();
        dir
    };
    let resume = |dir: &Path| common::cheerios(&["resume", dir.to_str().unwrap(), "-q"]);

    let none = tmp.path().join("none");
    std::fs::create_dir(&none).unwrap();
    let (code, _, err) = resume(&none);
    assert_eq!(code, 2);
    assert!(err.contains("checkpoint.bin") && err.contains("no checkpoint"), "{err}");

    let edited = make("edited");
    let toml = edited.join("scenario.toml");
    let text = std::fs::read_to_string(&toml).unwrap().replace("stiffness = 2000.0", "stiffness = 2001.0");
    std::fs::write(&toml, text).unwrap();
    let (code, _, err) = resume(&edited);
    assert_eq!(code, 2);
    assert!(err.contains("scenario.toml") && err.contains("changed since the checkpoint"), "{err}");

    let shortened = make("shortened");
    let csv = shortened.join("surface.csv");
    let len = std::fs::metadata(&csv).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&csv).unwrap().set_len(len - 10).unwrap();
    let (code, _, err) = resume(&shortened);
    assert_eq!(code, 2);
    assert!(err.contains("surface.csv") && err.contains("fewer than"), "{err}");
}

/// `run --force` empties the run folder it replaces: the old analysis and figures go too.
#[test]
fn force_clears_the_whole_run_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    common::run_into(&scenario_path("single.toml"), &dir, &["run.duration=1"]);
    std::fs::write(dir.join("analysis.json"), "{}").unwrap();
    std::fs::create_dir(dir.join("figures")).unwrap();
    std::fs::write(dir.join("figures").join("profile.png"), "old").unwrap();
    common::run_into(&scenario_path("single.toml"), &dir, &["run.duration=1"]);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["checksums.json", "cylinders.csv", "scenario.toml", "summary.json", "surface.csv"]);
    // A folder that is not a run folder is never emptied.
    let other = tmp.path().join("notes");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("thesis.tex"), "precious").unwrap();
    let (code, _, err) = common::cheerios(&[
        "run",
        scenario_path("single.toml").to_str().unwrap(),
        "--out",
        other.to_str().unwrap(),
        "--force",
        "-q",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a run folder"), "{err}");
    assert!(other.join("thesis.tex").is_file());
}
