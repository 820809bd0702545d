//! Reading run folders back with the types that wrote them (`output::format`): summary.json
//! reads back as the `Summary` written, and a run cut short mid-write (a kill, a full disk)
//! is measured on its complete output intervals only.

mod common;

use std::path::Path;

use cheerios::analysis::analyze;
use cheerios::io::{RunFolder, RunStatus};
use common::{run_into, scenario_path};

/// A copy of a finished run folder as a run killed mid-write leaves it: without the seal
/// (`checksums.json`, written last), so that its files may then be cut.
fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        if p.file_name().unwrap() != "checksums.json" {
            std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
        }
    }
}

/// Keeps the first `keep` lines of a text file.
fn keep_lines(path: &Path, keep: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let kept: String = text.split_inclusive('\n').take(keep).collect();
    std::fs::write(path, kept).unwrap();
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

/// The case: the last 72 rows of surface.csv lost (as a full disk leaves it). The
/// analysis must give exactly the settling depth of the run cut cleanly after its last
/// complete interval (both files), and say what it dropped; before the fix it measured the
/// partial profile (0.0068 instead of 0.032 on the 100-unit run).
#[test]
fn an_incomplete_last_surface_interval_is_dropped_not_measured() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    run_into(&scenario_path("single.toml"), &full, &["run.duration=30", "output.interval=5"]);
    let surface_lines = lines(&full.join("surface.csv"));
    let intervals = 7; // t = 0, 5, ..., 30
    let per_interval = (surface_lines - 1) / intervals;
    assert_eq!((surface_lines - 1) % intervals, 0, "whole intervals of {per_interval} rows");
    assert!(per_interval > 72, "72 rows is part of an interval ({per_interval} rows)");

    // The run cut cleanly after t = 25 in both files: what the complete intervals say.
    let clean = tmp.path().join("clean");
    copy_folder(&full, &clean);
    keep_lines(&clean.join("surface.csv"), surface_lines - per_interval);
    keep_lines(&clean.join("cylinders.csv"), lines(&full.join("cylinders.csv")) - 1);
    // The damaged one: only the last 72 rows of surface.csv gone, and a torn row for good
    // measure (the row before them cut 12 bytes short: it still parses, as wrong numbers).
    let torn = tmp.path().join("torn");
    copy_folder(&full, &torn);
    keep_lines(&torn.join("surface.csv"), surface_lines - 72);
    let text = std::fs::read_to_string(torn.join("surface.csv")).unwrap();
    std::fs::write(torn.join("surface.csv"), &text[..text.len() - 12]).unwrap();

    let (a_clean, a_torn, a_full) =
        (analyze(&clean, None).unwrap(), analyze(&torn, None).unwrap(), analyze(&full, None).unwrap());
    assert_eq!(a_clean.final_time, 25.0);
    assert_eq!(a_torn.final_time, 25.0, "measured at the last time complete in both files");
    assert_eq!(
        a_torn.settling[0].settling_depth.to_bits(),
        a_clean.settling[0].settling_depth.to_bits(),
        "the same depth as the complete intervals give"
    );
    assert_eq!(
        a_torn.reference.profile.fit.decay_length.to_bits(),
        a_clean.reference.profile.fit.decay_length.to_bits()
    );
    let notes = a_torn.notes.join("\n");
    assert!(notes.contains("surface.csv: torn last row (no end of line) dropped"), "{notes}");
    assert!(notes.contains("incomplete last output interval t = 30"), "{notes}");
    assert!(notes.contains("cylinders.csv: 1 output interval(s) after t = 25 dropped"), "{notes}");
    assert!(
        a_full.notes.iter().all(|n| !n.contains("dropped")),
        "a whole run drops nothing: {:?}",
        a_full.notes
    );
    // The whole run's depth is of t = 30: reading the damaged file must not have measured
    // anything of that interval (the settling is still going on, so the depths differ).
    assert_ne!(a_full.settling[0].settling_depth, a_torn.settling[0].settling_depth);
}

