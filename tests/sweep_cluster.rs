//! Sweeps as a plan on disk (docs/cluster.md): points run by separate `cheerios` processes in
//! a shuffled order, some twice, some concurrently, one killed (SIGKILL) and rerun, then
//! collected into a sweep.csv byte-identical to the in-process sweep's; locks of dead or
//! silent holders taken over, live ones respected; the Slurm scripts; and the sweep defects
//! of issue 10 (the same key twice, `--jobs 100000`, a changed `--set` into the same
//! `--out`, a point damaged after it finished).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// A narrow gel and a pair that decides within a few hundred steps: a point takes well under
/// a second, yet long enough to be killed while it runs.
const SCENARIO: &str = "[gel]\nwidth = 30.0\ndepth = 8.0\n[cylinders]\ncount = 2\ngap = 4.0\n\
    [friction]\nmodel = \"coulomb\"\nmu_kinetic = 0.0\n[run]\nduration = 60.0\nstop_when = \"decided\"\n\
    [output]\ninterval = 0.5\n";

const GRID: [&str; 4] = ["--grid", "cylinders.gap=2:4:2", "--grid", "friction.mu_static=0,0.001,0.002"];
const POINTS: usize = 6;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_cheerios")
}

fn cheerios(args: &[&str]) -> Output {
    Command::new(exe()).args(args).output().unwrap()
}

