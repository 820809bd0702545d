//! A sweep's plan on disk, written by `cheerios sweep FILE --grid ... --out DIR --plan` (and
//! by every in-process sweep): everything a `--point K DIR` process on any machine needs,
//! without the original scenario file.
//!
//! - `DIR/plan.json`: the grid, the `--set` overrides, the scenario's origin, the number of
//!   points and the settings digest.
//! - `DIR/plan/source.toml`: the scenario file's text as it was when planned.
//! - `DIR/plan/<folder>.toml`: each point's resolved scenario (what its run will be).
//! - `DIR/manifest.tsv`: one line per point (index, folder, scenario digest, values), under
//!   a comment line with the settings digest.
//!
//! The settings digest is FNV-1a over the axes and every point's folder and resolved
//! scenario, so it changes exactly when some point would run differently (another value,
//! another `--set`, an edited scenario, another cheerios version).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::grid::{check_axes, combination_at, Axis};
use super::types::{folder_name, Point, SweepError};
use crate::error::InputError;
use crate::io::atomic::write_bytes_atomically as write_atomic;
use crate::io::read::{read_text, JSON_CAP, MANIFEST_CAP, TOML_CAP};
use crate::util::Fnv64;
use crate::Scenario;

/// Version of the plan's layout (a plan of another layout is refused, not misread).
pub const PLAN_FORMAT: u32 = 1;

/// `plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Layout version (`PLAN_FORMAT`).
    pub format: u32,
    /// The cheerios that planned it.
    pub cheerios_version: String,
    /// The settings digest (module docs).
    pub digest: String,
    /// The base scenario's name (points are `<name>/<folder>`).
    pub name: String,
    /// The scenario file as given when planned (for messages; its text is `plan/source.toml`).
    pub origin: PathBuf,
    /// Its file stem, the default scenario name.
    pub origin_stem: Option<String>,
    /// The `--set` overrides, applied before each point's values.
    pub set: Vec<String>,
    /// The grid.
    pub axes: Vec<Axis>,
    /// Number of points.
    pub points: usize,
}

/// One line of `manifest.tsv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Point index.
    pub index: usize,
    /// Its folder name inside the sweep folder.
    pub folder: String,
    /// FNV-1a of its resolved scenario's TOML.
    pub scenario_digest: String,
    /// Its values, one per axis.
    pub values: Vec<String>,
}

/// What writing a plan did.
#[derive(Debug, Clone, PartialEq)]
pub enum Written {
    /// A new plan in an empty (or plan-less) folder.
    New,
    /// The folder held this very plan: nothing was written.
    Unchanged,
    /// `--force` replaced a different plan; this many old point folders were removed.
    Replaced(usize),
}

/// A plan and its points, built from a scenario text.
pub struct Planned {
    /// `plan.json`.
    pub plan: Plan,
    /// Every point, in grid order.
    pub points: Vec<Point>,
    source: String,
}

/// The digest of one point's run: its resolved scenario as TOML.
pub fn scenario_digest(p: &Point) -> String {
    Fnv64::of(p.scenario.resolved().to_toml().as_bytes())
}

fn bad(path: &Path, message: String) -> InputError {
    InputError::Io { path: path.to_path_buf(), message }
}

/// Builds the points of `text` (the file's, then `set`, then each point's values): every
/// point is validated, so a bad value is refused before anything is written or runs.
pub fn plan(file: &Path, set: &[String], axes: &[Axis], out: &Path) -> Result<Planned, InputError> {
    let source = read_text(file, TOML_CAP).map_err(|e| bad(file, e.to_string()))?;
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
    let total = check_axes(axes).map_err(InputError::Usage)?;
    let mut plan = Plan {
        format: PLAN_FORMAT,
        cheerios_version: crate::VERSION.to_string(),
        digest: String::new(),
        name: String::new(),
        origin: file.to_path_buf(),
        origin_stem: stem,
        set: set.to_vec(),
        axes: axes.to_vec(),
        points: total,
    };
    plan.name = Scenario::from_toml_str(&source, file, plan.origin_stem.as_deref(), set)?.name;
    let points = (0..total).map(|k| plan.build_point(&source, out, k)).collect::<Result<Vec<_>, _>>()?;
    plan.digest = settings_digest(axes, &points);
    Ok(Planned { plan, points, source })
}

