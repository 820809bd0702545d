//! `cheerios sweep`: determinism whatever the number of jobs, resume, sweep.csv, the figure,
//! and bad grids refused.

use cheerios::sweep::{self, Axis, Tally};
use std::path::Path;

const SCENARIO: &str = "[gel]\nwidth = 30.0\ndepth = 8.0\n[cylinders]\ncount = 2\ngap = 4.0\n\
    [friction]\nmodel = \"coulomb\"\nmu_kinetic = 0.0\n[run]\nduration = 60.0\nstop_when = \"decided\"\n\
    [output]\ninterval = 0.5\n";

fn axes() -> Vec<Axis> {
    vec![Axis::parse("cylinders.gap=2:4:2").unwrap(), Axis::parse("friction.mu_static=0,0.002").unwrap()]
}

fn sweep_into(file: &Path, out: &Path, jobs: usize, set: &[String]) -> (Vec<sweep::Row>, Tally) {
    let points = sweep::points(file, set, &axes(), out).unwrap();
    std::fs::create_dir_all(out).unwrap();
    let (rows, tally) = sweep::run(&points, jobs, &()).unwrap();
    sweep::write_csv(&out.join("sweep.csv"), &axes(), &rows).unwrap();
    (rows, tally)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn sweeps_are_deterministic_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let (rows, tally) = sweep_into(&file, &one, 1, &[]);
    assert_eq!(tally, Tally { ran: 4, ..Tally::default() });
    sweep_into(&file, &two, 2, &[]);
    // One job with two kernel threads per point (`sweep --threads 2`): the other test of this
    // file runs the CLI in a child process, so the process-wide setting reaches no other run.
    let three = dir.path().join("three");
    sweep::point::set_kernel_threads(Some(2));
    sweep_into(&file, &three, 1, &[]);
    sweep::point::set_kernel_threads(None);
    // Same table and same trajectories, bit for bit, with one job or two, one kernel thread
    // or two.
    for other in [&two, &three] {
        assert_eq!(read(&one.join("sweep.csv")), read(&other.join("sweep.csv")));
        for r in &rows {
            assert_eq!(
                read(&one.join(&r.folder).join("cylinders.csv")),
                read(&other.join(&r.folder).join("cylinders.csv"))
            );
        }
    }
    // Grid order, and the physics the grid was chosen for: without static friction the pair
    // coalesces; mu_s N = 0.002 * 31 = 0.06 holds them (the pull is ~0.02 at these gaps).
    let outcomes: Vec<(&str, &str)> =
        rows.iter().map(|r| (r.values[1].as_str(), r.outcome.as_str())).collect();
    assert_eq!(
        outcomes,
        [("0", "complete"), ("0.002", "arrested"), ("0", "complete"), ("0.002", "arrested")]
    );
    assert_eq!(rows[1].final_gaps, [2.0], "an exact arrest keeps the initial gap");
    let csv = read(&one.join("sweep.csv"));
    assert!(csv.starts_with("point,cylinders.gap,friction.mu_static,status,outcome"), "{csv}");
    assert_eq!(csv.lines().count(), 5);
    // Two axes give a phase diagram.
    assert!(sweep::plot::draw(&one.join("phase.png"), "test", &axes(), &rows).unwrap());
    let png = std::fs::read(one.join("phase.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "not a drawn PNG");

    // Resume: a point without a finished summary is the only one run again, and the table
    // comes out the same.
    std::fs::remove_file(one.join(&rows[2].folder).join("summary.json")).unwrap();
    let (again, tally) = sweep_into(&file, &one, 2, &[]);
    assert_eq!(tally, Tally { ran: 1, skipped: 3, ..Tally::default() });
    assert_eq!(again, rows);
    assert_eq!(read(&one.join("sweep.csv")), read(&two.join("sweep.csv")));
    // A changed scenario is not mistaken for the finished one.
    let (_, tally) = sweep_into(&file, &one, 2, &["run.rest_speed=1e-8".into()]);
    assert_eq!(tally.ran, 4);
}

fn cheerios(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_cheerios")).args(args).output().unwrap()
}

#[test]
fn cli_writes_the_table_and_a_figure_and_refuses_bad_grids() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let f = file.to_str().unwrap();
    let out = dir.path().join("line");
    let o = cheerios(&[
        "sweep",
        f,
        "--grid",
        "friction.mu_static=0,0.002",
        "--jobs",
        "2",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("complete 1, arrested 1"), "{stdout}");
    // Without --jobs: a point per core, at most one per point (here 2 points).
    let auto = dir.path().join("auto");
    let o = cheerios(&[
        "sweep",
        f,
        "--grid",
        "friction.mu_static=0,0.002",
        "-q",
        "--out",
        auto.to_str().unwrap(),
    ]);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(&format!("with --jobs {}", cores.min(2))), "{stdout}");
    assert_eq!(read(&auto.join("sweep.csv")), read(&out.join("sweep.csv")).replace("line/", "auto/"));
    let png = std::fs::read(out.join("sweep.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "not a drawn PNG");
    for (args, field) in [
        (vec!["--grid", "cylinders.gap=9:1:1"], "STOP >= START"),
        (vec!["--grid", "friction.model=viscous,glue"], "friction.model"),
        (vec!["--grid", "cylinders.gap=1,2", "--jobs", "0"], "--jobs"),
        (vec!["--grid", "cylinders.gap=1,2", "--threads", "0"], "--threads"),
    ] {
        let mut all = vec!["sweep", f];
        all.extend(args);
        let o = cheerios(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(field),
            "{all:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}
