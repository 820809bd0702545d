//! The one test-support module of the integration tests: scenarios (from text, bundled, by
//! path), an observer that records every output interval, a run through the library, and the
//! one way a test starts the `cheerios` binary, and the comparison of two run folders byte for
//! byte (wall-clock fields aside).
#![allow(dead_code)]

pub mod markers;

use cheerios::{Observation, Observer, RunError, RunReport, Scenario, Simulation};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The path of a bundled scenario (`scenarios/NAME`; `""` for the folder).
pub fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// A JSON file of a run folder (`summary.json`, `analysis.json`), parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A scenario from TOML text, as `cheerios run` would read it.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, Path::new("test.toml"), Some("test"), &[]).expect("a valid test scenario")
}

/// A bundled scenario with overrides.
pub fn bundled(name: &str, overrides: &[&str]) -> Scenario {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(&scenario_path(name), &set).expect("a bundled scenario loads")
}

/// Records each output interval: time, cylinder x and y, gaps, cluster count.
#[derive(Default)]
pub struct Recorder {
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    pub y: Vec<Vec<f64>>,
    pub gaps: Vec<Vec<f64>>,
    pub clusters: Vec<usize>,
}

impl Observer for Recorder {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        if obs.is_output {
            self.t.push(obs.time);
            self.x.push(obs.records.iter().map(|r| r.state.pos.x).collect());
            self.y.push(obs.records.iter().map(|r| r.state.pos.y).collect());
            self.gaps.push(obs.gaps.to_vec());
            self.clusters.push(obs.cluster_count);
        }
        Ok(())
    }
}

/// Builds and runs a scenario through the library, recording every output interval.
pub fn run(s: &Scenario) -> (Simulation, Recorder, RunReport) {
    let mut sim = s.simulation().expect("the scenario builds");
    let mut rec = Recorder::default();
    let report = sim.run(&s.run_plan(), &mut [&mut rec], &mut |_| {}).expect("the run finishes");
    (sim, rec, report)
}

/// Builds and runs a scenario with no observer.
pub fn run_quietly(s: &Scenario) -> (Simulation, RunReport) {
    let mut sim = s.simulation().expect("the scenario builds");
    let report = sim.run(&s.run_plan(), &mut [], &mut |_| {}).expect("the run finishes");
    (sim, report)
}

/// The one way a test starts the program: `cheerios ARGS`, in `cwd` (else the test's own).
pub fn spawn(cwd: Option<&Path>, args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cheerios"));
    cmd.args(args);
    if let Some(dir) = cwd {
        cmd.current_dir(dir);
    }
    cmd.output().expect("the binary runs")
}

/// `cheerios ARGS`: (exit code, stdout, stderr).
pub fn cheerios(args: &[&str]) -> (i32, String, String) {
    let out = spawn(None, args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `cheerios run FILE --out DIR -q --force --set ...`; panics with stderr when it fails.
pub fn run_into(file: &Path, out: &Path, sets: &[&str]) {
    let mut args =
        vec!["run".to_string(), file.display().to_string(), "--out".into(), out.display().to_string()];
    args.push("-q".into());
    args.push("--force".into());
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = cheerios(&refs);
    assert_eq!(code, 0, "cheerios run {} failed: {err}", file.display());
}

/// Width and height of a PNG from its IHDR chunk.
pub fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).expect("the PNG exists");
    assert!(b.len() > 24 && &b[1..4] == b"PNG", "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

/// The SIMD paths a bit-for-bit test compares: every path this CPU has. A test that silently
/// compared nothing on a machine without them would pass for a broken path, so the paths this
/// machine kind must have fail the test when missing: AVX2 on every x86-64 machine (all the
/// machines this project runs on have it), and whatever `CHEERIOS_EXPECT_SIMD` lists
/// (comma-separated, e.g. `avx512`, set where the CPU is known to have it).
pub fn simd_paths_to_compare() -> Vec<cheerios::kernel::SimdPath> {
    use cheerios::kernel::SimdPath;
    let mut expected: Vec<SimdPath> = Vec::new();
    if cfg!(target_arch = "x86_64") {
        expected.push(SimdPath::Avx2);
    }
    if let Ok(list) = std::env::var("CHEERIOS_EXPECT_SIMD") {
        for name in list.split(',').filter(|s| !s.trim().is_empty()) {
            expected.push(name.parse().unwrap_or_else(|e| panic!("CHEERIOS_EXPECT_SIMD: {e}")));
        }
    }
    for p in &expected {
        assert!(
            p.is_available(),
            "this machine lacks the {p} path the test must compare (see simd_paths_to_compare)"
        );
    }
    let paths: Vec<SimdPath> = SimdPath::ALL.into_iter().filter(|p| p.is_available()).collect();
    for p in SimdPath::ALL.into_iter().filter(|p| !p.is_available()) {
        println!("note: this CPU lacks {p}; its path is not compared here");
    }
    paths
}

/// The wall-clock fields of summary.json: the only bytes a resumed run may change.
pub const WALL_FIELDS: [&str; 3] = ["wall_seconds", "steps_per_second", "bead_steps_per_second"];

/// Every file of a run folder, summary.json without its wall-clock fields (as parsed JSON).
pub fn folder_contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut bytes = std::fs::read(&path).unwrap();
        if name == "summary.json" {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            for f in WALL_FIELDS {
                v.as_object_mut().unwrap().remove(f);
            }
            bytes = serde_json::to_vec_pretty(&v).unwrap();
        }
        if name == "checksums.json" {
            // The seal digests summary.json as written, wall-clock fields included.
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            v["files"].as_array_mut().unwrap().retain(|f| f["name"] != "summary.json");
            bytes = serde_json::to_vec_pretty(&v).unwrap();
        }
        out.insert(name, bytes);
    }
    out
}

pub fn assert_same_folders(full: &Path, resumed: &Path) {
    let (a, b) = (folder_contents(full), folder_contents(resumed));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "the same files");
    for (name, bytes) in &a {
        let other = &b[name];
        if bytes != other {
            let at =
                bytes.iter().zip(other).position(|(x, y)| x != y).unwrap_or(bytes.len().min(other.len()));
            panic!(
                "{name} differs from the uninterrupted run's at byte {at} ({} vs {} bytes): {} vs {}",
                bytes.len(),
                other.len(),
                full.display(),
                resumed.display()
            );
        }
    }
}
