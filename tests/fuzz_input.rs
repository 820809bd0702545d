//! Bad input never panics, never allocates without bound, and is refused with its field named.
//!
//! Three property-based harnesses (proptest) mutate the bundled scenarios structurally (drop,
//! duplicate and retype keys, in tables and in arrays of tables such as `[[bodies]]`; numbers
//! to 0, negative, huge, NaN; tables to arrays), byte-wise (flips, insertions, deletions,
//! truncation, invalid UTF-8) and through random `--set` strings, and call the library's check
//! path in process: `Scenario::load` / `from_toml_str`, then for small gels what `cheerios
//! check` builds: the lattice and time-step check in 2D, the whole simulation in 3D. A fourth
//! mutates the 3D scenarios (`sphere.toml`, `rods-turn.toml`) on slabs small enough to build.
//! Each case asserts: no panic (`catch_unwind`), an error that names a field (or, for text
//! that is not TOML, the file), and a heap peak below `CASE_HEAP_LIMIT` (a counting global
//! allocator: this test binary's every allocation is counted).
//!
//! Then the corpus of issue 10's defects, each with its exact input (in process), a few
//! through the binary for their exit codes, and the measurement behind
//! `limits::BYTES_PER_BEAD`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use cheerios::error::InputError;
use cheerios::scenario::limits;
use cheerios::Scenario;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Counts the heap in use and its peak since the last `reset_peak`.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The heap counter is global: tests of this binary run one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Heap growth over `f`, at its peak, in bytes.
fn peak_growth<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = IN_USE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed).saturating_sub(base))
}

/// What one case may allocate at its peak: validation is O(cylinders) (at most
/// `MAX_CYLINDERS`), the check's lattice is built only below `CHECK_BEADS` beads; 64 MB is
/// far above both and far below the gigabytes of the defects.
const CASE_HEAP_LIMIT: usize = 64 << 20;
/// Gels up to this size also get the lattice and time-step check (a few ms each).
const CHECK_BEADS: f64 = 6_000.0;

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// The bundled scenarios' texts.
fn bundled() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(scenario_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

/// How a case ended.
enum Verdict {
    /// Valid; `built` when small enough for the build of `cheerios check` too.
    Accepted { built: bool },
    /// Refused with a field named.
    Field,
    /// Refused as text that is not TOML (or not UTF-8, or too large): the file is named.
    NotToml,
}

/// The check path of `cheerios check`, in process: load and validate, then (small gels) the
/// lattice and the time-step bound in 2D, the whole simulation in 3D (`check_3d`: the slab,
/// its kernel, the bodies in Rapier). Panics are caught and fail the case, and so do an error
/// without a field, an error that does not name its file, and a heap peak above the limit.
fn check_case(
    run: impl FnOnce() -> Result<Scenario, InputError>,
    origin: &str,
) -> Result<Verdict, TestCaseError> {
    let (outcome, heap) = peak_growth(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let s = run()?;
            let small = limits::bead_count(&s) < CHECK_BEADS;
            if small && s.is_3d() {
                s.slab_simulation()?;
            } else if small {
                s.builder()?.check_time_step().map_err(|e| s.build_error(e))?;
            }
            Ok::<_, InputError>(small)
        }))
    });
    prop_assert!(heap < CASE_HEAP_LIMIT, "case allocated {heap} bytes at its peak");
    let result = outcome.map_err(|p| {
        let what =
            p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
        TestCaseError::fail(format!("panicked: {what:?}"))
    })?;
    let e = match result {
        Ok(built) => return Ok(Verdict::Accepted { built }),
        Err(e) => e,
    };
    let message = e.to_string();
    prop_assert!(message.contains(origin), "the message does not name the file {origin}: {message}");
    prop_assert!(!message.contains("panicked"), "{message}");
    match e {
        InputError::Invalid { problems, .. } => {
            prop_assert!(!problems.is_empty());
            for p in &problems {
                prop_assert!(!p.field.is_empty() && !p.message.is_empty(), "{message}");
            }
            Ok(Verdict::Field)
        }
        InputError::Schema { field, .. } => {
            prop_assert!(!field.is_empty(), "{message}");
            Ok(Verdict::Field)
        }
        InputError::Override { .. } => Ok(Verdict::Field),
        InputError::Parse { .. } | InputError::Io { .. } => Ok(Verdict::NotToml),
        InputError::Usage(_) => Err(TestCaseError::fail(format!("a usage error from a scenario: {message}"))),
    }
}