fn spawn(args: &[&str]) -> Child {
    Command::new(exe()).args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The point folders of a sweep folder, by index (from its manifest).
fn folders(dir: &Path) -> Vec<String> {
    let manifest = String::from_utf8(read(&dir.join("manifest.tsv"))).unwrap();
    manifest.lines().skip(2).map(|l| l.split('\t').nth(1).unwrap().to_string()).collect()
}

fn setup(dir: &Path) -> PathBuf {
    let file = dir.join("pair.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    file
}

#[test]
fn points_run_by_separate_processes_in_any_order_collect_to_the_in_process_table() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path());
    let (inproc, planned) = (tmp.path().join("inproc"), tmp.path().join("planned"));
    let mut args = vec!["sweep", s(&file), "--out", s(&inproc), "-q", "--jobs", "2"];
    args.extend(GRID);
    let o = cheerios(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));

    let mut args = vec!["sweep", s(&file), "--out", s(&planned), "--plan"];
    args.extend(GRID);
    let o = cheerios(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("6 points planned"), "{}", text(&o.stdout));
    // Planning the same sweep again changes nothing.
    let plan_before = read(&planned.join("plan.json"));
    let o = cheerios(&args);
    assert!(o.status.success() && text(&o.stdout).contains("unchanged"), "{}", text(&o.stdout));
    assert_eq!(read(&planned.join("plan.json")), plan_before);
    let names = folders(&planned);
    assert_eq!(names.len(), POINTS);
    assert_eq!(names, folders(&inproc), "the in-process sweep writes the same plan");

    // A shuffled order (fixed seed, so a failure reproduces).
    let mut order: Vec<usize> = (0..POINTS).collect();
    let mut rng = cheerios::util::SplitMix64::new(12);
    for i in (1..order.len()).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let dir = s(&planned).to_string();

    // The first point of the order is killed while it runs: its lock and its work folder
    // stay behind, and it has no result.
    let killed = order[0];
    let k = killed.to_string();
    let lock = planned.join(".work/locks").join(format!("{}.lock", names[killed]));
    // A point takes ~50 ms here: it is killed as soon as it holds its lock. Should it win the
    // race and finish first, its result is removed and it is tried again (the test needs one
    // real kill mid-run, asserted below).
    let mut killed_mid_run = false;
    for _ in 0..20 {
        let mut child = spawn(&["sweep", "--point", &k, &dir]);
        let started = Instant::now();
        while !lock.exists() && child.try_wait().unwrap().is_none() {
            assert!(started.elapsed() < Duration::from_secs(30), "point {killed} never took its lock");
            std::thread::sleep(Duration::from_micros(500));
        }
        child.kill().unwrap();
        let signalled = child.wait().unwrap().code().is_none();
        let result = planned.join(&names[killed]);
        if signalled && !result.exists() {
            killed_mid_run = true;
            break;
        }
        // Finished (or placed its result just before the signal): clear it, and again.
        let _ = std::fs::remove_dir_all(&result);
        let _ = std::fs::remove_file(&lock);
    }
    assert!(killed_mid_run, "point {killed} finished before every one of 20 kills");
    assert!(lock.exists(), "a killed process leaves its lock");
    assert!(!planned.join(&names[killed]).exists(), "a killed point has no result");
    let o = cheerios(&["sweep", "--collect", &dir]);
    assert_eq!(o.status.code(), Some(3), "collect waits for missing points");
    let stderr = text(&o.stderr);
    assert!(stderr.contains(&format!("missing  point {killed} ({})", names[killed])), "{stderr}");

    // Two points run by two processes each, started together: both exit 0, one result.
    let mut pairs = Vec::new();
    for &p in &order[1..3] {
        let k = p.to_string();
        pairs.push((p, spawn(&["sweep", "--point", &k, &dir]), spawn(&["sweep", "--point", &k, &dir])));
    }
    for (p, a, b) in pairs {
        for c in [a, b] {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "point {p}: {}", text(&o.stderr));
        }
    }
    // The rest, and the killed one again (its dead holder's lock is taken over).
    for &p in order[3..].iter().chain([&killed]) {
        let o = cheerios(&["sweep", "--point", &p.to_string(), &dir]);
        assert!(o.status.success(), "point {p}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains("finished in"), "point {p}: {}", text(&o.stdout));
    }
    // Points run again: finished already, their files untouched.
    for &p in &order[..2] {
        let record = planned.join(&names[p]).join("sweep-point.json");
        let before = (read(&record), std::fs::metadata(&record).unwrap().modified().unwrap());
        let o = cheerios(&["sweep", "--point", &p.to_string(), &dir]);
        assert!(text(&o.stdout).contains("finished already"), "{}", text(&o.stdout));
        assert_eq!((read(&record), std::fs::metadata(&record).unwrap().modified().unwrap()), before);
    }

    let o = cheerios(&["sweep", "--collect", &dir]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        text(&read(&planned.join("sweep.csv"))),
        text(&read(&inproc.join("sweep.csv"))),
        "collected and in-process tables differ"
    );
    // The trajectories too (summary.json differs: it holds wall-clock seconds).
    for name in &names {
        let f = "cylinders.csv";
        assert_eq!(read(&planned.join(name).join(f)), read(&inproc.join(name).join(f)), "{name}/{f}");
    }
    // Nothing of the machinery is left: no locks, no work folders.
    for sub in ["locks", "partial"] {
        let left: Vec<_> = std::fs::read_dir(planned.join(".work").join(sub)).unwrap().collect();
        assert!(left.is_empty(), "{sub}: {left:?}");
    }
}

/// A sweep of two points into `out` (in process), with `extra` arguments.
fn two_point_sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", s(file), "--grid", "friction.mu_static=0,0.002", "--out", s(out), "-q"];
    args.extend(extra);
    cheerios(&args)
}

