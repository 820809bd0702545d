//! One sweep point as an idempotent unit of work (`cheerios sweep --point K DIR`, and each
//! point of an in-process sweep): a finished point is left as it is; otherwise the point's
//! lock is taken (`lock.rs`), the run goes into a work folder of its own attempt
//! (`DIR/.work/partial/<folder>.<attempt>/`), every file of the result is recorded (size and
//! FNV-1a digest, `sweep-point.json`) and fsynced, and the whole folder is renamed into
//! place. A rename onto a folder that already holds a result fails, so two processes that
//! run the same point leave one result, whole; a result whose files no longer match their
//! record (damaged after it finished) does not count as finished and is run again.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::lock::{self, Acquired, Holder};
use super::types::{planned_steps, read_row_at, Monitor, Point};
use crate::dynamics::{Dim2, Dim3};
use crate::io::atomic::write_bytes_atomically as write_atomic;
use crate::io::checkpoint::{has_checkpoint, CHECKPOINT_FILE};
use crate::io::seal::{digest_file, digest_folder, FileDigest};
use crate::io::{RunFolder, StopFlag};
use crate::ops::{resume_run_of, FolderRun, RunControl};
use crate::util::sync_dir;
use crate::RunError;
use crate::Simulation;

/// The record of a placed result, `<folder>/sweep-point.json`.
pub const RECORD: &str = "sweep-point.json";

/// `sweep-point.json`: what the result held when it was placed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Point index.
    pub point: usize,
    /// FNV-1a of the resolved scenario the point ran.
    pub scenario_digest: String,
    /// `finished` or `failed` (summary.json's status).
    pub status: String,
    /// Every file of the result but this record, by name.
    pub files: Vec<FileDigest>,
}

/// What a point's folder holds.
#[derive(Debug, Clone, PartialEq)]
pub enum State {
    /// No result.
    Missing,
    /// A whole result of a finished run.
    Finished,
    /// A whole result of a run that failed (summary.json says why; run again by `--point`).
    Failed(String),
    /// Something that is not a whole result of this point (why): run again by `--point`.
    Damaged(String),
}

/// What `run_point` did.
#[derive(Debug, Clone, PartialEq)]
pub enum Done {
    /// The point was finished already: nothing run.
    Kept,
    /// A live process holds the point's lock: left to it.
    Busy(Option<Holder>),
    /// Ran; its state now.
    Ran(State),
    /// A signal (its number) stopped it, or came before it started: its work folder keeps
    /// the checkpoint and the `interrupted` summary, and the next attempt resumes from it.
    Interrupted(i32),
}

/// The stop flag of this process's points (`stop_with`); none: signals are not handled.
static STOP: std::sync::OnceLock<StopFlag> = std::sync::OnceLock::new();

/// Makes this process's points stop on `flag` (raised by the CLI's SIGINT/SIGTERM handlers):
/// each running point writes a checkpoint and an `interrupted` summary into its work folder,
/// so a Slurm preemption loses at most the steps since the signal. The first flag stays.
pub fn stop_with(flag: StopFlag) {
    let _ = STOP.set(flag);
}

/// The signal that asked this process's points to stop, if one did.
fn stop_requested() -> Option<i32> {
    STOP.get().and_then(StopFlag::requested)
}

/// How a point's run is controlled: the process's stop flag, its share of kernel threads.
fn control() -> RunControl {
    RunControl { stop: STOP.get().cloned(), threads: kernel_threads() }
}

/// Folder of the sweep's machinery: locks, work folders of running attempts, and results
/// being replaced.
fn work_root(p: &Point) -> PathBuf {
    p.dir.parent().unwrap_or(Path::new(".")).join(".work")
}

/// The state of the point in `dir` whose resolved scenario has digest `scenario_digest`.
pub fn state_of(dir: &Path, scenario_digest: &str) -> State {
    if !dir.exists() {
        return State::Missing;
    }
    let record: Record = match crate::io::read::read_text(&dir.join(RECORD), crate::io::read::JSON_CAP) {
        Ok(text) => match serde_json::from_str(&text) {
            Ok(r) => r,
            Err(e) => return State::Damaged(format!("{RECORD} is unreadable ({e})")),
        },
        Err(_) => return State::Damaged(format!("no {RECORD}: not a result placed by a sweep")),
    };
    if record.scenario_digest != scenario_digest {
        return State::Damaged("it holds a run of another scenario".into());
    }
    for f in &record.files {
        match digest_file(&dir.join(&f.name)) {
            Err(e) => return State::Damaged(format!("{}: {e}", f.name)),
            Ok((bytes, digest)) if bytes != f.bytes || digest != f.fnv1a64 => {
                return State::Damaged(format!(
                    "{} changed after the point finished ({bytes} bytes, {} recorded)",
                    f.name, f.bytes
                ))
            }
            Ok(_) => {}
        }
    }
    if record.status == "finished" {
        State::Finished
    } else {
        let error = read_row_at(0, &[], dir).and_then(|r| r.error).unwrap_or_default();
        State::Failed(error)
    }
}