/// Every dotted path to a value of the table (tables included, and the keys of each table of
/// an array of tables, `bodies.0.radius`), for picking one to mutate.
fn paths(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        out.push(path.clone());
        match v {
            toml::Value::Table(t) => paths(t, &path, out),
            toml::Value::Array(a) => {
                for (i, t) in a.iter().enumerate().filter_map(|(i, v)| Some((i, v.as_table()?))) {
                    paths(t, &format!("{path}.{i}"), out);
                }
            }
            _ => {}
        }
    }
}

/// The table holding `path`'s last key (a number after an array's key is its index).
fn value_at<'a>(table: &'a mut toml::Table, path: &str) -> Option<(&'a mut toml::Table, String)> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop()?.to_string();
    let mut node = table;
    let mut parts = parts.into_iter().peekable();
    while let Some(p) = parts.next() {
        let v = node.get_mut(p)?;
        node = match parts.peek().and_then(|i| i.parse::<usize>().ok()) {
            Some(i) => {
                parts.next();
                v.as_array_mut()?.get_mut(i)?.as_table_mut()?
            }
            None => v.as_table_mut()?,
        };
    }
    Some((node, last))
}

/// A structural mutation: what to do to the chosen key.
#[derive(Debug, Clone)]
enum Op {
    Drop,
    /// Appends the key again (a duplicate key, or a table defined twice).
    Duplicate,
    Set(toml::Value),
    /// The value wrapped in an array (a table becomes an array holding its values).
    ToArray,
}

fn op_strategy() -> impl Strategy<Value = Op> {
    let number = prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(-1e-300),
        Just(1e-300),
        Just(1e308),
        Just(-1e308),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e6),
        Just(4294967297.0),
        any::<f64>(),
    ]
    .prop_map(|v| Op::Set(toml::Value::Float(v)));
    let integer =
        prop_oneof![Just(0i64), Just(-1), Just(i64::MAX), Just(i64::MIN), Just(4294967297), any::<i64>()]
            .prop_map(|v| Op::Set(toml::Value::Integer(v)));
    let other = prop_oneof![
        Just(toml::Value::String(String::new())),
        Just(toml::Value::String("../escape".into())),
        Just(toml::Value::String("x".repeat(300))),
        Just(toml::Value::Boolean(true)),
        Just(toml::Value::Array(vec![toml::Value::Float(1.0), toml::Value::Float(2.0)])),
        Just(toml::Value::Table(toml::Table::new())),
    ]
    .prop_map(Op::Set);
    prop_oneof![Just(Op::Drop), Just(Op::Duplicate), Just(Op::ToArray), number, integer, other]
}

fn mutate(text: &str, pick: usize, op: &Op) -> (String, String) {
    let mut table: toml::Table = toml::from_str(text).unwrap();
    let mut all = Vec::new();
    paths(&table, "", &mut all);
    let path = all[pick % all.len()].clone();
    let (node, last) = value_at(&mut table, &path).unwrap();
    let mut appended = String::new();
    match op {
        Op::Drop => {
            node.remove(&last);
        }
        Op::Set(v) => {
            node.insert(last, v.clone());
        }
        Op::ToArray => {
            let v = node.remove(&last).unwrap();
            let array = match v {
                toml::Value::Table(t) => t.into_iter().map(|(_, v)| v).collect(),
                v => vec![v],
            };
            node.insert(last, toml::Value::Array(array));
        }
        Op::Duplicate => {
            let (table_path, key) = path.rsplit_once('.').map_or(("", path.as_str()), |(a, b)| (a, b));
            let v = node.get(&last).unwrap().clone();
            // In an array of tables (`bodies.0`), a new entry holding the key alone.
            match table_path.rsplit_once('.') {
                Some((array, i)) if i.parse::<usize>().is_ok() => appended = format!("\n[[{array}]]\n"),
                _ if !table_path.is_empty() => appended = format!("\n[{table_path}]\n"),
                _ => {}
            }
            let one: toml::Table = [(key.to_string(), v)].into_iter().collect();
            appended.push_str(&toml::to_string(&one).unwrap_or_default());
        }
    }
    // A value TOML cannot write (none known) leaves the text as it was.
    (toml::to_string(&table).unwrap_or_else(|_| text.to_string()) + &appended, path)
}