#[test]
fn issue_10_sweep_defects_stay_fixed() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path());
    let f = s(&file);

    // The same key twice was run along the second axis but labelled with the first.
    let out = tmp.path().join("twice");
    let o = cheerios(&[
        "sweep",
        f,
        "--grid",
        "friction.mu_static=0,0.002",
        "--grid",
        "friction.mu_static=0.001",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--grid friction.mu_static is given twice"), "{}", text(&o.stderr));
    assert!(!out.join("plan.json").exists(), "nothing is planned for a refused grid");

    // --jobs 100000 started thousands of threads and hung; now refused at once.
    let started = Instant::now();
    let o = two_point_sweep(&file, &tmp.path().join("jobs"), &["--jobs", "100000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--jobs 100000 is more than"), "{}", text(&o.stderr));
    assert!(started.elapsed() < Duration::from_secs(10), "the refusal took {:?}", started.elapsed());

    // A changed --set into the same --out silently replaced every point; now refused, the
    // finished points untouched, and replaced only with --force.
    let out = tmp.path().join("same");
    let o = two_point_sweep(&file, &out, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let names = folders(&out);
    let cylinders = out.join(&names[0]).join("cylinders.csv");
    let before = read(&cylinders);
    let o = two_point_sweep(&file, &out, &["--set", "run.rest_speed=1e-8"]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("holds a different sweep") && stderr.contains("--set") && stderr.contains("--force"),
        "{stderr}"
    );
    assert_eq!(read(&cylinders), before, "a refused sweep changed a finished point");
    let o = two_point_sweep(&file, &out, &["--set", "run.rest_speed=1e-8", "--force"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("(2 run, 0 kept"), "{}", text(&o.stdout));
    // Back to the first settings (with --force): both points run again, as the first time.
    let o = two_point_sweep(&file, &out, &["--force"]);
    assert!(text(&o.stdout).contains("(2 run, 0 kept"), "{}", text(&o.stdout));
    assert_eq!(read(&cylinders), before);

    // A point damaged after it finished was kept as good; now collect reports it and the
    // next run of it replaces it.
    let mut damaged = before.clone();
    damaged.extend_from_slice(b"1,2,3\n");
    std::fs::write(&cylinders, &damaged).unwrap();
    let o = cheerios(&["sweep", "--collect", s(&out)]);
    assert_eq!(o.status.code(), Some(3));
    assert!(
        text(&o.stderr).contains(&format!(
            "missing  point 0 ({}): cylinders.csv changed after the point finished",
            names[0]
        )),
        "{}",
        text(&o.stderr)
    );
    let o = two_point_sweep(&file, &out, &[]);
    assert!(text(&o.stdout).contains("(1 run, 1 kept"), "{}", text(&o.stdout));
    assert_eq!(read(&cylinders), before);
}

#[test]
fn a_live_lock_is_respected_and_a_silent_one_taken_over() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path());
    let out = tmp.path().join("locks");
    let o =
        cheerios(&["sweep", s(&file), "--grid", "friction.mu_static=0,0.002", "--out", s(&out), "--plan"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let names = folders(&out);
    let locks = out.join(".work/locks");
    std::fs::create_dir_all(&locks).unwrap();
    let lock = locks.join(format!("{}.lock", names[0]));
    // A point running on another machine (its heartbeat fresh) is left to it.
    std::fs::write(&lock, "pid=1\nhost=node-elsewhere\nstarted=1\nattempt=node-elsewhere-1-1-0\n").unwrap();
    let o = cheerios(&["sweep", "--point", "0", s(&out)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("left to process 1 on node-elsewhere"), "{}", text(&o.stdout));
    assert!(!out.join(&names[0]).exists(), "a point held elsewhere was run");
    // Its heartbeat stops (the machine died): after STALE_AFTER the point is taken over.
    let old = SystemTime::now() - cheerios::sweep::STALE_AFTER - Duration::from_secs(1);
    std::fs::OpenOptions::new().write(true).open(&lock).unwrap().set_modified(old).unwrap();
    let o = cheerios(&["sweep", "--point", "0", s(&out)]);
    assert!(text(&o.stdout).contains("finished in"), "{}", text(&o.stdout));
    assert!(!lock.exists(), "the new holder removes its lock when done");
    // Bad point numbers are bad input.
    for (k, says) in [("2", "has points 0 to 1"), ("x", "K is a point index")] {
        let o = cheerios(&["sweep", "--point", k, s(&out)]);
        assert_eq!(o.status.code(), Some(2));
        assert!(text(&o.stderr).contains(says), "{}", text(&o.stderr));
    }
    let o = cheerios(&["sweep", "--point", "0", s(&tmp.path().join("nowhere"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("plan.json"), "{}", text(&o.stderr));
}

#[test]
fn slurm_scripts_run_every_point_then_collect() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path());
    let out = tmp.path().join("slurm");
    let mut args = vec!["sweep", s(&file), "--out", s(&out), "--plan"];
    args.extend(GRID);
    assert!(cheerios(&args).status.success());
    let o = cheerios(&[
        "sweep",
        "--slurm",
        s(&out),
        "--slurm-option",
        "time=00:10:00",
        "--slurm-option",
        "partition=main",
        "--throttle",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let dir = std::fs::canonicalize(&out).unwrap();
    let array = text(&read(&out.join("sweep.sbatch")));
    for line in [
        "#SBATCH --array=0-5%2\n".to_string(),
        "#SBATCH --time=00:10:00\n".into(),
        "#SBATCH --partition=main\n".into(),
        format!("#SBATCH --output={}/slurm/point-%a.out\n", dir.display()),
        format!("exec '{}' sweep --point \"$SLURM_ARRAY_TASK_ID\" '{}'\n", exe(), dir.display()),
    ] {
        assert!(array.contains(&line), "sweep.sbatch lacks {line:?}:\n{array}");
    }
    let collect = text(&read(&out.join("collect.sbatch")));
    assert!(collect.contains(&format!("sweep --collect '{}'", dir.display())), "{collect}");
    assert!(collect.contains("#SBATCH --time=00:10:00\n") && !collect.contains("--array"), "{collect}");
    assert!(out.join("slurm").is_dir(), "Slurm needs the log folder to exist");
    // Both scripts are valid bash.
    for script in ["sweep.sbatch", "collect.sbatch"] {
        let o = Command::new("bash").arg("-n").arg(out.join(script)).output().unwrap();
        assert!(o.status.success(), "{script}: {}", text(&o.stderr));
    }
    for (option, says) in [("array=0-3", "cheerios writes --array itself"), ("time=1\nx", "line break")] {
        let o = cheerios(&["sweep", "--slurm", s(&out), "--slurm-option", option]);
        assert_eq!(o.status.code(), Some(2), "{option}");
        assert!(text(&o.stderr).contains(says), "{option}: {}", text(&o.stderr));
    }
}

/// A point killed (SIGKILL) after it wrote a checkpoint resumes from it when run again, and
/// its placed files are byte-identical to those of the point run whole in-process. That it
/// resumed, not reran, is shown by a marker file left in the killed attempt's work folder:
/// only the resumed attempt (which takes that folder over) carries it into the result.
#[test]
fn a_killed_point_resumes_from_its_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path());
    let (inproc, planned) = (tmp.path().join("inproc"), tmp.path().join("planned"));
    // Checkpoints every 0.5 time units (50 steps) and a long enough run to be caught in one.
    let set = [
        "--set",
        "output.checkpoint_interval=0.5",
        "--set",
        "run.duration=400",
        "--set",
        "run.stop_when=never",
    ];
    let one_point = ["--grid", "cylinders.gap=4", "--grid", "friction.mu_static=0"];
    let mut args = vec!["sweep", s(&file), "--out", s(&inproc), "-q"];
    args.extend(set);
    args.extend(one_point);
    let o = cheerios(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let mut args = vec!["sweep", s(&file), "--out", s(&planned), "--plan"];
    args.extend(set);
    args.extend(one_point);
    assert!(cheerios(&args).status.success());
    let name = folders(&planned).remove(0);
    let partial = planned.join(".work/partial");
    let mut child = spawn(&["sweep", "--point", "0", s(&planned)]);
    let started = Instant::now();
    let attempt = loop {
        let found = std::fs::read_dir(&partial)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .find(|p| p.join("checkpoint.bin").is_file());
        if let Some(dir) = found {
            break dir;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no checkpoint within 60 s");
        std::thread::sleep(Duration::from_millis(2));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!planned.join(&name).exists(), "killed before it finished");
    std::fs::write(attempt.join("resume-marker"), "left by the killed attempt\n").unwrap();
    let o = cheerios(&["sweep", "--point", "0", s(&planned)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let placed = planned.join(&name);
    assert!(placed.join("resume-marker").is_file(), "the point ran from scratch instead of resuming");
    for f in ["cylinders.csv", "surface.csv"] {
        assert!(read(&placed.join(f)) == read(&inproc.join(&name).join(f)), "{f} differs from the whole run");
    }
}
