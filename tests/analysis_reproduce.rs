//! `cheerios reproduce --quick` end to end, the 3D section included. It takes about 4-5 minutes on a 2-core machine,
//! beyond this suite's budget, so it is ignored here and meant for the CI script:
//! `cargo test --release --test analysis_reproduce -- --ignored`.
//!
//! The reproduction runs in-process (the library call `cheerios reproduce` makes), so the test
//! holds the `Reproduction` and checks that REPORT.md is computed from it: every number of the
//! paper-against-model table is a number of the data at the precision printed, and the same
//! report rendered from altered data says the altered things.

mod common;

use cheerios::report::markdown::report;
use cheerios::report::sensitivity::VARIANTS;
use cheerios::report::studies::{reproduce, Reproduction};
use cheerios::report::{report_data, write_report, ReproduceOptions};

/// Every number of a JSON value (strings are not read: a number printed in a sentence must
/// come from a number of the data).
fn numbers(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(n) => out.extend(n.as_f64()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
        serde_json::Value::Object(m) => m.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// The numbers printed in a piece of text, each with half a unit of its last printed digit:
/// "10.10" -> (10.1, 0.005), "7.54e-4" -> (7.54e-4, 5e-7), "+39.7" -> (39.7, 0.05); a '-'
/// between two digits ("10.05-10.35") separates two numbers.
fn printed_numbers(text: &str) -> Vec<(f64, f64)> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let signed = (c[i] == '-' || c[i] == '+')
            && i + 1 < c.len()
            && c[i + 1].is_ascii_digit()
            && (i == 0 || !c[i - 1].is_ascii_alphanumeric());
        if !(c[i].is_ascii_digit() || signed)
            || (i > 0 && (c[i - 1].is_ascii_alphabetic() || c[i - 1] == '^'))
        {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < c.len() && c[i].is_ascii_digit() {
            i += 1;
        }
        let mut decimals = 0i32;
        if i + 1 < c.len() && c[i] == '.' && c[i + 1].is_ascii_digit() {
            i += 1;
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
                decimals += 1;
            }
        }
        let mantissa_end = i;
        let mut exponent = 0i32;
        if i + 1 < c.len() && c[i] == 'e' && (c[i + 1] == '-' || c[i + 1].is_ascii_digit()) {
            let e_start = i + 1;
            i += 2;
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
            }
            exponent = c[e_start..i].iter().collect::<String>().parse().unwrap();
        }
        let mantissa: f64 = c[start..mantissa_end].iter().collect::<String>().parse().unwrap();
        out.push((mantissa * 10f64.powi(exponent), 0.5 * 10f64.powi(exponent - decimals)));
    }
    out
}

/// The target of every markdown image link `![caption](path)` in `text`.
fn image_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("![") {
        rest = &rest[at + 2..];
        let Some(close) = rest.find("](") else { break };
        let target = &rest[close + 2..];
        let Some(end) = target.find(')') else { break };
        out.push(target[..end].to_string());
        rest = &target[end..];
    }
    out
}

#[test]
fn image_links_are_found_anywhere_in_a_line() {
    let text = "a ![one](figures/a.png) b ![two (x)](movies/b.gif)\n![three](c.png)\n[not](d.png)";
    assert_eq!(image_links(text), ["figures/a.png", "movies/b.gif", "c.png"]);
}

/// The third column (this model) of every row of the paper-against-model table.
fn model_column(report: &str) -> Vec<String> {
    let table = report.split("## The paper against this model").nth(1).expect("the table");
    table
        .lines()
        .skip_while(|l| !l.starts_with("|---"))
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').nth(3).expect("a model column").trim().to_string())
        .collect()
}

fn assert_report_computed_from(r: &Reproduction, text: &str) {
    let mut data = Vec::new();
    numbers(&report_data(r), &mut data);
    let cells = model_column(text);
    assert!(cells.len() >= 10, "{} rows in the table", cells.len());
    for cell in &cells {
        for (x, half) in printed_numbers(cell) {
            let found = data.iter().any(|v| (v - x).abs() <= half * (1.0 + 1e-9) + 1e-12 * x.abs());
            assert!(found, "{x} (printed in \"{cell}\") is no number of the reproduction's data");
        }
    }
}

