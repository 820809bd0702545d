//! Integrity (issue 17): no damaged checkpoint, foreign file, second process, link, special
//! file or out-of-range number changes a result silently or hangs. Each test runs a tiny gel
//! (single.toml, 30 x 8, a few hundred steps): seconds.

mod common;

use cheerios::io::checkpoint::read_checkpoint;
use cheerios::io::{RunFolder, StopFlag, CHECKPOINT_FILE};
use cheerios::ops::{execute, prepare_resume, RunControl};
use cheerios::pipeline::State;
use cheerios::sweep::collect::collect;
use cheerios::sweep::plan::plan;
use cheerios::sweep::{check_axes, Axis};
use cheerios::{Observation, Observer, RunError, Scenario};
use common::{bundled, scenario_path};
use std::path::Path;

const TINY: [&str; 4] = ["gel.width=30", "gel.depth=8", "run.duration=3", "output.interval=0.5"];

/// Raises the stop flag at a step (the checkpointer then writes a checkpoint and stops).
struct StopAt(u64, StopFlag);

impl Observer for StopAt {
    fn observe(&mut self, _: &Observation) -> Result<(), RunError> {
        Ok(())
    }
    fn after_step(&mut self, state: &State) -> Result<(), RunError> {
        if state.step() == self.0 {
            self.1.request(15);
        }
        Ok(())
    }
}

/// A run of the tiny single-cylinder gel (gap override `extra`), stopped at step 120 with a
/// checkpoint, in `dir`.
fn stopped_run(dir: &Path, extra: &[&str]) -> Scenario {
    let sets: Vec<&str> = TINY.iter().copied().chain(extra.iter().copied()).collect();
    let s = bundled("single.toml", &sets);
    let folder = RunFolder::create(dir, false).unwrap();
    let flag = StopFlag::new();
    let control = RunControl { stop: Some(flag.clone()), threads: Some(1) };
    let mut stop = StopAt(120, flag);
    let r = execute(&folder, &s, &mut s.simulation().unwrap(), &control, &mut [&mut stop], &mut |_| {});
    assert!(matches!(r, Err(RunError::Interrupted { .. })), "the run stops on the flag");
    assert!(dir.join(CHECKPOINT_FILE).is_file());
    s
}

/// The error of `r`, which must be one.
fn refused<T, E: ToString>(r: Result<T, E>, what: &str) -> String {
    match r {
        Ok(_) => panic!("{what} accepted"),
        Err(e) => e.to_string(),
    }
}

fn resume_error(dir: &Path) -> String {
    match prepare_resume(dir, &RunControl::default()) {
        Ok(_) => panic!("{}: resumed", dir.display()),
        Err(e) => e.to_string(),
    }
}

/// Every one of 14 single-bit flips spread over checkpoint.bin is refused (before: 11 of 14
/// resumed with exit 0); the untouched checkpoint still resumes (no false alarm).
#[test]
fn flipped_bits_of_a_checkpoint_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let path = dir.join(CHECKPOINT_FILE);
    let good = std::fs::read(&path).unwrap();
    for k in 0..14 {
        let mut bad = good.clone();
        let at = (k * (good.len() - 1)) / 13;
        bad[at] ^= 1 << (k % 8);
        std::fs::write(&path, &bad).unwrap();
        let e = resume_error(&dir);
        assert!(e.contains("checkpoint.bin"), "byte {at}: {e}");
    }
    std::fs::write(&path, &good).unwrap();
    assert!(read_checkpoint(&dir).is_ok());
    prepare_resume(&dir, &RunControl::default()).expect("the untouched checkpoint resumes");
}

/// A digit edited inside the checkpointed part of cylinders.csv, and another run's checkpoint
/// and scenario.toml copied in (gap 8 into a gap-6 folder), are refused naming the file.
#[test]
fn edited_files_and_foreign_checkpoints_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    stopped_run(&a, &["cylinders.radius=3"]);
    stopped_run(&b, &["cylinders.radius=2.5"]);
    let csv = a.join("cylinders.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let line2 = text.find('\n').unwrap() + 1;
    let digit = line2 + text[line2..].find(|c: char| c.is_ascii_digit() && c != '0').unwrap();
    let mut edited = text.clone().into_bytes();
    edited[digit] = if edited[digit] == b'9' { b'8' } else { edited[digit] + 1 };
    std::fs::write(&csv, &edited).unwrap();
    let e = resume_error(&a);
    assert!(e.contains("cylinders.csv") && e.contains("not the ones the checkpoint recorded"), "{e}");
    std::fs::write(&csv, &text).unwrap();
    for f in [CHECKPOINT_FILE, "scenario.toml"] {
        std::fs::copy(b.join(f), a.join(f)).unwrap();
    }
    let e = resume_error(&a);
    assert!(e.contains(".csv"), "{e}");
}

