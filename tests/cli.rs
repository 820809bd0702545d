//! The command line as a user meets it: bad input is refused with exit code 2 and a message
//! naming the field (never a panic), runs are byte-for-byte reproducible, run folders are
//! never overwritten silently, and the folder holds everything needed to reproduce the run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cheerios(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cheerios"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// A short two-cylinder run on a small gel: enough steps for every stage to matter.
const SHORT: &str = r#"
[gel]
width = 40.0
depth = 12.0
[cylinders]
count = 2
gap = 4.0
[run]
duration = 20.0
[output]
interval = 2.0
frames = true
frame_interval = 10.0
"#;

#[test]
fn broken_scenarios_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    // (what is broken, file text or --set, words the message must contain)
    let cases: &[(&str, &str, &[&str], &[&str])] = &[
        ("syntax error", "[gel\nstiffness = 1", &[], &["not valid TOML", "line 1"]),
        ("unknown key", "[gel]\nstifness = 500.0", &[], &["stifness", "unknown field"]),
        ("unknown table", "[gle]\nstiffness = 500.0", &[], &["gle"]),
        ("wrong type", "[gel]\nstiffness = \"soft\"", &[], &["gel.stiffness", "invalid type"]),
        (
            "negative stiffness",
            "[gel]\nstiffness = -5.0\n[cylinders]\ncount = 1",
            &[],
            &["gel.stiffness", "> 0"],
        ),
        (
            "too soft to hold",
            "[gel]\nstiffness = 50.0\n[cylinders]\ncount = 1",
            &[],
            &["gel.stiffness", "collapse"],
        ),
        ("zero radius", "[cylinders]\ncount = 1\nradius = 0.0", &[], &["cylinders.radius", "> 0"]),
        ("nan", "[cylinders]\ncount = 1\nradius = nan", &[], &["cylinders.radius", "finite"]),
        (
            "overlapping",
            "[[cylinders.list]]\nx = 40.0\n[[cylinders.list]]\nx = 44.0",
            &[],
            &["cylinders.list[1].x", "overlap"],
        ),
        ("negative gap overlaps", "[cylinders]\ncount = 2\ngap = -1.0", &[], &["cylinders.gap", "overlap"]),
        ("outside the gel", "[[cylinders.list]]\nx = 99.0", &[], &["cylinders.list[0].x", "outside the gel"]),
        ("row wider than the gel", "[cylinders]\ncount = 9\ngap = 10.0", &[], &["cylinders.gap", "outside"]),
        (
            "unstable dt",
            "[cylinders]\ncount = 1\n[run]\ndt = 0.05",
            &[],
            &["run.dt", "stability bound", "{bound}"],
        ),
        ("unstable drag", "[cylinders]\ncount = 1\n[friction]\nzeta = 300.0", &[], &["run.dt", "zeta"]),
        // The gel-cylinder wall under a load 3e5 times the default is in the time-step bound.
        ("too heavy for dt", "[cylinders]\ncount = 1\nweight = 1e7", &[], &["run.dt", "stability bound"]),
        ("empty cylinder list", "[gel]\nstiffness = 500.0", &[], &["cylinders.count", "no cylinders"]),
        (
            "bad model name",
            "[cylinders]\ncount = 1\ncontact = \"sticky\"",
            &[],
            &["cylinders.contact", "sticky"],
        ),
        (
            "bad --set key",
            "[cylinders]\ncount = 1",
            &["--set", "gel.stifness=3"],
            &["stifness", "unknown field"],
        ),
        ("bad --set value", "[cylinders]\ncount = 1", &["--set", "run.dt=fast"], &["run.dt", "invalid type"]),
        ("--set without =", "[cylinders]\ncount = 1", &["--set", "run.dt"], &["KEY=VALUE"]),
    ];
    // The bound the message must quote, computed by the library for the same scenario at a
    // stable dt (so the test follows the bound, not a number typed in).
    let bound =
        cheerios::scenario::Scenario::from_toml_str("[cylinders]\ncount = 1", Path::new("b.toml"), None, &[])
            .unwrap()
            .simulation()
            .unwrap()
            .dt_bound();
    let bound = format!("{bound:.4}");
    for (i, (what, body, extra, words)) in cases.iter().enumerate() {
        let file = dir.path().join(format!("case{i}.toml"));
        std::fs::write(&file, body).unwrap();
        for command in ["check", "run"] {
            let mut args = vec![command, file.to_str().unwrap()];
            args.extend_from_slice(extra);
            let out_dir = dir.path().join(format!("out{i}"));
            if command == "run" {
                args.extend_from_slice(&["--out", out_dir.to_str().unwrap()]);
            }
            let o = cheerios(&args, dir.path());
            let msg = text(&o);
            assert_eq!(o.status.code(), Some(2), "{what} ({command}): exit {:?}\n{msg}", o.status.code());
            assert!(!msg.contains("panicked"), "{what}: panicked\n{msg}");
            assert!(
                msg.contains(&format!("case{i}.toml")),
                "{what}: the message does not name the file\n{msg}"
            );
            for w in *words {
                let w = if *w == "{bound}" { bound.as_str() } else { w };
                assert!(msg.contains(w), "{what}: the message lacks `{w}`\n{msg}");
            }
            assert!(!out_dir.exists(), "{what}: a run folder was made for bad input");
        }
    }
    let o = cheerios(&["check", "no/such/file.toml"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("no/such/file.toml"));
}

