//! A sweep run by a real Slurm: `cheerios sweep --slurm DIR --submit` submits the array job and
//! its dependent collect job to the one-node cluster that `.ci/slurm-local.sh up` starts
//! (CI does; SLURM_CONF names its config), the test waits for both jobs to leave the queue,
//! and the collected sweep.csv must equal the in-process sweep's byte for byte.
//!
//! `cargo test --release --test sweep_slurm -- --ignored` (ignored by default: it needs the
//! daemons). No fake `sbatch`: without a working Slurm the test fails and says why.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const SCENARIO: &str = "[gel]\nwidth = 30.0\ndepth = 8.0\n[cylinders]\ncount = 2\ngap = 4.0\n\
    [friction]\nmodel = \"coulomb\"\nmu_kinetic = 0.0\n[run]\nduration = 60.0\nstop_when = \"decided\"\n\
    [output]\ninterval = 0.5\n";
const GRID: [&str; 4] = ["--grid", "cylinders.gap=2:4:2", "--grid", "friction.mu_static=0,0.001,0.002"];

/// Both jobs must have left the queue by then (six points of well under a second each; the
/// rest is Slurm's scheduling, a few seconds on an idle node).
const TIMEOUT: Duration = Duration::from_secs(300);

fn cheerios(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cheerios")).args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn tool(name: &str, args: &[&str]) -> String {
    match Command::new(name).args(args).output() {
        Ok(o) => text(&o.stdout) + &text(&o.stderr),
        Err(e) => format!("cannot run {name}: {e}"),
    }
}

/// What the cluster says, for a failure message.
fn diagnosis(dir: &Path) -> String {
    let mut t = format!("sinfo:\n{}\nsqueue:\n{}\n", tool("sinfo", &[]), tool("squeue", &[]));
    if let Ok(entries) = std::fs::read_dir(dir.join("slurm")) {
        for e in entries.flatten() {
            t += &format!(
                "---- {}\n{}\n",
                e.path().display(),
                std::fs::read_to_string(e.path()).unwrap_or_default()
            );
        }
    }
    t
}

#[test]
#[ignore = "needs a running Slurm: `bash .ci/slurm-local.sh up` (CI runs it)"]
fn a_slurm_array_job_runs_every_point_and_its_collect_job_writes_the_in_process_table() {
    let o = Command::new("sinfo").arg("-h").arg("-o").arg("%T").output();
    let state = o.as_ref().map(|o| text(&o.stdout) + &text(&o.stderr)).unwrap_or_else(|e| e.to_string());
    assert!(
        state.lines().any(|l| l.trim() == "idle" || l.trim() == "mixed"),
        "no idle Slurm node (sinfo: {state:?}); start one with `bash .ci/slurm-local.sh up` and export SLURM_CONF"
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("pair.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let (inproc, cluster) = (tmp.path().join("inproc"), tmp.path().join("cluster"));
    let f = file.to_str().unwrap();
    let mut args = vec!["sweep", f, "--out", inproc.to_str().unwrap(), "-q", "--jobs", "2"];
    args.extend(GRID);
    assert!(cheerios(&args).status.success());
    let mut args = vec!["sweep", f, "--out", cluster.to_str().unwrap(), "--plan"];
    args.extend(GRID);
    assert!(cheerios(&args).status.success());

    let started = Instant::now();
    let dir = cluster.to_str().unwrap();
    let o = cheerios(&["sweep", "--slurm", dir, "--slurm-option", "time=00:10:00", "--submit"]);
    assert!(o.status.success(), "--submit failed: {}\n{}", text(&o.stderr), diagnosis(&cluster));
    let stdout = text(&o.stdout);
    let ids: Vec<String> = stdout
        .lines()
        .find(|l| l.starts_with("submitted array job"))
        .map(|l| {
            l.split_whitespace().filter(|w| w.chars().all(|c| c.is_ascii_digit())).map(String::from).collect()
        })
        .unwrap_or_default();
    assert_eq!(ids.len(), 2, "no job ids in: {stdout}");
    let (array, collect) = (&ids[0], &ids[1]);
    loop {
        let queued = tool("squeue", &["-h", "-o", "%i", "-j", &format!("{array},{collect}")]);
        if queued.trim().is_empty() || queued.contains("Invalid job id") {
            break;
        }
        if started.elapsed() > TIMEOUT {
            let why = diagnosis(&cluster);
            let _ = Command::new("scancel").args([array, collect]).status();
            panic!("the jobs are still queued after {TIMEOUT:?}:\n{why}");
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    let wall = started.elapsed();
    println!("slurm: array job {array} and collect job {collect} done in {:.1} s", wall.as_secs_f64());

    // The collect job ran after the array, saw every point and exited 0.
    let job = tool("scontrol", &["show", "job", collect]);
    assert!(
        job.contains("JobState=COMPLETED") && job.contains("ExitCode=0:0"),
        "collect job:\n{job}\n{}",
        diagnosis(&cluster)
    );
    let log = std::fs::read_to_string(cluster.join("slurm").join(format!("collect-{collect}.out")))
        .unwrap_or_default();
    assert!(log.contains("collected 6 of 6 points"), "collect log:\n{log}\n{}", diagnosis(&cluster));
    for k in 0..6 {
        let log =
            std::fs::read_to_string(cluster.join("slurm").join(format!("point-{k}.out"))).unwrap_or_default();
        assert!(log.contains(&format!("point {k} (")), "task {k}'s log:\n{log}");
    }
    assert_eq!(
        std::fs::read_to_string(cluster.join("sweep.csv")).unwrap(),
        std::fs::read_to_string(inproc.join("sweep.csv")).unwrap(),
        "the table collected under Slurm differs from the in-process one"
    );
}