/// summary.json reads back typed, as written (the run report included), and its status is
/// the enum the writers use.
#[test]
fn summary_json_reads_back_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(&scenario_path("pair.toml"), &dir, &["run.duration=2"]);
    let summary = RunFolder::read_summary(&dir).unwrap().expect("a summary");
    assert_eq!(summary.status, RunStatus::Finished);
    let report = summary.report.as_ref().expect("a finished run's report");
    assert_eq!(report.steps, 200);
    assert_eq!(summary.cylinders.len(), 2);
    // Written again from the typed value, it is the same text: no field is lost or renamed.
    let again = serde_json::to_string_pretty(&summary).unwrap() + "\n";
    assert_eq!(again, std::fs::read_to_string(dir.join("summary.json")).unwrap());
    std::fs::write(dir.join("summary.json"), "{\"status\": \"finished\"").unwrap();
    let err = RunFolder::read_summary(&dir).unwrap_err();
    assert!(err.contains("summary.json") && err.contains("not a cheerios summary"), "{err}");
}

/// frames.xyz cut short (mid-line, or between lines of a frame) yields the whole frames before
/// the cut and says it dropped the last; a whole file drops nothing.
#[test]
fn a_frame_cut_short_is_dropped_with_a_note() {
    use cheerios::analysis::frames::FrameReader;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(
        &scenario_path("pair.toml"),
        &dir,
        &["run.duration=2", "output.frames=true", "output.frame_interval=1"],
    );
    let path = dir.join("frames.xyz");
    let count = |path: &Path| {
        let mut r = FrameReader::open(path).unwrap();
        let mut times = Vec::new();
        while let Some(f) = r.next_frame(true).unwrap() {
            times.push(f.time);
        }
        (times, r.dropped().map(String::from))
    };
    let (whole, none) = count(&path);
    assert_eq!(whole, [0.0, 1.0, 2.0]);
    assert_eq!(none, None);
    let len = std::fs::metadata(&path).unwrap().len();
    for cut in [7, 5000] {
        let copy = tmp.path().join(format!("cut{cut}.xyz"));
        std::fs::copy(&path, &copy).unwrap();
        std::fs::OpenOptions::new().write(true).open(&copy).unwrap().set_len(len - cut).unwrap();
        let (times, dropped) = count(&copy);
        assert_eq!(times, [0.0, 1.0], "cut {cut} bytes short");
        assert!(dropped.is_some_and(|d| d.contains("last frame is incomplete")));
    }
}

/// The trajectory estimate `run` warns with is the size of the file it writes: within 10 %
/// (the per-line constant is an average over the digits of the floats; the frame headers are
/// not counted), and over the warning size only for a trajectory that is.
#[test]
fn the_trajectory_estimate_is_the_written_size() {
    let sets =
        ["run.duration=20", "run.stop_when=\"never\"", "output.frames=true", "output.frame_interval=5"];
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("frames");
    run_into(&scenario_path("pair.toml"), &run, &sets);
    let owned: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = cheerios::Scenario::load(&scenario_path("pair.toml"), &owned).unwrap();
    let e = s.trajectory_estimate().expect("frames are on");
    assert_eq!(e.frames, 5.0);
    let written = std::fs::metadata(run.join("frames.xyz")).unwrap().len() as f64;
    assert!((e.bytes / written - 1.0).abs() < 0.1, "estimated {} B, wrote {written} B", e.bytes);
    assert!(s.trajectory_warning().is_none(), "{written} B is no reason to warn");
    // The same gel every 0.01 for its default 3000: ~300k frames, some 200 GB.
    let big = cheerios::Scenario::load(
        &scenario_path("pair.toml"),
        &["output.frames=true".into(), "output.frame_interval=0.01".into()],
    )
    .unwrap();
    let warning = big.trajectory_warning().expect("a 200 GB trajectory warns");
    assert!(warning.contains("output.frame_interval="), "{warning}");
    let none = cheerios::Scenario::load(&scenario_path("pair.toml"), &[]).unwrap();
    assert!(none.trajectory_estimate().is_none(), "no frames, no estimate");
}