#[test]
fn same_scenario_twice_gives_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("short.toml");
    std::fs::write(&file, SHORT).unwrap();
    let f = file.to_str().unwrap();
    for out in ["a", "b"] {
        let o = cheerios(&["run", f, "--out", out, "--quiet"], dir.path());
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    for name in ["cylinders.csv", "surface.csv", "frames.xyz"] {
        let a = std::fs::read(dir.path().join("a").join(name)).unwrap();
        let b = std::fs::read(dir.path().join("b").join(name)).unwrap();
        assert!(!a.is_empty() && a == b, "{name} differs between two identical runs");
    }
}

#[test]
fn run_folder_is_complete_reproducible_and_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("short.toml");
    std::fs::write(&file, SHORT).unwrap();
    let f = file.to_str().unwrap();
    // Default folders: runs/<name>/, then runs/<name>-2/.
    for expected in ["runs/short", "runs/short-2"] {
        let o = cheerios(&["run", f, "--quiet"], dir.path());
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert!(dir.path().join(expected).join("summary.json").exists(), "{expected} missing");
    }
    let run = dir.path().join("runs/short");
    // An explicit existing --out is refused without --force.
    let o = cheerios(&["run", f, "--out", run.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--force"));

    // cylinders.csv: the promised columns, one row per cylinder per interval (t = 0, 2, ..., 20).
    let csv = std::fs::read_to_string(run.join("cylinders.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["t", "id", "x", "y", "angle", "vx", "vy", "omega", "fx_gel", "fy_gel", "cluster"] {
        assert!(header.split(',').any(|c| c == col), "cylinders.csv lacks {col}");
    }
    assert_eq!(csv.lines().count(), 1 + 2 * 11);
    let surface = std::fs::read_to_string(run.join("surface.csv")).unwrap();
    assert_eq!(surface.lines().next().unwrap(), "t,x,y,xi");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "finished");
    assert_eq!(summary["steps"], 2000);
    // frames.xyz: 2 frames (t = 0, 10) and the final one (t = 20), each N + 2 lines.
    let xyz = std::fs::read_to_string(run.join("frames.xyz")).unwrap();
    let n: usize = xyz.lines().next().unwrap().trim().parse().unwrap();
    assert_eq!(xyz.lines().count(), 3 * (n + 2));
    assert!(xyz.lines().nth(1).unwrap().contains("Properties=species:S:1:pos:R:3"));

    // The resolved scenario.toml alone reproduces the run, byte for byte.
    let again = dir.path().join("again");
    let o = cheerios(
        &["run", run.join("scenario.toml").to_str().unwrap(), "--out", again.to_str().unwrap(), "-q"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(
        std::fs::read(run.join("cylinders.csv")).unwrap(),
        std::fs::read(again.join("cylinders.csv")).unwrap()
    );
    let resolved = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
    for key in
        ["stiffness", "bond_length", "damping", "sigma_factor", "cutoff_factor", "zeta", "dt", "cluster_gap"]
    {
        assert!(resolved.contains(key), "the resolved scenario does not echo `{key}`");
    }
}

#[test]
fn set_overrides_reach_the_run_and_check_prints_the_resolved_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let pair = scenarios().join("pair.toml");
    let o = cheerios(
        &["check", pair.to_str().unwrap(), "--set", "gel.stiffness=500", "--set", "run.duration=300"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let resolved: toml::Table = toml::from_str(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(resolved["gel"]["stiffness"].as_float(), Some(500.0));
    assert_eq!(resolved["run"]["duration"].as_float(), Some(300.0));
    assert_eq!(resolved["cylinders"]["list"].as_array().unwrap().len(), 2);
}

/// Every bundled scenario is valid as shipped.
#[test]
fn bundled_scenarios_check() {
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let o = cheerios(&["check", path.to_str().unwrap()], dir.path());
            assert_eq!(o.status.code(), Some(0), "{}: {}", path.display(), text(&o));
            n += 1;
        }
    }
    assert!(n >= 2);
}

/// A run that goes unstable stops at once with exit code 1, naming the step, the particle and
/// the stage; what was written before stays readable, and summary.json records the failure.
#[test]
fn unstable_run_fails_cleanly_and_keeps_its_output() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fall.toml");
    // A cylinder dropped from 5000 with no drag hits the gel at Rapier's speed cap (400): dt
    // is fine for the gel under a resting cylinder (the check passes), not for this impact.
    let toml = "[gel]\nwidth = 40.0\ndepth = 12.0\n[cylinders]\ncount = 1\nheight = 5000.0\n\
                [friction]\nzeta = 0.0\n[run]\nduration = 100.0\n";
    std::fs::write(&file, toml).unwrap();
    let out = dir.path().join("out");
    let o = cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()], dir.path());
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(!msg.contains("panicked"), "{msg}");
    for w in ["unstable at step", "bead", "leap-frog", "run.dt"] {
        assert!(msg.contains(w), "the message lacks `{w}`: {msg}");
    }
    let mut rows = csv::Reader::from_path(out.join("cylinders.csv")).unwrap();
    let parsed: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert!(!parsed.is_empty(), "the t = 0 row was lost");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"].as_str().unwrap().contains("unstable"));
}