fn runner(cases: u32) -> TestRunner {
    // A fixed seed: CI runs the same cases every time (a failure is reproducible).
    TestRunner::new_with_rng(
        Config { cases, failure_persistence: None, ..Config::default() },
        proptest::test_runner::TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    )
}

/// Cases per harness (three harnesses): thousands in all, within a minute on one core.
const CASES: u32 = 1500;

#[test]
fn structural_mutations_of_the_bundled_scenarios() {
    let _guard = serial();
    let bases = bundled();
    let origin = Path::new("fuzz.toml");
    let (accepted, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let mut r = runner(CASES);
    r.run(&(0..bases.len(), any::<usize>(), op_strategy()), |(base, pick, op)| {
        let (text, path) = mutate(&bases[base].1, pick, &op);
        let verdict = check_case(|| Scenario::from_toml_str(&text, origin, Some("fuzz"), &[]), "fuzz.toml")?;
        match verdict {
            Verdict::Accepted { .. } => accepted.set(accepted.get() + 1),
            Verdict::Field => refused.set(refused.get() + 1),
            // Only a duplicated key makes text that is not TOML.
            Verdict::NotToml => prop_assert!(matches!(op, Op::Duplicate), "{op:?} of {path} is not TOML"),
        }
        Ok(())
    })
    .unwrap();
    // Both sides were exercised (a harness that refuses everything tests nothing).
    let (accepted, refused) = (accepted.get(), refused.get());
    println!("structural: {accepted} accepted, {refused} refused with a field");
    assert!(accepted > 50 && refused > 300, "accepted {accepted}, refused {refused}");
}

/// The bundled 3D scenarios on slabs small enough to build in each case (below `CHECK_BEADS`;
/// the bundled sizes, 15-18k beads, are only validated by the harnesses above): `sphere.toml`
/// 26 x 4 x 26 (a period above twice its coupling reach, 24), `rods-turn.toml` 32 x 2 x 32
/// (above twice a rod's reach, 2 (6 + 8)).
fn small_3d() -> Vec<String> {
    let shrink = |file: &str, [width, depth, length]: [f64; 3]| {
        let mut t: toml::Table =
            toml::from_str(&std::fs::read_to_string(scenario_dir().join(file)).unwrap()).unwrap();
        let gel = t.get_mut("gel").and_then(|g| g.as_table_mut()).unwrap();
        for (k, v) in [("width", width), ("depth", depth), ("length", length)] {
            gel.insert(k.into(), toml::Value::Float(v));
        }
        toml::to_string(&t).unwrap()
    };
    vec![shrink("sphere.toml", [26.0, 4.0, 26.0]), shrink("rods-turn.toml", [32.0, 2.0, 32.0])]
}

/// Cases of the 3D harness: most build a slab of a few thousand beads (milliseconds each).
const CASES_3D: u32 = 300;

#[test]
fn structural_mutations_of_the_3d_scenarios() {
    let _guard = serial();
    let bases = small_3d();
    for b in &bases {
        // Unmutated, each base is valid and builds (else the harness would test refusals only).
        let s = Scenario::from_toml_str(b, Path::new("fuzz3d.toml"), Some("fuzz3d"), &[]).unwrap();
        assert!(s.is_3d() && limits::bead_count(&s) < CHECK_BEADS, "{b}");
        s.slab_simulation().unwrap();
    }
    let (built, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let started = std::time::Instant::now();
    let mut r = runner(CASES_3D);
    r.run(&(0..bases.len(), any::<usize>(), op_strategy()), |(base, pick, op)| {
        let (text, path) = mutate(&bases[base], pick, &op);
        let verdict = check_case(
            || Scenario::from_toml_str(&text, Path::new("fuzz3d.toml"), Some("fuzz3d"), &[]),
            "fuzz3d.toml",
        )?;
        match verdict {
            Verdict::Accepted { built: true } => built.set(built.get() + 1),
            Verdict::Accepted { built: false } => {}
            Verdict::Field => refused.set(refused.get() + 1),
            Verdict::NotToml => prop_assert!(matches!(op, Op::Duplicate), "{op:?} of {path} is not TOML"),
        }
        Ok(())
    })
    .unwrap();
    let (built, refused) = (built.get(), refused.get());
    println!(
        "3D structural: {built} built, {refused} refused with a field, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    // Both sides were exercised: a mutation of a dropped or harmless key still builds.
    assert!(built > 20 && refused > 60, "built {built}, refused {refused}");
}

#[test]
fn byte_mutations_of_the_bundled_scenarios() {
    let _guard = serial();
    let bases = bundled();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bytes.toml");
    let edit = prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(at, b)| (0u8, at, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(at, b)| (1u8, at, b)),
        (any::<usize>(), Just(0u8)).prop_map(|(at, b)| (2u8, at, b)),
        (any::<usize>(), Just(0u8)).prop_map(|(at, b)| (3u8, at, b)),
    ];
    let mut r = runner(CASES);
    r.run(&(0..bases.len(), proptest::collection::vec(edit, 1..4)), |(base, edits)| {
        let mut bytes = bases[base].1.clone().into_bytes();
        for (kind, at, b) in edits {
            let at = at % (bytes.len() + 1);
            match kind {
                0 if at < bytes.len() => bytes[at] = b,                // overwrite
                1 => bytes.insert(at, b),                              // insert
                2 => bytes.truncate(at),                               // truncate
                _ => drop(bytes.drain(at..(at + 8).min(bytes.len()))), // delete a run
            }
        }
        std::fs::write(&file, &bytes).unwrap();
        check_case(|| Scenario::load(&file, &[]), "bytes.toml")?;
        Ok(())
    })
    .unwrap();
}

/// Keys of the schema (and a few that are not), for random `--set` items.
const KEYS: &[&str] = &[
    "name",
    "gel",
    "run",
    "cylinders",
    "gel.width",
    "gel.depth",
    "gel.stiffness",
    "gel.bond_length",
    "gel.cohesion",
    "gel.cohesion_cutoff",
    "gel.gravity",
    "gel.lattice",
    "gel.walls",
    "cylinders.count",
    "cylinders.gap",
    "cylinders.radius",
    "cylinders.weight",
    "cylinders.list",
    "run.dt",
    "run.duration",
    "run.solver_iterations",
    "run.stop_when",
    "friction.model",
    "friction.zeta",
    "dimensions",
    "gel.length",
    "gel.walls_z",
    "bodies",
    "cylinders.mass",
    "output.interval",
    "output.frames",
    "gel.nope",
    "a..b",
    "",
];

const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "9223372036854775807",
    "99999999999999999999",
    "4294967297",
    "1e6",
    "true",
    "\"\"",
    "/abs/path",
    "../escape",
    "[0.005,10.0]",
    "{ dt = 0.1 }",
    "500\n[foo]\nx=1",
    "500 [foo]",
    "a=b",
    "",
    "'unterminated",
    "coalesced",
    "triangular",
    "periodic",
];

#[test]
fn random_set_items() {
    let _guard = serial();
    // The small 3D slabs too, so that a `--set` of a 3D key reaches the 3D build.
    let mut bases = bundled();
    bases.extend(small_3d().into_iter().map(|t| ("small 3D".to_string(), t)));
    let item = prop_oneof![
        (0..KEYS.len(), 0..VALUES.len()).prop_map(|(k, v)| format!("{}={}", KEYS[k], VALUES[v])),
        (0..KEYS.len(), any::<f64>()).prop_map(|(k, v)| format!("{}={v:e}", KEYS[k])),
        "[ -~\n]{0,24}",
    ];
    let mut r = runner(CASES);
    r.run(&(0..bases.len(), proptest::collection::vec(item, 1..3)), |(base, sets)| {
        let text = &bases[base].1;
        check_case(|| Scenario::from_toml_str(text, Path::new("set.toml"), Some("fuzz"), &sets), "set.toml")?;
        Ok(())
    })
    .unwrap();
}

// ---- The corpus: issue 10's defects with their exact inputs ---------------------------------

fn pair() -> String {
    std::fs::read_to_string(scenario_dir().join("pair.toml")).unwrap()
}

/// The error of `pair.toml` with `sets`, its heap peak, and the wall time it took.
fn refused(sets: &[&str]) -> (InputError, usize, f64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let started = std::time::Instant::now();
    let (r, heap) = peak_growth(|| {
        Scenario::from_toml_str(&pair(), Path::new("pair.toml"), Some("pair"), &sets)
            .and_then(|s| s.builder()?.check_time_step().map(|_| ()).map_err(|e| s.build_error(e)))
    });
    (r.expect_err("refused"), heap, started.elapsed().as_secs_f64())
}

fn field_of(e: &InputError) -> String {
    match e {
        InputError::Invalid { problems, .. } => problems[0].field.clone(),
        InputError::Schema { field, .. } => field.clone(),
        other => panic!("not a field error: {other}"),
    }
}

/// The size limits: each refused before anything large is allocated (a few MB at most: the
/// defects allocated 4-481 GB) and fast (the `count = 100000` case took 39 s).
#[test]
fn sizes_are_refused_before_allocation_with_the_field_named() {
    let _guard = serial();
    for (set, field) in [
        ("cylinders.count=9223372036854775807", "cylinders.count"),
        ("cylinders.count=4294967297", "cylinders.count"),
        ("cylinders.count=100000", "cylinders.count"),
        ("gel.width=1e6", "gel.width"),
        ("gel.width=1e308", "gel.width"),
        ("run.solver_iterations=4294967296", "run.solver_iterations"),
        ("gel.cohesion_cutoff=1e6", "gel.cohesion_cutoff"),
        // Found by hand beyond the list: a run of 1e302 steps passed check.
        ("run.dt=1e-300", "run.duration"),
    ] {
        let (e, heap, secs) = refused(&[set]);
        assert_eq!(field_of(&e), field, "{set}: {e}");
        assert!(heap < 4 << 20, "{set}: {heap} bytes allocated");
        // 1 s: generous for a loaded CI machine; these take about a millisecond.
        assert!(secs < 1.0, "{set}: {secs} s");
    }
}

/// 10,000 overlapping cylinders: one problem with three examples and a count, in bounded
/// memory (the O(n^2) check printed one message per pair, 6.6 GB).
#[test]
fn many_overlapping_cylinders_give_one_message() {
    let _guard = serial();
    let mut text = String::from("[cylinders]\n");
    for _ in 0..10_000 {
        text.push_str("[[cylinders.list]]\nx = 50.0\n");
    }
    let (r, heap) = peak_growth(|| Scenario::from_toml_str(&text, Path::new("many.toml"), None, &[]));
    let e = r.expect_err("overlaps");
    let InputError::Invalid { problems, .. } = &e else { panic!("{e}") };
    assert_eq!(problems.len(), 1, "{e}");
    assert_eq!(problems[0].field, "cylinders.list[1].x");
    assert!(problems[0].message.starts_with("49995000 cases: cylinders 0 and 1"), "{e}");
    assert!(e.to_string().len() < 1000, "{e}");
    assert!(heap < 32 << 20, "{heap} bytes");
}

#[test]
fn oversized_and_binary_files_are_refused_by_size_or_encoding() {
    let _guard = serial();
    for dev in ["/dev/zero", "/dev/urandom"] {
        let (r, heap) = peak_growth(|| Scenario::load(Path::new(dev), &[]));
        let message = r.expect_err(dev).to_string();
        // Devices are refused before any byte is read (`io::read`: only regular files).
        assert!(message.contains("not a regular file") && message.contains(dev), "{message}");
        assert!(heap < 4 << 20, "{dev}: {heap} bytes");
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("latin1.toml");
    std::fs::write(&file, b"name = \"caf\xe9\"\n").unwrap();
    let message = Scenario::load(&file, &[]).unwrap_err().to_string();
    assert!(message.contains("invalid byte 0xe9 at byte 11 (line 1, column 12)"), "{message}");
}

#[test]
fn set_items_are_one_value_and_blame_the_right_key() {
    let _guard = serial();
    let override_message = |set: &str| match refused(&[set]).0 {
        InputError::Override { message, .. } => message,
        other => panic!("{set}: not an override error: {other}"),
    };
    assert!(override_message("gel.stiffness=500\n[foo]\nx=1").contains("one line"));
    assert!(override_message("run=[0.005,10.0]").contains("`run` is a table"));
    assert!(override_message("cylinders.count=99999999999999999999").contains("integer out of range"));
    // A positional array for a table in the file itself is refused too.
    let e = Scenario::from_toml_str(
        "run = [0.005, 10.0]\n[cylinders]\ncount = 1\n",
        Path::new("f.toml"),
        None,
        &[],
    )
    .unwrap_err();
    assert_eq!(field_of(&e), "run", "{e}");
}

#[test]
fn names_are_one_folder_name() {
    let _guard = serial();
    for name in ["name=/abs/path", "name=../escape", "name=\"\"", "name=.", "name=..", "name=\"a b\""] {
        let (e, _, _) = refused(&[name]);
        assert_eq!(field_of(&e), "name", "{name}: {e}");
    }
    let ok = Scenario::from_toml_str(&pair(), Path::new("pair.toml"), None, &["name=pair_K-500.v2".into()]);
    assert!(ok.is_ok(), "{:?}", ok.err());
}

/// Values out of their range are refused naming their own field, with the range, in short
/// numbers (issue 17, "Messages that name the wrong thing": each of these blamed `run.dt`,
/// `friction.zeta`, `gel.width`, `cylinders.gap` or a coordinate printed with 300 digits).
#[test]
fn out_of_range_values_name_their_own_field() {
    let _guard = serial();
    let cases: [(&[&str], &str); 17] = [
        (&["gel.stiffness=1e160"], "gel.stiffness"),
        (&["gel.stiffness=1e300"], "gel.stiffness"),
        (&["gel.stiffness=1e308"], "gel.stiffness"),
        (&["cylinders.weight=1e200"], "cylinders.weight"),
        (&["cylinders.weight=1e300"], "cylinders.weight"),
        (&["cylinders.density=1e300"], "cylinders.density"),
        (&["cylinders.g=1e300"], "cylinders.g"),
        (&["gel.gravity=1e300"], "gel.gravity"),
        (&["cylinders.sigma_factor=1e-300"], "cylinders.sigma_factor"),
        (&["run.dt=1e300"], "run.dt"),
        (&["gel.bond_length=0"], "gel.bond_length"),
        (&["gel.bond_length=1e-300"], "gel.bond_length"),
        (&["gel.depth=inf"], "gel.depth"),
        (&["cylinders.radius=1e5"], "cylinders.radius"),
        (&["cylinders.jitter=1e300"], "cylinders.jitter"),
        (&["cylinders.count=1000", "cylinders.gap=0.1"], "cylinders.count"),
        (&["gel.bead_mass=1e-300"], "gel.bead_mass"),
    ];
    for (sets, field) in cases {
        let (e, _, _) = refused(sets);
        let message = e.to_string();
        assert_eq!(field_of(&e), field, "{sets:?}: {message}");
        assert!(message.len() < 600, "{sets:?}: {message}");
        assert!(!message.contains("0000000000"), "{sets:?}: a long number in {message}");
        assert!(!message.contains("inf B"), "{sets:?}: {message}");
    }
    // A real time-step problem still blames run.dt, with the bound.
    let (e, _, _) = refused(&["cylinders.weight=1e7"]);
    assert_eq!(field_of(&e), "run.dt", "{e}");
    assert!(e.to_string().contains("stability bound"), "{e}");
}

/// A name taken from the file name says so; an echoed line is capped (a 100,000-character
/// value gave a 100 kB message).
#[test]
fn file_names_and_long_lines_in_messages() {
    let _guard = serial();
    let text = pair().lines().filter(|l| !l.starts_with("name")).collect::<Vec<_>>().join("\n");
    for file in ["my pair.toml", ".hidden.toml"] {
        let stem = file.trim_end_matches(".toml");
        let e = Scenario::from_toml_str(&text, Path::new(file), Some(stem), &[]).expect_err("refused");
        let message = e.to_string();
        assert_eq!(field_of(&e), "name", "{message}");
        assert!(message.contains("taken from the file name") && message.contains(file), "{message}");
    }
    let long = format!("[gel]\nstiffness = \"{}\"\n", "a".repeat(100_000));
    let e = Scenario::from_toml_str(&long, Path::new("p.toml"), Some("p"), &[]).expect_err("refused");
    assert!(e.to_string().len() < 2_000, "{} bytes", e.to_string().len());
    let set = format!("gel.stiffness={}", "x".repeat(50_000));
    let e = Scenario::from_toml_str(&pair(), Path::new("p.toml"), None, &[set]).expect_err("refused");
    assert!(e.to_string().len() < 2_000, "{} bytes", e.to_string().len());
}

/// The heap cost per bead that `limits::BYTES_PER_BEAD` claims is at least what building a
/// simulation takes (so the memory estimate does not under-count) and not more than twice it
/// (so it does not refuse gels that fit).
#[test]
fn bytes_per_bead_covers_the_measured_build() {
    let _guard = serial();
    let s = Scenario::from_toml_str(
        &pair(),
        Path::new("pair.toml"),
        None,
        &["gel.width=200".into(), "gel.depth=40".into()],
    )
    .unwrap();
    let beads = limits::bead_count(&s);
    let (sim, heap) = peak_growth(|| s.simulation().unwrap());
    assert_eq!(sim.gel().len() as f64, beads, "bead_count is the lattice's count");
    let per_bead = heap as f64 / beads;
    println!("measured {per_bead:.0} bytes per bead at the build's peak ({beads} beads)");
    assert!(per_bead <= limits::BYTES_PER_BEAD as f64, "{per_bead:.0} bytes per bead");
    assert!(per_bead * 2.0 >= limits::BYTES_PER_BEAD as f64, "{per_bead:.0} bytes per bead");
    drop(sim);
    let with = Scenario::from_toml_str(
        &pair(),
        Path::new("pair.toml"),
        None,
        &["gel.width=200".into(), "gel.depth=40".into(), "gel.cohesion=true".into()],
    )
    .unwrap();
    let (sim, heap_cohesion) = peak_growth(|| with.simulation().unwrap());
    drop(sim);
    let estimate = limits::memory_estimate(&with);
    println!("with cohesion: measured {heap_cohesion} bytes, estimated {estimate:.0}");
    assert!(heap_cohesion as f64 <= estimate, "cohesion: measured {heap_cohesion}, estimated {estimate}");
}

// ---- Through the binary: exit codes (slow, a few only) -------------------------------------

fn cheerios(args: &[&str], cwd: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_cheerios")).args(args).current_dir(cwd).output().unwrap()
}

#[test]
fn binary_exit_codes_of_the_corpus() {
    let _guard = serial();
    let dir = tempfile::tempdir().unwrap();
    let pair = scenario_dir().join("pair.toml");
    let pair = pair.to_str().unwrap();
    let stderr = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).into_owned();
    // Bad input at check: exit 2 naming the field, no panic (exit 101) or abort (134).
    let o = cheerios(&["check", pair, "--set", "cylinders.count=9223372036854775807"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("field `cylinders.count`"), "{}", stderr(&o));
    let o = cheerios(&["run", pair, "--quiet", "--set", "name=../escape"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.path().join("escape").exists() && !dir.path().join("runs").exists());
    // Physics that is not a gel any more: exit 1 naming the quantity, not a finished run.
    let o = cheerios(
        &["run", pair, "--quiet", "--set", "gel.gravity=1e6", "--set", "run.duration=2", "--out", "g"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("pushed through the pinned bottom row") && stderr(&o).contains("[gel.gravity]")
    );
    // render --gif refuses an existing file without --force.
    let o = cheerios(
        &[
            "run",
            pair,
            "--quiet",
            "--set",
            "gel.width=30",
            "--set",
            "gel.depth=8",
            "--set",
            "cylinders.gap=2",
            "--set",
            "run.duration=1",
            "--set",
            "output.frames=true",
            "--set",
            "output.frame_interval=0.5",
            "--out",
            "f",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(dir.path().join("old.gif"), b"keep me").unwrap();
    // A path with a folder in it (`./`) is taken as given (a bare name goes into the run folder).
    let o = cheerios(&["render", "f", "--gif", "./old.gif", "--quiet"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.path().join("old.gif")).unwrap(), b"keep me");
    let o = cheerios(&["render", "f", "--gif", "no/such/dir/m.gif", "--quiet"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot write no/such/dir/m.gif: No such file"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("Os {"), "{}", stderr(&o));
}

/// An unknown key is named by its full field, in the file and through `--set`, in every table
/// (some tables are read whole, so serde's path stops at the table).
#[test]
fn unknown_keys_are_named_by_their_full_field() {
    for (text, set, field) in [
        ("[gel]\nstifness = 500.0\n", None, "gel.stifness"),
        ("[cylinders]\ncount = 1\n", Some("gel.stifness=3"), "gel.stifness"),
        ("[cylinders]\ncount = 1\nradus = 2.0\n", None, "cylinders.radus"),
        ("[output]\nintervl = 2.0\n", None, "output.intervl"),
        ("[run]\nduraton = 2.0\n", None, "run.duraton"),
    ] {
        let sets: Vec<String> = set.into_iter().map(String::from).collect();
        let e = Scenario::from_toml_str(text, Path::new("bad.toml"), None, &sets).expect_err("refused");
        assert_eq!(field_of(&e), field, "{text:?} {set:?}: {e}");
    }
}