/// A folder being written (its RunFolder alive) refuses a second writer: `run --force`
/// (`create`) and `resume` (`prepare_resume`) both name the folder; once it is released,
/// resume works.
#[test]
fn a_folder_in_use_is_refused_to_a_second_writer() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let held = RunFolder::open(&dir).unwrap();
    let e = RunFolder::create(&dir, true).err().expect("--force into a folder in use");
    assert!(e.contains("in use") && e.contains(&dir.display().to_string()), "{e}");
    let e = resume_error(&dir);
    assert!(e.contains("in use"), "{e}");
    assert!(dir.join(CHECKPOINT_FILE).is_file(), "the refused --force removed nothing");
    drop(held);
    prepare_resume(&dir, &RunControl::default()).expect("resumes once released");
}

/// An output file replaced by a symbolic link is refused, and the link's target is untouched.
#[test]
fn output_files_are_not_written_through_links() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let outside = tmp.path().join("outside.csv");
    std::fs::copy(dir.join("surface.csv"), &outside).unwrap();
    let before = std::fs::read(&outside).unwrap();
    std::fs::remove_file(dir.join("surface.csv")).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("surface.csv")).unwrap();
    let e = resume_error(&dir);
    assert!(e.contains("surface.csv") && e.contains("symbolic link"), "{e}");
    assert_eq!(std::fs::read(&outside).unwrap(), before);
}

/// FIFOs and devices are refused at once, naming the file (before: blocked for ever).
#[test]
fn special_files_are_refused_without_reading() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("pipe.toml");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let e = refused(Scenario::load(&fifo, &[]), "a FIFO scenario");
    assert!(e.contains("pipe.toml") && e.contains("not a regular file"), "{e}");
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    std::fs::remove_file(dir.join(CHECKPOINT_FILE)).unwrap();
    std::os::unix::fs::symlink("/dev/zero", dir.join(CHECKPOINT_FILE)).unwrap();
    let e = resume_error(&dir);
    assert!(e.contains("checkpoint.bin") && e.contains("not a regular file"), "{e}");
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", dir.join("summary.json")).unwrap();
    let e = RunFolder::read_summary(&dir).unwrap_err();
    assert!(e.contains("summary.json"), "{e}");
}