/// A frictionless cylinder placed by a pinned wall slides off the gel's edge; the run stops
/// there (exit 1) and says so, instead of letting it fall for ever.
#[test]
fn cylinder_leaving_the_gel_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("edge.toml");
    std::fs::write(
        &file,
        "[gel]\nwidth = 40.0\ndepth = 12.0\n[[cylinders.list]]\nx = 3.2\n\
         [friction]\nmodel = \"coulomb\"\nmu_static = 0.0\nmu_kinetic = 0.0\n[run]\nduration = 400.0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()], dir.path());
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("cylinder 0 left the gel"), "{msg}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
}

/// A negative value of a numeric option is read as that option's value and refused naming the
/// option (it used to be "unexpected argument '-1'", as if it were a flag).
#[test]
fn negative_option_values_are_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let (pair, single) = (scenarios().join("pair.toml"), scenarios().join("single.toml"));
    let (pair, single) = (pair.to_str().unwrap(), single.to_str().unwrap());
    for (args, option) in [
        (vec!["relax", single, "--tolerance", "-1"], "--tolerance"),
        (vec!["relax", single, "--max-steps", "-1"], "--max-steps"),
        (vec!["run", pair, "--threads", "-1"], "--threads"),
        (vec!["sweep", pair, "--grid", "cylinders.gap=4,6", "--jobs", "-1"], "--jobs"),
        (vec!["render", "none", "--max-frames", "-1"], "--max-frames"),
    ] {
        let o = cheerios(&args, dir.path());
        let err = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(option) && err.contains("-1") && !err.contains("unexpected argument"),
            "{args:?}: {err}"
        );
    }
}