/// The state of point `p`'s folder.
pub fn state(p: &Point) -> State {
    state_of(&p.dir, &super::plan::scenario_digest(p))
}

/// Runs point `p` unless it is finished or another live process runs it (module docs).
pub fn run_point(p: &Point, monitor: &dyn Monitor) -> std::io::Result<Done> {
    if state(p) == State::Finished {
        return Ok(Done::Kept);
    }
    if let Some(signal) = stop_requested() {
        return Ok(Done::Interrupted(signal));
    }
    let root = work_root(p);
    let (locks, partial) = (root.join("locks"), root.join("partial"));
    std::fs::create_dir_all(&locks)?;
    std::fs::create_dir_all(&partial)?;
    let me = Holder::me();
    let lock = match lock::acquire(&locks.join(format!("{}.lock", p.folder())), &me)? {
        Acquired::Taken(lock) => lock,
        Acquired::Held(holder) => return Ok(Done::Busy(holder)),
    };
    if let Some(why) = &lock.took_over {
        monitor.took_over(&p.folder(), why);
    }
    // Another process may have placed the result between the first look and the lock.
    if state(p) == State::Finished {
        lock.release();
        return Ok(Done::Kept);
    }
    let work = partial.join(format!("{}.{}", p.folder(), me.attempt));
    // The one place where an interrupted point continues: every earlier attempt's work folder
    // of this point is dead (we hold the lock); the newest one holding a checkpoint becomes
    // this attempt's and resumes from it, the others are removed. A checkpoint that cannot be
    // resumed (damaged, another version) is dropped and the point runs from scratch.
    if let Some(earlier) = newest_resumable(&partial, &p.folder())? {
        std::fs::rename(&earlier, &work)?;
    }
    clear_earlier_attempts(&partial, &p.folder(), &work)?;
    if !(has_checkpoint(&work) && resume_into(p, &work, monitor)) {
        run_into(p, &work, monitor);
    }
    if let Some(signal) = stop_requested().filter(|_| has_checkpoint(&work)) {
        // Not a result: the work folder stays in `partial/`, resumed by the next attempt.
        lock.release();
        return Ok(Done::Interrupted(signal));
    }
    let state = finish(p, &work, &root);
    lock.release();
    Ok(Done::Ran(state?))
}

/// The earlier attempt at this point with the newest checkpoint, if any holds one.
fn newest_resumable(partial: &Path, folder: &str) -> std::io::Result<Option<PathBuf>> {
    let prefix = format!("{folder}.");
    let mut best: Option<(std::time::SystemTime, PathBuf)> = None;
    for entry in std::fs::read_dir(partial)? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if !name.starts_with(&prefix) || !has_checkpoint(&path) {
            continue;
        }
        let written = std::fs::metadata(path.join(CHECKPOINT_FILE))?.modified()?;
        if best.as_ref().is_none_or(|(t, _)| written > *t) {
            best = Some((written, path));
        }
    }
    Ok(best.map(|(_, p)| p))
}

/// Continues the point's run from the checkpoint in `work`; false when it cannot be resumed
/// (the folder is then cleared for a fresh run).
fn resume_into(p: &Point, work: &Path, monitor: &dyn Monitor) -> bool {
    let resumed =
        if p.scenario.is_3d() { resume_of::<Dim3>(work, monitor) } else { resume_of::<Dim2>(work, monitor) };
    match resumed {
        None => {
            let _ = std::fs::remove_dir_all(work);
            false
        }
        Some(reached) => {
            monitor.steps(planned_steps(p).saturating_sub(reached));
            true
        }
    }
}

/// `resume_run_of` in dimension `D`, counting its steps into `monitor`: the step it reached,
/// or None when the checkpoint cannot be resumed. A run that fails after resuming writes its
/// own failed summary, as a fresh one does.
fn resume_of<D: FolderRun>(work: &Path, monitor: &dyn Monitor) -> Option<u64> {
    let mut reported = None;
    let mut progress = |sim: &Simulation<D>| {
        let from = *reported.get_or_insert(sim.step_count());
        monitor.steps(sim.step_count() - from);
        reported = Some(sim.step_count());
    };
    match resume_run_of::<D>(work, &control(), &mut [], &mut progress) {
        Err(RunError::Resume { .. }) => None,
        _ => Some(reported.unwrap_or(0)),
    }
}

