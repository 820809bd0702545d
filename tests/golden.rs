//! Golden trajectory, a regression pin (blessed from this program's own output, so it catches
//! any change, not an error; the independent checks are tests/reference.rs against LAMMPS and
//! the analytic and conservation tests): short runs of `pair.toml` and `five.toml` must write, byte for byte, the
//! run folders whose digest is committed in `tests/golden/digest.txt`. Any change to the physics
//! (or to how results are written) changes it; an intended one is recorded by blessing:
//!
//!     CHEERIOS_BLESS=1 cargo test --release --test golden
//!
//! which rewrites the digest (review and commit its diff with the change). Wall-clock fields of
//! `summary.json` and the program version are not results and are left out. The digest holds,
//! for every file of each run folder, a hash of the whole file and one per record group (each
//! output time of a CSV, each frame of `frames.xyz`, each line of the small files) with its
//! row count, so a mismatch says which file changed, from which output time on, and how it
//! reads now. The fresh run folders are kept for inspection (the message names the folder).
//! The hash is 64-bit FNV-1a, a few lines below, so no dependency is needed.
//!
//! Floating-point results are bit-identical for any thread count (`tests/determinism.rs`); on
//! another platform (another libm) the digest may need its own bless.

mod common;

use common::markers::{blessing, BLESS};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// (run name, bundled scenario, overrides): a hundred time units of each, every file written.
const RUNS: &[(&str, &str, &[&str])] = &[("pair", "pair.toml", SETS), ("five", "five.toml", SETS)];
const SETS: &[&str] =
    &["run.duration=100", "output.interval=5", "output.frames=true", "output.frame_interval=50"];

/// Fields of summary.json that are not results.
const NOT_RESULTS: &[&str] =
    &["wall_seconds", "steps_per_second", "bead_steps_per_second", "cheerios_version"];

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn digest_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/digest.txt")
}

/// A file's content as it enters the digest: summary.json without its wall-clock fields and
/// version, scenario.toml without the version, checksums.json without those two files'
/// digests, everything else as written.
fn normalised(name: &str, bytes: Vec<u8>) -> Vec<u8> {
    let version = env!("CARGO_PKG_VERSION");
    match name {
        "summary.json" => {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).expect("summary.json is JSON");
            let map = v.as_object_mut().expect("summary.json is an object");
            for k in NOT_RESULTS {
                map.remove(*k);
            }
            (serde_json::to_string_pretty(&v).unwrap() + "\n").into_bytes()
        }
        "scenario.toml" => String::from_utf8(bytes)
            .expect("scenario.toml is text")
            .replace(&format!("cheerios {version}"), "cheerios VERSION")
            .replace(&format!("cheerios_version = \"{version}\""), "cheerios_version = \"VERSION\"")
            .into_bytes(),
        // The seal digests the two files above as written: their entries are left out (the
        // files themselves are in the digest, normalised).
        "checksums.json" => {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).expect("checksums.json is JSON");
            for f in v["files"].as_array_mut().expect("checksums.json lists files") {
                if ["summary.json", "scenario.toml"].contains(&f["name"].as_str().unwrap_or_default()) {
                    f["bytes"] = serde_json::Value::Null;
                    f["fnv1a64"] = serde_json::Value::Null;
                }
            }
            (serde_json::to_string_pretty(&v).unwrap() + "\n").into_bytes()
        }
        _ => bytes,
    }
}

/// One record group of a file: a label, its lines.
struct Group {
    label: String,
    lines: Vec<String>,
}

/// Record groups: a CSV's header and each output time (first column); each frame of an XYZ
/// file; each line of anything else.
fn groups(name: &str, text: &str) -> Vec<Group> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<Group> = Vec::new();
    if name.ends_with(".csv") {
        for (i, l) in lines.iter().enumerate() {
            let label =
                if i == 0 { "header".to_string() } else { format!("t={}", l.split(',').next().unwrap()) };
            match out.last_mut() {
                Some(g) if g.label == label => g.lines.push(l.to_string()),
                _ => out.push(Group { label, lines: vec![l.to_string()] }),
            }
        }
    } else if name.ends_with(".xyz") {
        let mut i = 0;
        while i < lines.len() {
            let n: usize = lines[i].trim().parse().unwrap_or(0);
            let end = (i + n + 2).min(lines.len());
            let time = lines.get(i + 1).and_then(|c| c.split_whitespace().find(|w| w.starts_with("Time=")));
            let label = format!("frame@{}", time.unwrap_or("Time=?").trim_start_matches("Time="));
            out.push(Group { label, lines: lines[i..end].iter().map(|s| s.to_string()).collect() });
            i = end;
        }
    } else {
        for (i, l) in lines.iter().enumerate() {
            out.push(Group { label: format!("line={}", i + 1), lines: vec![l.to_string()] });
        }
    }
    out
}

/// A digest entry: (group label, rows, hash); the whole file is the group `*`.
type Entry = (String, usize, u64);

fn entries(name: &str, bytes: &[u8]) -> Vec<Entry> {
    let text = String::from_utf8_lossy(bytes);
    let gs = groups(name, &text);
    let rows = gs.iter().map(|g| g.lines.len()).sum();
    let mut out = vec![("*".to_string(), rows, fnv1a(bytes))];
    out.extend(gs.iter().map(|g| (g.label.clone(), g.lines.len(), fnv1a(g.lines.join("\n").as_bytes()))));
    out
}