fn settings_digest(axes: &[Axis], points: &[Point]) -> String {
    let mut h = digest_start(axes);
    for p in points {
        digest_point(&mut h, &p.folder(), &p.scenario.resolved().to_toml());
    }
    h.hex()
}

/// The plan digest's start: the format and the axes.
fn digest_start(axes: &[Axis]) -> Fnv64 {
    let mut h = Fnv64::default();
    h.update(format!("cheerios sweep plan {PLAN_FORMAT}\n").as_bytes());
    for a in axes {
        h.update(format!("{}={}\n", a.key, a.values.join("\u{1f}")).as_bytes());
    }
    h
}

/// One point in the plan digest: its folder and its planned (resolved) scenario.
fn digest_point(h: &mut Fnv64, folder: &str, resolved: &str) {
    h.update(folder.as_bytes());
    h.update(b"\n");
    h.update(resolved.as_bytes());
}

impl Plan {
    /// Point `k`, from the planned scenario text, the overrides and its values.
    fn build_point(&self, source: &str, out: &Path, k: usize) -> Result<Point, InputError> {
        let combo = combination_at(&self.axes, k);
        let values: Vec<String> = combo.iter().zip(&self.axes).map(|(&i, a)| a.values[i].clone()).collect();
        let mut overrides = self.set.clone();
        overrides.extend(self.axes.iter().zip(&values).map(|(a, v)| format!("{}={v}", a.key)));
        let mut scenario =
            Scenario::from_toml_str(source, &self.origin, self.origin_stem.as_deref(), &overrides)?;
        let name = folder_name(k, &self.axes, &values);
        // One folder name (no `/`: `scenario::limits::name_problem`).
        scenario.name = format!("{}.{name}", scenario.name);
        Ok(Point { index: k, values, dir: out.join(name), scenario })
    }

    /// Reads `DIR/plan.json`.
    pub fn read(dir: &Path) -> Result<Plan, InputError> {
        let path = dir.join("plan.json");
        let text = read_text(&path, JSON_CAP).map_err(|e| {
            bad(&path, format!("{e}; is {} a sweep folder planned with --plan?", dir.display()))
        })?;
        let plan: Plan =
            serde_json::from_str(&text).map_err(|e| bad(&path, format!("not a sweep plan: {e}")))?;
        if plan.format != PLAN_FORMAT {
            return Err(bad(
                &path,
                format!("plan format {} (this cheerios reads {PLAN_FORMAT})", plan.format),
            ));
        }
        check_axes(&plan.axes).map_err(|e| bad(&path, e))?;
        Ok(plan)
    }

    /// Point `k` of the plan in `dir`, rebuilt from `plan/source.toml` and checked against its
    /// planned resolved scenario (another cheerios version would run it differently: refused).
    pub fn point(&self, dir: &Path, k: usize) -> Result<Point, InputError> {
        if k >= self.points {
            return Err(InputError::Usage(format!(
                "--point {k}: the sweep in {} has points 0 to {}",
                dir.display(),
                self.points - 1
            )));
        }
        let source_path = dir.join("plan").join("source.toml");
        let source = read_text(&source_path, TOML_CAP).map_err(|e| bad(&source_path, e.to_string()))?;
        let p = self.build_point(&source, dir, k)?;
        let planned_path = dir.join("plan").join(format!("{}.toml", p.folder()));
        let planned = read_text(&planned_path, TOML_CAP).map_err(|e| bad(&planned_path, e.to_string()))?;
        if planned != p.scenario.resolved().to_toml() {
            return Err(bad(
                &planned_path,
                format!(
                    "point {k} resolves differently here than when it was planned (planned by cheerios {}, \
                     this is {}); run the points with the cheerios that planned them, or plan again with --force",
                    self.cheerios_version,
                    crate::VERSION
                ),
            ));
        }
        Ok(p)
    }