/// The 3D section: every number printed in it is a number of reproduction.json's `three_d`
/// (at the precision printed), and its verdicts are the data's: the law named has the smaller
/// residual sum and is the analysis's `better`, "holds" is the pair analysis's `holds`, the
/// rafts' outcomes are their summaries'.
fn assert_three_d_section(r: &Reproduction, text: &str, data: &serde_json::Value) {
    let section = text.split("## Beyond the paper: three dimensions").nth(1).expect("the 3D section");
    let three_d = &data["reproduction"]["three_d"];
    let mut values = Vec::new();
    numbers(three_d, &mut values);
    for line in section.lines() {
        for (x, half) in printed_numbers(line) {
            let found = values.iter().any(|v| (v - x).abs() <= half * (1.0 + 1e-9) + 1e-12 * x.abs());
            assert!(found, "{x} (printed in \"{line}\") is no number of reproduction.json's three_d");
        }
    }
    let t = &r.three_d;
    let radial = t.sphere.analysis.radial.as_ref().expect("the lone sphere's profile");
    let named = if section.contains("follows the exponential") { "exponential" } else { "bessel_k0" };
    assert!(section.contains("follows the K0 law") || named == "exponential", "{section}");
    assert_eq!(named, radial.better, "{section}");
    let (e, k) = (radial.exponential.residual_sum, radial.bessel_k0.residual_sum);
    assert_eq!(named == "exponential", e <= k, "exponential {e} against K0 {k}: {section}");
    let dent = t.findings.dent.as_ref().unwrap();
    assert_eq!(three_d["findings"]["dent"]["exponential"][0].as_f64(), Some(radial.exponential.length));
    if dent.shifted_windows > 0 {
        let all = section.contains(&format!("in all {} windows", dent.shifted_windows));
        assert_eq!(all, dent.shifted_agreeing == dent.shifted_windows, "{section}");
    }
    let pair = t.pair.analysis.pair.as_ref().and_then(|p| p.coalescence.as_ref()).expect("the pair's law");
    assert_eq!(section.contains("The 2D law **holds**"), pair.holds, "{section}");
    assert_eq!(section.contains("The 2D law **does not hold**"), !pair.holds, "{section}");
    let rods = t.rods.analysis.rods.as_ref().expect("the rods' series");
    // The rod alone is the reference: the neighbour's predicted push and the measured shift
    // agree in sign (a sign error between bodies.csv's ty_field and rod_dent::push fails it).
    let alone = rods.alone.as_ref().expect("the rods-turn analysis against rod-alone");
    assert!(alone.predicted_shift * alone.measured_shift > 0.0, "{alone:?}");
    assert!(section.contains("Alone (rod-alone.toml"), "{section}");
    for raft in [&t.raft_complete, &t.raft_arrested] {
        let outcome = raft.analysis.outcome.as_deref().expect("an outcome");
        assert!(
            section.contains(&format!("{} ({} spheres): {outcome}", raft.name, raft.analysis.bodies)),
            "{section}"
        );
    }
    assert!(section.contains("cheerios run scenarios/sphere-pair.toml --out runs/sphere-pair"), "{section}");
    for name in [
        "sphere",
        "sphere-on-pair-gel",
        "sphere-pair",
        "rod-alone",
        "rods-turn",
        "raft-complete",
        "raft-arrested",
    ] {
        assert!(out_has_analysis(&t.sphere.dir, name), "runs/{name}/analysis.json");
    }
}

fn out_has_analysis(sphere_dir: &std::path::Path, name: &str) -> bool {
    sphere_dir.parent().unwrap().join(name).join("analysis.json").is_file()
}

#[test]
fn printed_numbers_reads_ranges_signs_and_exponents() {
    let got = printed_numbers("10.10 ± 0.05 (10.05-10.35; +39.7 %, 7.54e-4, R^2 = -3)");
    let want = [
        (10.10, 0.005),
        (0.05, 0.005),
        (10.05, 0.005),
        (10.35, 0.005),
        (39.7, 0.05),
        (7.54e-4, 5e-7),
        (-3.0, 0.5),
    ];
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((x, h), (y, k)) in got.iter().zip(want) {
        assert!((x - y).abs() < 1e-12 && (h - k).abs() < 1e-15, "{got:?}");
    }
}

