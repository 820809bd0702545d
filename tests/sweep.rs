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

/// Two spheres on a small periodic slab, 1 apart, under Coulomb friction (3D).
const SLAB: &str = "dimensions = 3\n[gel]\nwidth = 24.0\ndepth = 4.0\nlength = 20.0\nwalls = \"periodic\"\n\
    [cylinders]\nradius = 2.0\n[friction]\nmodel = \"coulomb\"\nmu_kinetic = 0.0\n[[bodies]]\ncount = 2\ngap = 1.0\n\
    x = 12.0\nz = 10.0\n[run]\nduration = 100.0\nstop_when = \"decided\"\n[output]\ninterval = 1.0\n";

/// A 3D scenario sweeps as a 2D one does: each point's folder is `cheerios run`'s with that
/// point's values set (the same bytes of bodies.csv and the height field), and sweep.csv's
/// outcome is the point's summary's; without static friction the spheres' dents pull them
/// into contact (complete), with mu_s = 0.05 friction holds them apart (arrested).
#[test]
fn a_3d_scenario_sweeps_into_the_run_folders_of_cheerios_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("slab.toml");
    std::fs::write(&file, SLAB).unwrap();
    let out = dir.path().join("sweep");
    let o = cheerios(&[
        "sweep",
        file.to_str().unwrap(),
        "--grid",
        "friction.mu_static=0,0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = read(&out.join("sweep.csv"));
    let rows: Vec<Vec<&str>> = table.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let outcomes: Vec<&str> = rows.iter().map(|r| r[3]).collect();
    assert_eq!(outcomes, ["complete", "arrested"], "{table}");
    for (row, mu) in rows.iter().zip(["0", "0.05"]) {
        let point = out.join(row[10]);
        let alone = dir.path().join(format!("alone-{mu}"));
        let set = format!("friction.mu_static={mu}");
        let o = cheerios(&["run", file.to_str().unwrap(), "--set", &set, "--out", alone.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for f in ["bodies.csv", "surface.csv"] {
            assert!(
                read(&point.join(f)) == read(&alone.join(f)),
                "{f} of the point {mu} differs from cheerios run's"
            );
        }
        let summary: serde_json::Value = serde_json::from_str(&read(&point.join("summary.json"))).unwrap();
        assert_eq!(summary["outcome"], row[3], "{}", point.display());
    }
}

/// SLAB without static friction.
const FREE: &str = "friction.mu_static=0";

/// A body's field is a grid axis too: `bodies.0.gap` names the first `[[bodies]]` entry's gap.
/// Without static friction the spheres started farther apart sit on a shallower slope of each other's dent, so they
/// take longer to touch (the dent decays with distance: a sweep that set nothing, or set
/// another entry, gives equal times); the point's bodies.csv is `cheerios run --set`'s.
#[test]
fn a_bodys_field_is_a_grid_axis() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("slab.toml");
    std::fs::write(&file, SLAB).unwrap();
    let out = dir.path().join("sweep");
    let o = cheerios(&[
        "sweep",
        file.to_str().unwrap(),
        "--grid",
        "bodies.0.gap=1,3",
        "--set",
        FREE,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = read(&out.join("sweep.csv"));
    let rows: Vec<Vec<&str>> = table.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.iter().map(|r| r[3]).collect::<Vec<_>>(), ["complete", "complete"], "{table}");
    let times: Vec<f64> = rows.iter().map(|r| r[6].parse().unwrap()).collect();
    assert!(times[1] > 1.5 * times[0], "gap 3 touches later than gap 1: {times:?}\n{table}");
    let alone = dir.path().join("alone");
    let o = cheerios(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "bodies.0.gap=3",
        "--set",
        FREE,
        "--out",
        alone.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(read(&out.join(rows[1][10]).join("bodies.csv")) == read(&alone.join("bodies.csv")));
    let o = cheerios(&["check", file.to_str().unwrap(), "--set", "bodies.1.gap=3"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`bodies` is a list of tables of 1 entry (0), so `bodies.1.gap` cannot be set"),
        "{err}"
    );
}