    /// Every point of the plan in `dir` (each rebuilt as `point` does).
    pub fn all_points(&self, dir: &Path) -> Result<Vec<Point>, InputError> {
        (0..self.points).map(|k| self.point(dir, k)).collect()
    }
}

/// Reads `DIR/manifest.tsv`.
pub fn read_manifest(dir: &Path, plan: &Plan) -> Result<Vec<Entry>, InputError> {
    let path = dir.join("manifest.tsv");
    let text = read_text(&path, MANIFEST_CAP).map_err(|e| bad(&path, e.to_string()))?;
    let entries: Vec<Entry> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("point\t"))
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let index = f.first().and_then(|i| i.parse().ok());
            match (index, f.len() == 3 + plan.axes.len()) {
                (Some(index), true) => Ok(Entry {
                    index,
                    folder: f[1].to_string(),
                    scenario_digest: f[2].to_string(),
                    values: f[3..].iter().map(|v| v.to_string()).collect(),
                }),
                _ => Err(bad(&path, format!("malformed line `{l}`"))),
            }
        })
        .collect::<Result<_, _>>()?;
    if entries.len() != plan.points || entries.iter().enumerate().any(|(i, e)| e.index != i) {
        return Err(bad(&path, format!("expected points 0 to {} in order, one a line", plan.points - 1)));
    }
    check_manifest(dir, plan, &entries)?;
    Ok(entries)
}

/// The manifest against the plan: each line's values and folder are the plan's (so a folder
/// is one name inside the sweep folder, never `../elsewhere`), each scenario digest is its
/// planned scenario's, and the plan's digest is that of its axes and planned scenarios (an
/// edited value, folder, digest or planned scenario is refused, naming the file and point).
/// Reads the planned scenarios as text: nothing is parsed.
fn check_manifest(dir: &Path, plan: &Plan, entries: &[Entry]) -> Result<(), InputError> {
    let manifest = dir.join("manifest.tsv");
    let mut h = digest_start(&plan.axes);
    for e in entries {
        let values: Vec<String> = combination_at(&plan.axes, e.index)
            .iter()
            .zip(&plan.axes)
            .map(|(&i, a)| a.values[i].clone())
            .collect();
        let folder = folder_name(e.index, &plan.axes, &values);
        if e.values != values || e.folder != folder {
            return Err(bad(
                &manifest,
                format!(
                    "point {}: the line says folder `{}` with values {:?}, the plan {folder} with {values:?}: \
                     the manifest was edited; plan again with --force",
                    e.index, e.folder, e.values
                ),
            ));
        }
        let planned_path = dir.join("plan").join(format!("{folder}.toml"));
        let planned = read_text(&planned_path, TOML_CAP).map_err(|e| bad(&planned_path, e.to_string()))?;
        if Fnv64::of(planned.as_bytes()) != e.scenario_digest {
            return Err(bad(
                &manifest,
                format!(
                    "point {}: scenario digest {} is not that of its planned scenario {} ({}): edited",
                    e.index,
                    e.scenario_digest,
                    planned_path.display(),
                    Fnv64::of(planned.as_bytes())
                ),
            ));
        }
        digest_point(&mut h, &folder, &planned);
    }
    if h.hex() != plan.digest {
        return Err(bad(
            &dir.join("plan.json"),
            format!(
                "field digest: {} is not the digest of the plan's axes and planned scenarios ({}): edited; plan \
                 again with --force",
                plan.digest,
                h.hex()
            ),
        ));
    }
    Ok(())
}

fn manifest_text(plan: &Plan, points: &[Point]) -> String {
    let mut t = format!(
        "# cheerios sweep plan: {} points, settings digest {} (cheerios {})\npoint\tfolder\tscenario_digest",
        plan.points, plan.digest, plan.cheerios_version
    );
    for a in &plan.axes {
        t.push('\t');
        t.push_str(&a.key);
    }
    t.push('\n');
    for p in points {
        t.push_str(&format!("{}\t{}\t{}", p.index, p.folder(), scenario_digest(p)));
        for v in &p.values {
            t.push('\t');
            t.push_str(v);
        }
        t.push('\n');
    }
    t
}

