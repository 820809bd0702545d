//! The predicted time to contact of a run that has not coalesced, against the contact the
//! same run reaches when it goes on: `pair.toml` stopped at t = 100 (settled, gap 9.7)
//! predicts when its pair touches; the full run says when it does.

mod common;

use cheerios::compute::Outcome;
use cheerios::Scenario;

#[test]
fn predicted_contact_of_a_stopped_pair_matches_the_full_run() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario_path("pair.toml"), dir.path(), &["run.duration=100"]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["outcome"], "running");
    let predicted =
        summary["predicted_contacts"][0]["time"].as_f64().expect("a viscous pair has a prediction");
    let law = &summary["lone_law"];
    assert!(
        law["decay_length"].as_f64().unwrap() > 0.0 && law["amplitude_per_weight"].as_f64().unwrap() > 0.0
    );

    let s = Scenario::load(&common::scenario_path("pair.toml"), &[]).unwrap();
    let mut sim = s.simulation().unwrap();
    let report = sim.run(&s.run_plan(), &mut [], &mut |_| {}).unwrap();
    assert_eq!(report.outcome, Outcome::Complete);
    let actual = report.outcome_time.unwrap();
    // The prediction integrates the Fig. 2D law, whose slope on this very pair agrees with
    // the lone-profile prediction to 1.3 % (docs/analysis.md); the remaining time then agrees
    // to about that (measured: +1.3 % from t = 100). 3 % leaves room for the near-contact
    // deviation and still fails a wrong drift law (one cylinder moving: +100 %), a decay
    // length 5 % off (the time goes as exp(l/Lc): about 5 % at l/Lc ~ 1) or a missing weight.
    let ratio = (predicted - 100.0) / (actual - 100.0);
    assert!((ratio - 1.0).abs() < 0.03, "predicted contact at {predicted}, reached at {actual}");
}
