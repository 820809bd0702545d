//! `cheerios reproduce --quick` end to end. It takes about 4-5 minutes on a 2-core machine,
//! beyond this suite's budget, so it is ignored here and meant for the CI script:
//! `cargo test --release --test analysis_reproduce -- --ignored`.

#[path = "analysis_common.rs"]
mod common;

/// The report folder holds REPORT.md with both tables, every figure it embeds, the movies,
/// and one sensitivity row per variant; a second run without --force is refused (exit 2).
#[test]
#[ignore = "about 4-5 minutes: run from the CI script"]
fn reproduce_quick_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let scenarios = common::scenario("");
    let args =
        ["reproduce", "--quick", "--out", out.to_str().unwrap(), "--scenarios", scenarios.to_str().unwrap()];
    let (code, _, err) = common::cheerios(&args);
    assert_eq!(code, 0, "{err}");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for heading in ["## The paper against this model", "## Sensitivity to what the paper leaves unstated"] {
        assert!(report.contains(heading), "{heading} missing");
    }
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let path = &line[line.find("](").unwrap() + 2..line.len() - 1];
        let (w, h) = common::png_size(&out.join(path));
        assert!(w >= 800 && h >= 300, "{path}: {w}x{h}");
    }
    for movie in ["pair", "arrested", "complete", "five"] {
        assert!(std::fs::metadata(out.join(format!("movies/{movie}.gif"))).unwrap().len() > 1000);
    }
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sensitivity.json")).unwrap()).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), cheerios::report::sensitivity::VARIANTS.len());
    let (code, _, _) = common::cheerios(&args);
    assert_eq!(code, 2);
}
