//! A corpus of bad inputs with classified outcomes (issue 17): every numeric field of the
//! resolved tiny single-cylinder scenario set to 0, -1, a string, NaN, 1e300, 1e-300 and inf,
//! every field given a wrong type, an unknown key in every table, and bad command-line option
//! values. Each case is loaded, built and stepped a few times (the library, in a thread with a
//! timeout), then classified: refused naming the field, refused naming another field,
//! accepted, panic, or hang. The table is printed (`-- --nocapture`); the test asserts no
//! panic, no hang, and that every refusal names the field given.

mod common;

use cheerios::Scenario;
use common::scenario_path;
use std::collections::BTreeMap;
use std::sync::mpsc;
use std::time::Duration;

/// The tiny gel every case starts from (milliseconds to build and step).
const TINY: [&str; 4] = ["gel.width=30", "gel.depth=8", "run.duration=3", "output.interval=0.5"];

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    RefusedNamingField,
    RefusedNamingAnother,
    Accepted,
    Panic,
    Hang,
}

/// Every dotted key of the resolved scenario with a number (or any value, `numeric` false).
fn keys(numeric: bool) -> Vec<String> {
    let set: Vec<String> = TINY.iter().map(|s| s.to_string()).collect();
    let s = Scenario::load(&scenario_path("single.toml"), &set).unwrap();
    let table: toml::Table = toml::from_str(&s.resolved().to_toml()).unwrap();
    let mut out = Vec::new();
    for (name, value) in &table {
        if let toml::Value::Table(t) = value {
            for (k, v) in t {
                let number = matches!(v, toml::Value::Float(_) | toml::Value::Integer(_));
                if !matches!(v, toml::Value::Table(_) | toml::Value::Array(_)) && (number || !numeric) {
                    out.push(format!("{name}.{k}"));
                }
            }
        }
    }
    out
}

/// Loads, builds and steps the tiny scenario with `set` last: Ok when accepted, else the message.
fn attempt(set: String) -> Result<(), String> {
    let mut sets: Vec<String> = TINY.iter().map(|s| s.to_string()).collect();
    sets.push(set);
    let s = Scenario::load(&scenario_path("single.toml"), &sets).map_err(|e| e.to_string())?;
    let mut sim = s.simulation().map_err(|e| e.to_string())?;
    for _ in 0..20 {
        sim.step().map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Whether message `m` names `key`: in full, or (a relation between two keys of one table, as
/// `mu_kinetic` must not exceed `mu_static`) by its own name beside a field of its table.
fn names(m: &str, key: &str) -> bool {
    let (table, last) = key.split_once('.').unwrap_or(("", key));
    m.contains(key) || (m.contains(&format!("field `{table}.")) && m.contains(last))
}

/// The outcome of `--set key=value` (a 20 s timeout: a case takes milliseconds).
fn classify(key: &str, value: &str) -> (Outcome, String) {
    let (tx, rx) = mpsc::channel();
    let set = format!("{key}={value}");
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| attempt(set));
        let _ = tx.send(r);
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Err(_) => (Outcome::Hang, String::new()),
        Ok(Err(_)) => (Outcome::Panic, String::new()),
        Ok(Ok(Ok(()))) => (Outcome::Accepted, String::new()),
        Ok(Ok(Err(m))) if names(&m, key) => (Outcome::RefusedNamingField, m),
        Ok(Ok(Err(m))) => (Outcome::RefusedNamingAnother, m),
    }
}

/// Bad option values through the binary: each must exit 2 naming the option.
fn option_cases() -> Vec<(String, Outcome)> {
    let file = scenario_path("single.toml");
    let file = file.to_str().unwrap();
    let cases: [(&[&str], &str); 8] = [
        (&["run", file, "--threads", "-1"], "--threads"),
        (&["run", file, "--threads", "abc"], "--threads"),
        (&["relax", file, "--tolerance", "nan"], "--tolerance"),
        (&["relax", file, "--tolerance", "-1"], "--tolerance"),
        (&["relax", file, "--max-steps", "-5"], "--max-steps"),
        (&["sweep", file, "--grid", "cylinders.radius=2,3", "--jobs", "-1"], "--jobs"),
        (&["sweep", file, "--grid", "cylinders.radius=2,3", "--jobs", "0"], "--jobs"),
        (&["render", "nowhere", "--gif", "m.gif", "--max-frames", "abc"], "--max-frames"),
    ];
    let dir = tempfile::tempdir().unwrap();
    cases
        .iter()
        .map(|(args, option)| {
            let out = common::spawn(Some(dir.path()), args);
            let err = String::from_utf8_lossy(&out.stderr);
            let outcome = match out.status.code() {
                Some(101) => Outcome::Panic,
                Some(0) => Outcome::Accepted,
                Some(_) if err.contains(option) => Outcome::RefusedNamingField,
                _ => Outcome::RefusedNamingAnother,
            };
            (format!("{}: {err}", args.join(" ")), outcome)
        })
        .collect()
}

#[test]
fn a_corpus_of_bad_inputs_is_refused_naming_the_field() {
    let mut cases: Vec<(String, String)> = Vec::new();
    for key in keys(true) {
        for value in ["0", "-1", "\"abc\"", "nan", "1e300", "1e-300", "inf", "-inf"] {
            cases.push((key.clone(), value.to_string()));
        }
    }
    for key in keys(false) {
        for value in ["true", "[1]", "{ a = 1 }"] {
            cases.push((key.clone(), value.to_string()));
        }
    }
    for table in ["gel", "cylinders", "run", "output", "friction"] {
        cases.push((format!("{table}.no_such_key"), "1".to_string()));
    }
    let mut counts: BTreeMap<Outcome, usize> = BTreeMap::new();
    let (mut bad, mut accepted) = (Vec::new(), Vec::new());
    for (key, value) in &cases {
        let (outcome, message) = classify(key, value);
        *counts.entry(outcome).or_default() += 1;
        if outcome == Outcome::Accepted {
            accepted.push(format!("{key}={value}"));
        }
        if matches!(outcome, Outcome::Panic | Outcome::Hang | Outcome::RefusedNamingAnother) {
            bad.push(format!("{key}={value}: {outcome:?}: {}", cheerios::util::cap_lines(&message)));
        }
    }
    for (what, outcome) in option_cases() {
        *counts.entry(outcome).or_default() += 1;
        if outcome != Outcome::RefusedNamingField {
            bad.push(format!("{what}: {outcome:?}"));
        }
    }
    let total: usize = counts.values().sum();
    println!("corpus of {total} bad inputs:");
    for (outcome, n) in &counts {
        println!("  {outcome:?}: {n}");
    }
    // Accepted is not wrong in itself (0 damping, -1 for a coordinate, 1e300 for a stop time).
    println!("accepted: {}", accepted.join(" "));
    for b in &bad {
        println!("  {b}");
    }
    assert!(total >= 300, "the corpus has {total} cases");
    assert!(bad.is_empty(), "{} cases misbehave:\n{}", bad.len(), bad.join("\n"));
}