impl Planned {
    /// Writes the plan into `dir`. The same plan again: nothing written. A different plan:
    /// refused (exit 2) unless `force`, which removes the old points' folders that the new
    /// plan does not have with the same resolved scenario (those it has are kept: they are
    /// this plan's results already), then writes the new plan.
    pub fn write(&self, dir: &Path, force: bool) -> Result<Written, SweepError> {
        let io = |p: &Path, e: std::io::Error| SweepError::Io(format!("cannot write {}: {e}", p.display()));
        let mut removed = 0;
        let existing = dir.join("plan.json").exists().then(|| Plan::read(dir));
        let mut replacing = false;
        if let Some(old) = existing {
            match old {
                Ok(old) if old.digest == self.plan.digest => return Ok(Written::Unchanged),
                Ok(old) if !force => {
                    return Err(SweepError::Input(InputError::Usage(format!(
                        "{} holds a different sweep ({}; settings digest {}, this one {}); \
                         choose another --out or pass --force to replace it",
                        dir.display(),
                        describe_difference(&old, &self.plan),
                        old.digest,
                        self.plan.digest
                    ))))
                }
                Err(e) if !force => {
                    return Err(SweepError::Input(InputError::Usage(format!(
                        "{e}; pass --force to replace it with this sweep"
                    ))))
                }
                old => {
                    replacing = true;
                    let keep: Vec<(String, String)> =
                        self.points.iter().map(|p| (p.folder(), scenario_digest(p))).collect();
                    if let Ok(old) = old {
                        for e in read_manifest(dir, &old).unwrap_or_default() {
                            if !keep.contains(&(e.folder.clone(), e.scenario_digest.clone())) {
                                let d = dir.join(&e.folder);
                                if d.exists() {
                                    std::fs::remove_dir_all(&d).map_err(|e| io(&d, e))?;
                                    removed += 1;
                                }
                            }
                        }
                    }
                    let old_plan = dir.join("plan");
                    if old_plan.exists() {
                        std::fs::remove_dir_all(&old_plan).map_err(|e| io(&old_plan, e))?;
                    }
                }
            }
        }
        let plan_dir = dir.join("plan");
        std::fs::create_dir_all(&plan_dir).map_err(|e| io(&plan_dir, e))?;
        let put = |path: PathBuf, bytes: &[u8]| write_atomic(&path, bytes).map_err(|e| io(&path, e));
        put(plan_dir.join("source.toml"), self.source.as_bytes())?;
        for p in &self.points {
            put(plan_dir.join(format!("{}.toml", p.folder())), p.scenario.resolved().to_toml().as_bytes())?;
        }
        put(dir.join("manifest.tsv"), manifest_text(&self.plan, &self.points).as_bytes())?;
        // plan.json last: a folder with a plan.json holds a whole plan.
        let json = serde_json::to_string_pretty(&self.plan).expect("a plan serialises") + "\n";
        put(dir.join("plan.json"), json.as_bytes())?;
        Ok(if replacing { Written::Replaced(removed) } else { Written::New })
    }
}

/// What differs between two plans, in words, for the refusal message.
fn describe_difference(old: &Plan, new: &Plan) -> String {
    if old.axes != new.axes {
        let keys = |p: &Plan| p.axes.iter().map(|a| a.key.as_str()).collect::<Vec<_>>().join(" x ");
        format!("another grid: {} before, {} now", keys(old), keys(new))
    } else if old.set != new.set {
        format!("other --set overrides: [{}] before, [{}] now", old.set.join(" "), new.set.join(" "))
    } else if old.cheerios_version != new.cheerios_version {
        format!("planned by cheerios {}, this is {}", old.cheerios_version, new.cheerios_version)
    } else {
        format!("the scenario {} resolves differently", new.origin.display())
    }
}