fn render(digest: &BTreeMap<String, Vec<Entry>>) -> String {
    let mut s = String::from(
        "# Golden digest of short runs (tests/golden.rs): 64-bit FNV-1a of each output file of the\n\
         # run folders (`*`) and of each record group, with row counts. Regenerate after an intended\n\
         # change of the results with\n\
         #   CHEERIOS_BLESS=1 cargo test --release --test golden\n\
         # and commit the diff with the change.\n",
    );
    for (file, list) in digest {
        for (label, rows, hash) in list {
            s.push_str(&format!("{file} {label} rows={rows} fnv1a64={hash:016x}\n"));
        }
    }
    s
}

fn parse(text: &str) -> BTreeMap<String, Vec<Entry>> {
    let mut out: BTreeMap<String, Vec<Entry>> = BTreeMap::new();
    for l in text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 4, "bad digest line: {l}");
        let rows = f[2].trim_start_matches("rows=").parse().expect("rows");
        let hash = u64::from_str_radix(f[3].trim_start_matches("fnv1a64="), 16).expect("hash");
        out.entry(f[0].to_string()).or_default().push((f[1].to_string(), rows, hash));
    }
    out
}

/// What changed in one file, in words: rows, and the first group that differs with its first line now.
fn explain(file: &str, old: &[Entry], new: &[Entry], fresh: &Path) -> String {
    let name = file.rsplit('/').next().unwrap();
    let text = std::fs::read(fresh.join(file)).map(|b| normalised(name, b)).unwrap_or_default();
    let text = String::from_utf8_lossy(&text);
    let gs = groups(name, &text);
    let mut msg = format!("{file}: {} rows (golden {})", new[0].1, old[0].1);
    let first = old[1..].iter().zip(&new[1..]).position(|(a, b)| a != b);
    match first {
        Some(k) => {
            let (label, rows, _) = &new[k + 1];
            let (old_label, old_rows, _) = &old[k + 1];
            // The digest holds no text, so the old line is unknown: show the group's first line.
            let line = gs.get(k).and_then(|g| g.lines.first().cloned());
            let now =
                line.map(|l| if l.len() > 160 { format!("{}...", &l[..160]) } else { l }).unwrap_or_default();
            let golden = if (label, rows) == (old_label, old_rows) {
                String::new()
            } else {
                format!(" (golden: `{old_label}`, {old_rows} rows)")
            };
            msg.push_str(&format!(
                "; first differs at `{label}` (record group {}, {rows} rows){golden}, which now reads `{now}`",
                k + 1
            ));
            let later = old[1..].iter().zip(&new[1..]).skip(k + 1).filter(|(a, b)| a != b).count();
            msg.push_str(&format!("; {later} later groups differ too"));
        }
        None => msg.push_str("; the groups agree up to the shorter file's end"),
    }
    msg
}

#[test]
fn short_runs_match_the_golden_digest() {
    let fresh = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
    let _ = std::fs::remove_dir_all(&fresh);
    std::thread::scope(|scope| {
        for &(name, file, sets) in RUNS {
            let fresh = &fresh;
            scope.spawn(move || {
                common::run_into(&common::scenario_path(file), &fresh.join(name), sets);
            });
        }
    });
    let mut digest: BTreeMap<String, Vec<Entry>> = BTreeMap::new();
    for &(name, _, _) in RUNS {
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(fresh.join(name)).unwrap().map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files {
            let file = f.file_name().unwrap().to_string_lossy().into_owned();
            let bytes = normalised(&file, std::fs::read(&f).unwrap());
            digest.insert(format!("{name}/{file}"), entries(&file, &bytes));
        }
    }
    let rendered = render(&digest);
    if blessing() {
        std::fs::create_dir_all(digest_path().parent().unwrap()).unwrap();
        std::fs::write(digest_path(), &rendered).unwrap();
        eprintln!("{BLESS}: wrote {}", digest_path().display());
        return;
    }
    let committed = std::fs::read_to_string(digest_path()).unwrap_or_else(|_| {
        panic!(
            "no golden digest at {}: create it with\n  {BLESS}=1 cargo test --release --test golden",
            digest_path().display()
        )
    });
    let golden = parse(&committed);
    let mut problems = Vec::new();
    for file in golden.keys().chain(digest.keys()).collect::<std::collections::BTreeSet<_>>() {
        match (golden.get(file), digest.get(file)) {
            (Some(_), None) => problems.push(format!("{file}: no longer written")),
            (None, Some(_)) => problems.push(format!("{file}: a new output file, not in the digest")),
            (Some(old), Some(new)) if old != new => problems.push(explain(file, old, new, &fresh)),
            _ => {}
        }
    }
    assert!(
        problems.is_empty(),
        "the short runs of {} no longer give the golden outputs:\n  {}\n\
         The fresh run folders are in {}. If the change of results is intended (a change of the \
         physics or of the output), bless it with\n  {BLESS}=1 cargo test --release --test golden\n\
         and commit tests/golden/digest.txt with the change, saying why the results moved.",
        RUNS.iter().map(|r| r.1).collect::<Vec<_>>().join(" and "),
        problems.join("\n  "),
        fresh.display()
    );
}