/// The report folder holds REPORT.md with both tables, every figure it embeds, the movies,
/// one sensitivity row per variant and reproduction.json; every number of the paper table is
/// in the data; altered data give an altered report (no hand-typed depth, step count or
/// verdict survives); `cheerios reproduce` refuses an existing folder without --force (exit 2).
#[test]
#[ignore = "about 4-5 minutes: run from the CI script"]
fn reproduce_quick_writes_a_report_computed_from_its_runs() {
    // CHEERIOS_REPRODUCE_OUT=DIR keeps the report folder (for CI artifacts or a look at it).
    let dir = tempfile::tempdir().unwrap();
    let out =
        std::env::var_os("CHEERIOS_REPRODUCE_OUT").map_or_else(|| dir.path().join("report"), Into::into);
    let opts = ReproduceOptions {
        out: out.clone(),
        quick: true,
        scenarios: common::scenario_path(""),
        stop: None,
        resume: false,
    };
    let r = reproduce(&opts, &mut |what| eprintln!("{what}")).expect("reproduce --quick runs");
    write_report(&r, &out).unwrap();
    let text = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert_eq!(text, report(&r));
    for heading in ["## The paper against this model", "## Sensitivity to what the paper leaves unstated"] {
        assert!(text.contains(heading), "{heading} missing");
    }
    // Every image REPORT.md embeds is a file of the report folder, not empty: a PNG of a
    // readable size or an animated GIF; the 3D section embeds its five figures and the movie.
    let images = image_links(&text);
    for path in &images {
        let file = out.join(path);
        let len = std::fs::metadata(&file).unwrap_or_else(|e| panic!("{path}: {e}")).len();
        assert!(len > 0, "{path} is empty");
        if path.ends_with(".gif") {
            assert!(std::fs::read(&file).unwrap().starts_with(b"GIF89a"), "{path}: not a GIF");
        } else {
            let (w, h) = common::png_size(&file);
            assert!(w >= 800 && h >= 300, "{path}: {w}x{h}");
        }
    }
    let three_d = text.split("## Beyond the paper: three dimensions").nth(1).unwrap_or("");
    assert_eq!(image_links(three_d).len(), 7, "the 3D section's images: {:?}", image_links(three_d));
    assert!(three_d.contains("](movies/raft-arrested.gif)"));
    for movie in ["pair", "arrested", "complete", "five"] {
        assert!(std::fs::metadata(out.join(format!("movies/{movie}.gif"))).unwrap().len() > 1000);
    }
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sensitivity.json")).unwrap()).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), VARIANTS.len());
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("reproduction.json")).unwrap()).unwrap();
    assert!(data["comparisons"]["lc_fig2b"]["model"].is_number());
    assert!(out.join("runs/single/analysis.json").is_file());

    assert_report_computed_from(&r, &text);
    // The FIRE paragraph carries the counts of these runs.
    let rc = &r.relax;
    assert!(text.contains(&format!("in {} steps", rc.fire_steps)));
    assert!(text.contains(&format!("ran {} steps", rc.dynamics_steps)));
    let matched = rc.dynamics_steps_to_match.expect("the dynamics reaches FIRE's minimum");
    assert!(text.contains(&format!("after {matched} steps")));

    // Altered data, altered report: another gel depth, other FIRE counts, an Lc at the paper's.
    let mut m = r.clone();
    let depth = m.single.scenario.gel.depth;
    m.single.scenario.gel.depth = 37.5;
    m.sensitivity.iter_mut().filter(|row| row.depth == depth).for_each(|row| row.depth = 37.5);
    m.relax.fire_steps = 4321;
    m.relax.dynamics_steps_to_match = Some(1234);
    let p = &mut m.single.analysis.reference.profile;
    let shift = 7.25 - p.fit.decay_length;
    p.fit.decay_length += shift;
    p.window_sensitivity.decay_length_range.iter_mut().for_each(|v| *v += shift);
    let altered = report(&m);
    assert_report_computed_from(&m, &altered);
    let old_depth = format!("H = {depth}");
    for gone in [old_depth.as_str(), "2,800", "about 600", &format!("in {} steps", rc.fire_steps)] {
        assert!(!altered.contains(gone), "\"{gone}\" survives in the report of altered data");
    }
    assert!(
        altered.contains("at H = 37.5")
            && altered.contains("in 4321 steps")
            && altered.contains("after 1234 steps")
    );
    let paragraph = |t: &str| t.lines().find(|l| l.starts_with("**Lc, Fig. 2B")).unwrap_or("").to_string();
    assert!(text.contains("**Lc, Fig. 2B: does not reproduce: 10."), "{}", paragraph(&text));
    assert!(
        altered.contains("**Lc, Fig. 2B: agrees to 0.3 %") && altered.contains("model Lc = 7.25 ± "),
        "{}",
        paragraph(&altered)
    );
    assert!(!altered.contains("misses the Fig. 2B one"), "{altered}");

    assert_three_d_section(&r, &text, &data);

    let args = ["reproduce", "--quick", "--out", out.to_str().unwrap()];
    let (code, _, err) = common::cheerios(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--force"), "{err}");
}