/// The numbers of issue 17 that panicked, hung or misbehaved are refused, naming the field.
#[test]
fn out_of_range_numbers_are_refused_naming_the_field() {
    let cases = [
        ("output.checkpoint_wall_seconds=1e20", "output.checkpoint_wall_seconds"),
        ("gel.gravity=-1e6", "gel.gravity"),
        ("output.interval=1e300", "output.interval"),
        ("gel.relax_tolerance=1e-300", "gel.relax_tolerance"),
        ("gel.relax_max_steps=9223372036854775807", "gel.relax_max_steps"),
    ];
    for (set, field) in cases {
        let e = Scenario::load(&scenario_path("single.toml"), &[set.to_string()]).err();
        let e = e.unwrap_or_else(|| panic!("{set} accepted")).to_string();
        assert!(e.contains(field), "{set}: {e}");
    }
    let (code, _, err) = common::cheerios(&["render", "nowhere", "--gif", "m.gif", "--max-frames", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--max-frames"), "{err}");
}

/// Sweeps: identical grid values are refused at plan time; an edited manifest value, a
/// manifest folder outside the sweep folder, and an edited plan digest are refused at collect.
#[test]
fn sweep_plans_refuse_duplicates_and_edits() {
    let axis = Axis::parse("cylinders.gap=10:10.000000000001:0.0000000000001").unwrap();
    assert!(check_axes(&[axis]).unwrap_err().contains("twice"));
    assert!(check_axes(&[Axis::parse("cylinders.gap=6,6.0").unwrap()]).is_err());
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let set: Vec<String> = TINY.iter().map(|s| s.to_string()).collect();
    let axes = [Axis::parse("cylinders.radius=2,3").unwrap()];
    let planned = plan(&scenario_path("single.toml"), &set, &axes, &dir).unwrap();
    planned.write(&dir, false).unwrap();
    collect(&dir).expect("the untouched plan collects");
    let manifest = dir.join("manifest.tsv");
    let good = std::fs::read_to_string(&manifest).unwrap();
    let last = good.trim_end().rsplit('\n').next().unwrap().to_string();
    let fields: Vec<&str> = last.split('\t').collect();
    let with = |i: usize, v: &str| {
        let mut f = fields.clone();
        f[i] = v;
        f.join("\t")
    };
    let outside = format!("../elsewhere/{}", fields[1]);
    for edited_line in [with(fields.len() - 1, "7"), with(1, &outside)] {
        assert_ne!(edited_line, last);
        std::fs::write(&manifest, good.replace(&last, &edited_line)).unwrap();
        let e = refused(collect(&dir), "an edited manifest");
        assert!(e.contains("manifest.tsv"), "{e}");
    }
    std::fs::write(&manifest, &good).unwrap();
    let plan_json = dir.join("plan.json");
    let text = std::fs::read_to_string(&plan_json).unwrap();
    let digest = planned.plan.digest.clone();
    let other =
        if digest.starts_with('0') { digest.replacen('0', "1", 1) } else { format!("0{}", &digest[1..]) };
    std::fs::write(&plan_json, text.replace(&digest, &other)).unwrap();
    let e = refused(collect(&dir), "an edited plan digest");
    assert!(e.contains("plan.json") && e.contains("digest"), "{e}");
}

/// SIGTERM to `sweep --point` stops it with a checkpoint and an `interrupted` summary in its
/// work folder and exit 143 (before: killed, no message, no checkpoint); running the point
/// again resumes it to the end (all the planned steps, exit 0).
#[test]
fn a_terminated_sweep_point_resumes_from_its_checkpoint() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let mut set: Vec<String> = TINY[..2].iter().map(|s| s.to_string()).collect();
    // Long enough (a few seconds) that the signal comes mid-run.
    set.extend(["run.duration=3000".to_string(), "output.interval=50".to_string()]);
    let axes = [Axis::parse("cylinders.radius=3").unwrap()];
    plan(&scenario_path("single.toml"), &set, &axes, &dir).unwrap().write(&dir, false).unwrap();
    let dir_s = dir.to_str().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_cheerios"))
        .args(["sweep", "--point", "0", dir_s])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.join(".work").join("partial");
    let started = Instant::now();
    // Wait for the run's first output rows (its work folder holds cylinders.csv), then stop it.
    let work = loop {
        let found = std::fs::read_dir(&partial)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .find(|p| p.join("cylinders.csv").is_file());
        if let Some(w) = found {
            break w;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "the point never started");
        std::thread::sleep(Duration::from_millis(5));
    };
    std::thread::sleep(Duration::from_millis(200));
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(work.join(CHECKPOINT_FILE).is_file(), "a checkpoint is kept");
    let summary = std::fs::read_to_string(work.join("summary.json")).unwrap();
    assert!(summary.contains("\"interrupted\""), "{summary}");
    let (code, stdout, err) = common::cheerios(&["sweep", "--point", "0", dir_s]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("finished in"), "{stdout}");
    let c = collect(&dir).unwrap();
    assert_eq!(c.rows.len(), 1);
    assert_eq!(c.rows[0].status, "finished");
}

/// analysis.json is written atomically (a temporary file renamed into place): whole JSON, no
/// temporary file left, and an analysis.json that is a link is replaced, its target untouched
/// (before: written through the link, in place, torn by a full disk).
#[test]
fn analysis_json_is_written_whole_and_not_through_links() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let file = scenario_path("single.toml");
    let mut args = vec!["run", file.to_str().unwrap()];
    for s in ["gel.width=30", "gel.depth=8", "run.duration=20", "output.interval=1"] {
        args.extend(["--set", s]);
    }
    args.extend(["--out", dir.to_str().unwrap(), "-q"]);
    let (code, _, err) = common::cheerios(&args);
    assert_eq!(code, 0, "{err}");
    let target = tmp.path().join("elsewhere.json");
    std::fs::write(&target, "keep me").unwrap();
    std::os::unix::fs::symlink(&target, dir.join("analysis.json")).unwrap();
    let (code, _, err) = common::cheerios(&["analyze", dir.to_str().unwrap(), "-q"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    let meta = std::fs::symlink_metadata(dir.join("analysis.json")).unwrap();
    assert!(meta.is_file(), "analysis.json is a regular file now");
    let text = std::fs::read_to_string(dir.join("analysis.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).expect("whole JSON");
    let leftovers = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"));
    assert_eq!(leftovers.count(), 0);
}

/// File-mutation fuzz (seeded, so reproducible): 64 random byte changes, truncations and
/// extensions of checkpoint.bin are all refused (never a panic, never a resume of other
/// bytes); 24 random truncations of cylinders.csv are refused exactly when they cut into the
/// checkpointed part (a longer file is cut back to it: the same bytes are resumed).
#[test]
fn random_mutations_of_run_folder_files_never_resume_other_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let ckpt = dir.join(CHECKPOINT_FILE);
    let csv = dir.join("cylinders.csv");
    let (good, good_csv) = (std::fs::read(&ckpt).unwrap(), std::fs::read(&csv).unwrap());
    let recorded =
        read_checkpoint(&dir).unwrap().files.iter().find(|f| f.file == "cylinders.csv").unwrap().bytes;
    let mut rng = cheerios::util::SplitMix64::new(17);
    let mut below = |n: usize| (rng.next_u64() % n as u64) as usize;
    for k in 0..64 {
        let mut bad = good.clone();
        match k % 3 {
            0 => {
                let at = below(bad.len());
                bad[at] ^= 1 + below(255) as u8;
            }
            1 => bad.truncate(below(bad.len())),
            _ => bad.extend(std::iter::repeat_n(0u8, 1 + below(64))),
        }
        std::fs::write(&ckpt, &bad).unwrap();
        let e = resume_error(&dir);
        assert!(e.contains("checkpoint.bin"), "mutation {k}: {e}");
    }
    std::fs::write(&ckpt, &good).unwrap();
    for k in 0..24 {
        let len = below(good_csv.len() + 1);
        std::fs::write(&csv, &good_csv[..len]).unwrap();
        let resumed = prepare_resume(&dir, &RunControl::default()).map(|_| ());
        assert_eq!(
            resumed.is_ok(),
            len as u64 >= recorded,
            "truncation {k} to {len} of {recorded}: {resumed:?}"
        );
        if resumed.is_ok() {
            assert_eq!(
                std::fs::read(&csv).unwrap(),
                good_csv[..recorded as usize],
                "cut back to the checkpoint"
            );
        }
        std::fs::write(&csv, &good_csv).unwrap();
        std::fs::write(&ckpt, &good).unwrap();
    }
}

/// `cheerios ARGS` with a file size limit of `kib` KiB (`ulimit -f`; the program handles
/// SIGXFSZ, so a write past it fails with EFBIG as a full disk fails with ENOSPC), optionally with the
/// permission override dropped (`setpriv`, for a root test of a read-only folder).
fn limited(kib: u32, prefix: &[&str], args: &[&str]) -> (i32, String) {
    // No `trap '' XFSZ`: the program handles SIGXFSZ itself (`signals::catch_file_size_signal`).
    let script = "ulimit -f \"$0\"; exec \"$@\"";
    let out = std::process::Command::new("bash")
        .args(["-c", script, &kib.to_string()])
        .args(prefix)
        .arg(env!("CARGO_BIN_EXE_cheerios"))
        .args(args)
        .output()
        .unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The arguments of a 20-time-unit run of the tiny gel into `dir`, with `extra` overrides.
fn tiny_run_args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec!["run".to_string(), scenario_path("single.toml").display().to_string()];
    for s in ["gel.width=30", "gel.depth=8", "run.duration=20", "output.interval=1"].iter().chain(extra) {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    args.extend(["--out".to_string(), dir.display().to_string(), "-q".to_string()]);
    args
}

/// Every line of a CSV file is whole: it ends in a newline and each row has the header's
/// number of fields.
fn assert_whole_rows(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{} ends in a torn row", path.display());
    let fields = text.lines().next().unwrap().split(',').count();
    for line in text.lines() {
        assert_eq!(line.split(',').count(), fields, "{}: torn row {line:?}", path.display());
    }
}

fn temporary_files(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .count()
}

/// A write that fails (a file size limit standing in for a full disk: the same path through
/// the writers) is reported as the system says it, naming the file; surface.csv is cut back to
/// its last whole row (before: a torn row), summary.json says the run failed; a failed
/// checkpoint leaves no temporary file; `analyze` leaves no analysis.json rather than a cut
/// one; a sweep's sweep.csv names the file in its error column.
#[test]
fn write_errors_name_the_file_and_leave_whole_rows() {
    let tmp = tempfile::tempdir().unwrap();
    // 8 KiB: scenario.toml, summary.json and cylinders.csv fit, surface.csv (37 KB) does not.
    let dir = tmp.path().join("rows");
    let args = tiny_run_args(&dir, &[]);
    let (code, err) = limited(8, &[], &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("surface.csv") && err.contains("File too large"), "{err}");
    assert!(!err.contains("incomplete"), "{err}");
    assert_whole_rows(&dir.join("surface.csv"));
    assert_whole_rows(&dir.join("cylinders.csv"));
    let summary = RunFolder::read_summary(&dir).unwrap().unwrap();
    assert_eq!(summary.status, cheerios::io::RunStatus::Failed);
    assert!(summary.error.unwrap_or_default().contains("surface.csv"));
    // A checkpoint every step: checkpoint.bin (about 20 KB) is the file over 16 KiB.
    let dir = tmp.path().join("ckpt");
    let args = tiny_run_args(&dir, &["output.checkpoint_interval=1"]);
    let (code, err) = limited(16, &[], &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("checkpoint.bin") && err.contains("File too large"), "{err}");
    assert_eq!(temporary_files(&dir), 0, "no temporary checkpoint is left");
    assert_eq!(RunFolder::read_summary(&dir).unwrap().unwrap().status, cheerios::io::RunStatus::Failed);
    // analyze: analysis.json over 2 KiB.
    let dir = tmp.path().join("whole");
    let args = tiny_run_args(&dir, &[]);
    let (code, err) = limited(1 << 20, &[], &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    let (code, err) = limited(2, &[], &["analyze", dir.to_str().unwrap(), "-q"]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("analysis.json") && err.contains("File too large"), "{err}");
    assert!(!dir.join("analysis.json").exists() && temporary_files(&dir) == 0, "no cut analysis.json");
    // A sweep whose points fail: sweep.csv (small) records why, naming the file.
    let sweep = tmp.path().join("sweep");
    let mut args = tiny_run_args(&sweep, &[]);
    args[0] = "sweep".to_string();
    args.extend(["--grid".to_string(), "cylinders.radius=2,3".to_string()]);
    let (code, err) = limited(8, &[], &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_ne!(code, 0, "{err}");
    let table = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    assert!(table.contains("surface.csv: File too large"), "{table}");
}

/// A read-only run folder is reported as one (before: "that file is incomplete"). As root,
/// chmod alone does not stop a write, so the test drops the permission override with
/// `setpriv` (util-linux); without it, a root test skips this case.
#[test]
fn a_read_only_folder_is_reported_as_one() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let root = std::process::Command::new("id").arg("-u").output().unwrap().stdout == b"0\n";
    let setpriv = ["setpriv", "--inh-caps=-dac_override", "--bounding-set=-dac_override"];
    let has_setpriv = std::process::Command::new("setpriv").arg("--version").output().is_ok();
    if root && !has_setpriv {
        eprintln!("skipped: root without setpriv cannot make a folder read-only to itself");
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o555)).unwrap();
    let prefix: &[&str] = if root { &setpriv } else { &[] };
    let (code, err) = limited(1 << 20, prefix, &["resume", dir.to_str().unwrap(), "-q"]);
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("read-only") && !err.contains("incomplete"), "{err}");
    assert!(err.contains(&dir.display().to_string()), "{err}");
}

/// Starts `cheerios ARGS` with stderr captured.
fn spawn_cheerios(args: &[&str]) -> std::process::Child {
    use std::process::{Command, Stdio};
    Command::new(env!("CARGO_BIN_EXE_cheerios"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `signal` to `child` and returns its exit code and stderr.
fn signal_and_wait(child: std::process::Child, signal: &str) -> (Option<i32>, String) {
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill").args([signal, &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Waits up to a minute for `ready`.
fn wait_for(what: &str, ready: impl Fn() -> bool) {
    let started = std::time::Instant::now();
    while !ready() {
        assert!(started.elapsed() < std::time::Duration::from_secs(60), "{what}: never");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// SIGINT to `relax` stops FIRE between two steps: exit 130, a message, the folder's files
/// whole, and a summary with status `interrupted` (before: killed with no message, no folder).
#[test]
fn an_interrupted_relax_leaves_whole_files_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("relaxed");
    let file = scenario_path("single.toml");
    // A tolerance FIRE does not reach in the half second before the signal (2,000 steps/s).
    let args = ["relax", file.to_str().unwrap(), "--out", dir.to_str().unwrap(), "-q"];
    let child = spawn_cheerios(&[&args[..], &["--tolerance", "1e-14", "--max-steps", "100000000"]].concat());
    std::thread::sleep(std::time::Duration::from_millis(500));
    let (code, err) = signal_and_wait(child, "-INT");
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted by SIGINT") && err.contains("not converged"), "{err}");
    assert_whole_rows(&dir.join("surface.csv"));
    assert_whole_rows(&dir.join("cylinders.csv"));
    let summary = RunFolder::read_summary(&dir).unwrap().expect("a summary");
    assert_eq!(summary.status, cheerios::io::RunStatus::Interrupted);
    assert_eq!(summary.relax.unwrap().interrupted_by, Some(2));
    assert_eq!(temporary_files(&dir), 0);
}

/// SIGINT to `reproduce` exits 130 saying how to continue; the same command continues it:
/// the finished study (single) is reused (its files untouched), the interrupted one (pair)
/// resumed from its checkpoint (its scenario.toml not rewritten, its step count beyond the
/// first stop), and SIGTERM stops that with 143.
#[test]
fn an_interrupted_reproduce_continues_where_it_stopped() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let scenarios = scenario_path("");
    let args =
        ["reproduce", "--quick", "--out", out.to_str().unwrap(), "--scenarios", scenarios.to_str().unwrap()];
    let pair = out.join("runs").join("pair");
    let child = spawn_cheerios(&args);
    wait_for("pair.toml's first rows", || pair.join("cylinders.csv").is_file());
    std::thread::sleep(std::time::Duration::from_millis(300));
    let (code, err) = signal_and_wait(child, "-INT");
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("run the same command again"), "{err}");
    let stopped_at = |err: &str| {
        let s = RunFolder::read_summary(&pair).unwrap().unwrap_or_else(|| panic!("no summary: {err}"));
        assert_eq!(s.status, cheerios::io::RunStatus::Interrupted, "{err}");
        s.interrupted_at_step.unwrap()
    };
    let first = stopped_at(&err);
    let mtime = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let single_summary = out.join("runs").join("single").join("summary.json");
    let (single_before, pair_scenario) = (mtime(&single_summary), mtime(&pair.join("scenario.toml")));
    let size = std::fs::metadata(pair.join("cylinders.csv")).unwrap().len();
    let child = spawn_cheerios(&args);
    wait_for("the resumed pair run", || std::fs::metadata(pair.join("cylinders.csv")).unwrap().len() > size);
    let (code, err) = signal_and_wait(child, "-TERM");
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("continuing the interrupted reproduction"), "{err}");
    assert!(stopped_at(&err) > first, "pair resumed beyond step {first}");
    assert_eq!(mtime(&single_summary), single_before, "the finished study is reused");
    assert_eq!(mtime(&pair.join("scenario.toml")), pair_scenario, "pair resumed, not restarted");
}

/// A checkpoint from a build with other numerics (its identity bytes changed, the checksum
/// made to match again, as another build would have written it) is refused, saying so.
#[test]
fn a_checkpoint_from_other_numerics_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stopped_run(&dir, &[]);
    let path = dir.join(CHECKPOINT_FILE);
    let mut bytes = std::fs::read(&path).unwrap();
    let ours = cheerios::NUMERICS.as_bytes();
    let at = bytes.windows(ours.len()).position(|w| w == ours).expect("the identity is in the checkpoint");
    let other: Vec<u8> = ours.iter().map(|&b| if b == b'0' { b'1' } else { b'0' }).collect();
    bytes[at..at + ours.len()].copy_from_slice(&other);
    let body = bytes.len() - cheerios::io::format::CHECKSUM_BYTES;
    let mut h = cheerios::util::Fnv64::default();
    h.update(&bytes[..body]);
    bytes[body..].copy_from_slice(&h.value().to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let e = resume_error(&dir);
    assert!(e.contains("other numerics") && e.contains(cheerios::NUMERICS), "{e}");
}

/// SIGTERM to an in-process sweep stops its running point with a checkpoint in its work
/// folder (exit 143); the same command then finishes every point (resuming from it).
#[test]
fn a_terminated_in_process_sweep_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let file = scenario_path("single.toml");
    let mut args = vec!["sweep".to_string(), file.display().to_string()];
    for s in ["gel.width=30", "gel.depth=8", "run.duration=3000", "output.interval=50"] {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    args.extend(["--grid", "cylinders.radius=3", "--out", dir.to_str().unwrap(), "-q"].map(String::from));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let child = spawn_cheerios(&args);
    let partial = dir.join(".work").join("partial");
    let started = || {
        let entries = std::fs::read_dir(&partial).into_iter().flatten().flatten();
        entries.map(|e| e.path()).any(|p| p.join("cylinders.csv").is_file())
    };
    wait_for("the point's first rows", started);
    std::thread::sleep(std::time::Duration::from_millis(200));
    let (code, err) = signal_and_wait(child, "-TERM");
    assert_eq!(code, Some(143), "{err}");
    let checkpointed =
        std::fs::read_dir(&partial).unwrap().flatten().any(|e| e.path().join(CHECKPOINT_FILE).is_file());
    assert!(checkpointed, "the stopped point kept a checkpoint");
    let (code, _, err) = common::cheerios(&args);
    assert_eq!(code, 0, "{err}");
    let c = collect(&dir).unwrap();
    assert_eq!(c.rows.len(), 1);
    assert_eq!(c.rows[0].status, "finished");
}

/// `work` on a clone of `dir` with `file` mutated in one of three ways (a byte changed, cut,
/// zeros appended), in a thread with a timeout and panics caught: `Some(Ok(result))`,
/// `Some(Err(()))` for a refusal, `None` never (a panic or a hang fails the test).
fn mutated<R: Send + 'static>(
    bytes: &[u8],
    file: &Path,
    k: usize,
    below: &mut impl FnMut(usize) -> usize,
    work: impl FnOnce() -> Option<R> + Send + 'static,
) -> Option<R> {
    let mut bad = bytes.to_vec();
    match k % 3 {
        0 => {
            let at = below(bad.len());
            bad[at] ^= 1 + below(255) as u8;
        }
        1 => bad.truncate(below(bad.len())),
        _ => bad.extend(std::iter::repeat_n(0u8, 1 + below(64))),
    }
    std::fs::write(file, &bad).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    });
    let r = rx
        .recv_timeout(std::time::Duration::from_secs(30))
        .unwrap_or_else(|_| panic!("mutation {k}: a hang"));
    r.unwrap_or_else(|_| panic!("mutation {k} of {}: a panic", file.display()))
}

/// File fuzz of the readers (seeded): random mutations of surface.csv, cylinders.csv and
/// summary.json for `analyze` and of
/// summary.json, plan.json and manifest.tsv for `sweep --collect`: never a panic, never a hang.
/// And never a different result: the run is sealed (`checksums.json`), the sweep's points
/// are recorded (`sweep-point.json`) and its plan digested, so every mutation is refused or
/// reported (a point left out of the table and named as damaged is a right answer).
#[test]
fn random_mutations_of_results_never_panic_hang_or_pass() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let args = tiny_run_args(&run, &[]);
    let (code, _, err) = common::cheerios(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    let measure = |dir: std::path::PathBuf| {
        move || {
            cheerios::analysis::lone::analyze_run(&dir, None).ok().map(|a| serde_json::to_string(&a).unwrap())
        }
    };
    let good = measure(run.clone())().expect("the unmutated run is analysed");
    let mut rng = cheerios::util::SplitMix64::new(1717);
    let mut below = |n: usize| (rng.next_u64() % n.max(1) as u64) as usize;
    let mut silent = 0;
    for name in ["surface.csv", "cylinders.csv", "summary.json"] {
        let file = run.join(name);
        let bytes = std::fs::read(&file).unwrap();
        for k in 0..12 {
            if mutated(&bytes, &file, k, &mut below, measure(run.clone())).is_some_and(|a| a != good) {
                silent += 1;
            }
        }
        std::fs::write(&file, &bytes).unwrap();
    }
    let sweep = tmp.path().join("sweep");
    let set: Vec<String> = TINY.iter().map(|s| s.to_string()).collect();
    let axes = [Axis::parse("cylinders.radius=2,3").unwrap()];
    plan(&scenario_path("single.toml"), &set, &axes, &sweep).unwrap().write(&sweep, false).unwrap();
    let (code, _, err) = common::cheerios(&["sweep", "--point", "0", sweep.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // A collected table with a point left out and reported missing is a correct answer.
    let table = |dir: std::path::PathBuf| {
        move || {
            collect(&dir)
                .ok()
                .map(|c| (std::fs::read_to_string(dir.join("sweep.csv")).unwrap(), c.missing.len()))
        }
    };
    let good_table = table(sweep.clone())().unwrap();
    let summary = std::fs::read_dir(&sweep)
        .unwrap()
        .flatten()
        .map(|e| e.path().join("summary.json"))
        .find(|p| p.is_file());
    let mut collected_silent = 0;
    for file in [summary.unwrap(), sweep.join("plan.json"), sweep.join("manifest.tsv")] {
        let bytes = std::fs::read(&file).unwrap();
        for k in 0..12 {
            let r = mutated(&bytes, &file, k, &mut below, table(sweep.clone()));
            collected_silent += usize::from(r.is_some_and(|(t, missing)| t != good_table.0 && missing == 0));
        }
        std::fs::write(&file, &bytes).unwrap();
    }
    println!("accepted with another result: analyze {silent} of 36, collect {collected_silent} of 36");
    // The run is sealed and the sweep's results are recorded: no edit passes for a result.
    assert_eq!((silent, collected_silent), (0, 0), "edited results were read as results");
}

/// Two Ctrl-C in quick succession (0 to 8 ms apart: the second lands before, during or after
/// the checkpoint the first asks for) leave a folder that resumes: `checkpoint.bin` whole, no
/// temporary file, exit 130 (before: a second signal during the write exited at once and left
/// `.checkpoint.bin.PID.tmp` and no checkpoint, as a run younger than
/// `checkpoint_wall_seconds` has none from before).
#[test]
fn a_second_ctrl_c_right_after_the_first_leaves_a_resumable_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_path("pair.toml");
    for gap_ms in [0, 1, 2, 4, 8] {
        let dir = tmp.path().join(format!("run{gap_ms}"));
        let args = ["run", file.to_str().unwrap(), "--out", dir.to_str().unwrap(), "-q"];
        let child = spawn_cheerios(&[&args[..], &["--set", "run.duration=200"]].concat());
        // Stepping has begun once the first output rows are there.
        wait_for("the first rows", || std::fs::metadata(dir.join("surface.csv")).is_ok_and(|m| m.len() > 0));
        let pid = child.id().to_string();
        let kill =
            || assert!(std::process::Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
        kill();
        std::thread::sleep(std::time::Duration::from_millis(gap_ms));
        kill();
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "{gap_ms} ms: {err}");
        assert!(dir.join(CHECKPOINT_FILE).is_file(), "{gap_ms} ms apart: no checkpoint ({err})");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(temporary_files(&dir), 0, "{gap_ms} ms apart: a temporary file is left: {names:?}");
        let (code, _, err) = common::cheerios(&["resume", dir.to_str().unwrap(), "-q"]);
        assert_eq!(code, 0, "{gap_ms} ms apart: the folder does not resume: {err}");
    }
}

/// An interrupted `relax` leaves a checkpoint of its progress, and `cheerios resume` goes on
/// from it to the very state of the uninterrupted relaxation: the same files, byte for byte,
/// and the same FIRE report (steps, residual, energy); then the checkpoint is gone and the
/// folder sealed. (FIRE's state is deterministic: an identical end means the progress was
/// restored whole; any lost field, as its time step or velocities, changes the bits.)
#[test]
fn an_interrupted_relax_resumes_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_path("single.toml");
    // Unreachable tolerance, a step cap: about 1.3 s of FIRE on this machine, 6,000 steps.
    let relax = |dir: &Path| {
        let d = dir.to_str().unwrap().to_string();
        ["relax", file.to_str().unwrap(), "--out", &d, "-q", "--tolerance", "1e-12", "--max-steps", "6000"]
            .map(String::from)
    };
    let full = tmp.path().join("full");
    let args = relax(&full);
    let (code, _, err) = common::cheerios(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "not converged within the cap: {err}");
    let cut = tmp.path().join("cut");
    let args = relax(&cut);
    let child = spawn_cheerios(&args.iter().map(String::as_str).collect::<Vec<_>>());
    wait_for("the relaxation under way", || cut.exists());
    std::thread::sleep(std::time::Duration::from_millis(300));
    let (code, err) = signal_and_wait(child, "-INT");
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("cheerios resume"), "{err}");
    let stopped = RunFolder::read_summary(&cut).unwrap().unwrap().relax.unwrap();
    assert!(stopped.steps < 6000 && stopped.interrupted_by == Some(2), "{stopped:?}");
    let (code, _, err) = common::cheerios(&["resume", cut.to_str().unwrap(), "-q"]);
    assert_eq!(code, 1, "the resumed relaxation ends as the whole one: {err}");
    for name in ["cylinders.csv", "surface.csv", "scenario.toml"] {
        assert_eq!(std::fs::read(full.join(name)).unwrap(), std::fs::read(cut.join(name)).unwrap(), "{name}");
    }
    let (a, b) = (
        RunFolder::read_summary(&full).unwrap().unwrap().relax.unwrap(),
        RunFolder::read_summary(&cut).unwrap().unwrap().relax.unwrap(),
    );
    assert_eq!(
        (a.steps, a.residual_force.to_bits(), a.energy.to_bits(), b.interrupted_by),
        (b.steps, b.residual_force.to_bits(), b.energy.to_bits(), None)
    );
    assert!(!cut.join(CHECKPOINT_FILE).exists() && cut.join("checksums.json").is_file());
}