/// Kernel threads per point asked for by `sweep --threads` (0: not asked).
static KERNEL_THREADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Every point this process runs from now on uses `threads` kernel threads (None: the share
/// below). `cheerios sweep --threads` and `bench --sweep` set it; the bits do not depend on it.
pub fn set_kernel_threads(threads: Option<usize>) {
    KERNEL_THREADS.store(threads.unwrap_or(0), std::sync::atomic::Ordering::Relaxed);
}

/// Unless `set_kernel_threads` said otherwise, points run side by side share the cores: each
/// gets its share of kernel threads (one, when a sweep runs a point per core; spinning bands
/// on a taken core cost far more than they give); a point run alone (`--point`, a Slurm task)
/// gets the engine's choice for its gel (None: `kernel::auto_threads`).
fn kernel_threads() -> Option<usize> {
    match KERNEL_THREADS.load(std::sync::atomic::Ordering::Relaxed) {
        0 => {
            let cores = crate::util::cores();
            rayon::current_thread_index().map(|_| (cores / rayon::current_num_threads()).max(1))
        }
        t => Some(t),
    }
}

/// Removes the work folders of earlier attempts at this point.
fn clear_earlier_attempts(partial: &Path, folder: &str, keep: &Path) -> std::io::Result<()> {
    let prefix = format!("{folder}.");
    for entry in std::fs::read_dir(partial)? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.starts_with(&prefix) && path != keep {
            std::fs::remove_dir_all(&path)?;
        }
    }
    Ok(())
}

/// One run of the point into `work` (a run that cannot start leaves a failed summary), in
/// the scenario's dimension.
fn run_into(p: &Point, work: &Path, monitor: &dyn Monitor) {
    let fail = |message: String| {
        let _ = std::fs::create_dir_all(work);
        let text = serde_json::json!({ "status": "failed", "error": message }).to_string();
        let _ = write_atomic(&work.join("summary.json"), text.as_bytes());
    };
    let built = if p.scenario.is_3d() {
        p.scenario.slab_simulation().map(|mut sim| {
            if let Some(t) = kernel_threads() {
                sim.set_threads(t);
            }
            run_built(p, work, &mut sim, monitor).map_err(fail)
        })
    } else {
        p.scenario
            .simulation_on(kernel_threads())
            .map(|mut sim| run_built(p, work, &mut sim, monitor).map_err(fail))
    };
    if let Err(e) = built {
        fail(e.to_string());
    }
}

/// `sim`, built from the point's scenario, run into a new run folder at `work`; Err when the
/// folder cannot be made.
fn run_built<D: FolderRun>(
    p: &Point,
    work: &Path,
    sim: &mut Simulation<D>,
    monitor: &dyn Monitor,
) -> Result<(), String> {
    let folder = RunFolder::create(work, true)?;
    let mut reported = 0;
    let mut progress = |sim: &Simulation<D>| {
        monitor.steps(sim.step_count() - reported);
        reported = sim.step_count();
    };
    // A failed run writes its own summary.json (status "failed", the error).
    let _ = crate::ops::execute(&folder, &p.scenario, sim, &control(), &mut [], &mut progress);
    monitor.steps(planned_steps(p).saturating_sub(reported));
    Ok(())
}

/// Records and fsyncs the result in `work`, then renames it into place (module docs).
fn finish(p: &Point, work: &Path, root: &Path) -> std::io::Result<State> {
    let status = read_row_at(p.index, &p.values, work).map(|r| r.status).unwrap_or_default();
    if status.is_empty() {
        // Not even a failed summary (the folder could not be written): nothing to place.
        let _ = std::fs::remove_dir_all(work);
        return Ok(State::Damaged("the run wrote no summary.json".into()));
    }
    let files = digest_folder(work, &[RECORD])?;
    let record = Record { point: p.index, scenario_digest: super::plan::scenario_digest(p), status, files };
    let json = serde_json::to_string_pretty(&record).expect("a record serialises") + "\n";
    write_atomic(&work.join(RECORD), json.as_bytes())?;
    sync_dir(work);
    match state(p) {
        // Someone else's result is in place already: ours is the same run, discarded.
        State::Finished => {
            std::fs::remove_dir_all(work)?;
            return Ok(State::Finished);
        }
        State::Missing => {}
        // Not a whole result of this point: moved aside, then removed.
        _ => {
            let trash = root.join("trash");
            std::fs::create_dir_all(&trash)?;
            let aside = trash.join(work.file_name().unwrap_or_default());
            if std::fs::rename(&p.dir, &aside).is_ok() {
                let _ = std::fs::remove_dir_all(&aside);
            }
        }
    }
    if let Err(e) = std::fs::rename(work, &p.dir) {
        if !p.dir.exists() {
            return Err(e);
        }
        // A result was placed in the meantime (a rename onto a non-empty folder fails).
        let _ = std::fs::remove_dir_all(work);
    }
    sync_dir(p.dir.parent().unwrap_or(Path::new(".")));
    Ok(state(p))
}