/// `frames.gsd` weighs what its estimate says (within 2 %: the estimate counts every chunk's
/// bytes, so what is left is rounding of the name list), a seventh of `frames.xyz` for the same
/// frames, and its surface-only variant a small part of that; a second frame cadence is
/// refused, naming the key.
#[test]
fn gsd_frames_are_their_estimated_size_and_share_the_frame_cadence() {
    let sets = [
        "run.duration=20",
        "run.stop_when=\"never\"",
        "output.gsd=true",
        "output.gsd_interval=5",
        "output.frames=true",
        "output.frame_interval=5",
    ];
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("all");
    run_into(&scenario_path("pair.toml"), &run, &sets);
    let owned: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = cheerios::Scenario::load(&scenario_path("pair.toml"), &owned).unwrap();
    let e = s.gsd_estimate().expect("gsd frames are on");
    let gsd = std::fs::metadata(run.join("frames.gsd")).unwrap().len() as f64;
    let xyz = std::fs::metadata(run.join("frames.xyz")).unwrap().len() as f64;
    assert!((e.bytes / gsd - 1.0).abs() < 0.02, "estimated {} B, wrote {gsd} B", e.bytes);
    assert!(gsd < xyz / 5.0, "GSD {gsd} B against extxyz {xyz} B");

    let surface = dir.path().join("surface");
    let mut sets_surface = sets[..4].to_vec();
    sets_surface.push("output.gsd_particles=\"surface\"");
    run_into(&scenario_path("pair.toml"), &surface, &sets_surface);
    let small = std::fs::metadata(surface.join("frames.gsd")).unwrap().len() as f64;
    assert!(small < gsd / 10.0, "surface only: {small} B against {gsd} B");

    let clash: Vec<String> =
        ["output.gsd=true", "output.gsd_interval=5", "output.frames=true", "output.frame_interval=3"]
            .map(String::from)
            .to_vec();
    let err = cheerios::Scenario::load(&scenario_path("pair.toml"), &clash).expect_err("two cadences");
    assert!(err.to_string().contains("output.gsd_interval"), "{err}");
    let bad = ["output.gsd=true".to_string(), "output.gsd_particles=\"some\"".to_string()];
    let err = cheerios::Scenario::load(&scenario_path("pair.toml"), &bad).expect_err("an unknown choice");
    assert!(err.to_string().contains("gsd_particles"), "{err}");
}

/// A file of an ended run edited afterwards is refused by `analyze` and by the frame reader,
/// naming the file, whichever file it is; the unedited run and an edited run whose seal was
/// removed on purpose are read (the seal guards against accidents, not against its owner).
#[test]
fn an_edited_file_of_a_sealed_run_is_refused_naming_it() {
    use cheerios::analysis::frames::FrameReader;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(
        &scenario_path("single.toml"),
        &dir,
        &["run.duration=10", "output.frames=true", "output.frame_interval=5"],
    );
    let good = analyze(&dir, None).expect("the run as it ended is analysed");
    for name in ["surface.csv", "cylinders.csv", "summary.json", "scenario.toml", "frames.xyz"] {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap();
        // One digit changed near the end: still a file of the right shape, other numbers.
        let mut edited = bytes.clone();
        let at = edited.iter().rposition(|b| b.is_ascii_digit() && *b != b'9').unwrap();
        edited[at] += 1;
        std::fs::write(&path, &edited).unwrap();
        let err = if name == "frames.xyz" {
            FrameReader::open(&path).map(|_| ()).expect_err("an edited trajectory is refused").to_string()
        } else {
            analyze(&dir, None).map(|_| ()).expect_err("an edited run is refused").to_string()
        };
        assert!(err.contains(name) && err.contains("changed after the run ended"), "{name}: {err}");
        std::fs::write(&path, &bytes).unwrap();
    }
    assert_eq!(analyze(&dir, None).unwrap().final_time, good.final_time);
    let surface = dir.join("surface.csv");
    let text = std::fs::read_to_string(&surface).unwrap();
    // `0,` to `0.0,` in the first data row: other bytes, the same numbers.
    let edited = text.replacen("\n0,", "\n0.0,", 1);
    assert_ne!(edited, text, "the edit changes the file");
    std::fs::write(&surface, edited).unwrap();
    assert!(analyze(&dir, None).is_err(), "the sealed folder refuses the edit");
    std::fs::remove_file(dir.join("checksums.json")).unwrap();
    assert!(analyze(&dir, None).is_ok(), "without its seal an edited folder reads as it is");
}
