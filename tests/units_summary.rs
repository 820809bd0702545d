//! `[units]` in a scenario: a run also writes `summary_si.json`, its headline results converted
//! by the unit map's scales (checked here against `cheerios::units::map` of the same system and
//! the run's own summary.json); bad `[units]` are refused naming the key; a scenario without
//! `[units]` writes no such file (its other bytes: the golden test).

mod common;

use common::{cheerios, scenario_path};

/// The paper's gel (mu = 18 Pa) and 3/16-inch aluminium rods, 10 mm of gel.
const UNITS: &str =
    "\n[units]\nshear_modulus = 18.0\nthickness = 0.01\nradius = 0.0023813\ndensity = 2800.0\n";

fn scenario_with_units(dir: &std::path::Path, units: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(scenario_path("single.toml")).unwrap() + units;
    let path = dir.join("single-si.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn summary_si_holds_the_results_times_the_maps_scales() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_with_units(tmp.path(), UNITS);
    let out = tmp.path().join("run");
    let (code, _, err) = cheerios(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--set",
        "run.duration=5",
    ]);
    assert_eq!(code, 0, "{err}");
    let si: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary_si.json")).unwrap()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();

    let s = cheerios::Scenario::load(&file, &[]).unwrap();
    let m = cheerios::units::map(&s.units.as_ref().unwrap().physical(), &s.model_choice()).unwrap();
    // The map as `cheerios units` computes it for this system: 0.7938 mm per lattice unit (R = 3).
    assert!((m.length_scale - 0.0023813 / 3.0).abs() < 1e-15);
    assert_eq!(si["map"]["length_scale"].as_f64().unwrap(), m.length_scale);
    assert_eq!(si["map"]["time_scale"].as_f64().unwrap(), m.time_scale);
    let r = &si["results"];
    // Exact products of the same doubles (serde_json round-trips f64).
    assert_eq!(
        r["simulated_time_s"].as_f64().unwrap(),
        summary["simulated_time"].as_f64().unwrap() * m.time_scale
    );
    let x = summary["final_x"][0].as_f64().unwrap();
    assert_eq!(r["final_x_m"][0].as_f64().unwrap(), x * m.length_scale);
    assert_eq!(r["cylinder_radius_m"][0].as_f64().unwrap(), 3.0 * m.length_scale);
    assert_eq!(r["gel_depth_m"].as_f64().unwrap(), s.gel.depth * m.length_scale);
    // single.toml keeps K = 2000 and rho = 0.35; the map's rho for this load is ~330: not the
    // scenario's, and the file says so.
    assert_eq!(si["scenario_vs_map"]["stiffness"]["agrees"], true);
    assert_eq!(si["scenario_vs_map"]["rho"]["agrees"], false);
    assert!(!si["map"]["warnings"].as_array().unwrap().is_empty(), "a load number of ~11 is warned about");
    // The resolved scenario echoes [units] so that the folder resumes and reruns the same.
    let resolved = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(resolved.contains("[units]") && resolved.contains("shear_modulus = 18.0"), "{resolved}");
}

#[test]
fn bad_units_are_refused_naming_the_key_and_plain_scenarios_write_no_si_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_with_units(tmp.path(), &UNITS.replace("18.0", "-18.0"));
    let out = tmp.path().join("bad");
    let (code, _, err) = cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("units.shear_modulus"), "{err}");
    let file = scenario_with_units(tmp.path(), "\n[units]\nshear_modulus = 18.0\n");
    let (code, _, err) = cheerios(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("thickness"), "a missing key is named: {err}");

    let plain = tmp.path().join("plain");
    let single = scenario_path("single.toml");
    let (code, _, err) = cheerios(&[
        "run",
        single.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
        "-q",
        "--set",
        "run.duration=1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!plain.join("summary_si.json").exists());
    assert!(!std::fs::read_to_string(plain.join("scenario.toml")).unwrap().contains("[units]"));
}
