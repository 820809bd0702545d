//! `cheerios sweep --slurm DIR`: the Slurm scripts of a planned sweep. `DIR/sweep.sbatch` is
//! an array job (`--array=0-N`, `%M` with `--throttle M`) whose task K runs
//! `cheerios sweep --point K DIR`; `DIR/collect.sbatch` runs `cheerios sweep --collect DIR`,
//! submitted with `--dependency=afterany:` the array, so it runs when every task has ended,
//! however each ended. Slurm's own logs go to `DIR/slurm/`. With `--submit` both are passed
//! to `sbatch` and their job ids returned. Slurm is the scheduler; cheerios only makes each
//! point an idempotent unit of work, so a whole array may be resubmitted at any time.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::plan::Plan;
use super::SweepError;
use crate::error::InputError;

/// The `#SBATCH` keys cheerios writes itself and does not take from `--slurm-option`.
pub const RESERVED_KEYS: [&str; 5] = ["array", "dependency", "parsable", "wrap", "chdir"];

/// The two scripts written.
#[derive(Debug, Clone)]
pub struct Scripts {
    /// `DIR/sweep.sbatch`.
    pub array: PathBuf,
    /// `DIR/collect.sbatch`.
    pub collect: PathBuf,
}

/// Parses `--slurm-option KEY=VALUE` (KEY as in `sbatch --KEY=VALUE`, e.g. `time=02:00:00`,
/// `partition=long`, `mem=2G`; a KEY alone for a flag).
pub fn parse_option(spec: &str) -> Result<(String, Option<String>), InputError> {
    let (key, value) = match spec.split_once('=') {
        Some((k, v)) => (k.trim(), Some(v.trim().to_string())),
        None => (spec.trim(), None),
    };
    let usage = |m: String| InputError::Usage(format!("--slurm-option {spec}: {m}"));
    if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        return Err(usage(
            "expected KEY=VALUE with KEY an sbatch option name such as time or partition".into(),
        ));
    }
    let key = key.trim_start_matches('-').to_string();
    if RESERVED_KEYS.contains(&key.as_str()) {
        return Err(usage(format!("cheerios writes --{key} itself (the throttle is --throttle M)")));
    }
    if value.as_deref().is_some_and(|v| v.contains(['\n', '\r'])) {
        return Err(usage("the value holds a line break".into()));
    }
    Ok((key, value))
}

/// A shell word that stays one word whatever it holds.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Writes `sweep.sbatch` and `collect.sbatch` into `dir` for `exe` (the cheerios binary,
/// which must be at the same path on the compute nodes: a shared file system).
pub fn write_scripts(
    dir: &Path,
    plan: &Plan,
    options: &[(String, Option<String>)],
    throttle: Option<usize>,
    exe: &Path,
) -> Result<Scripts, SweepError> {
    if throttle == Some(0) {
        return Err(InputError::Usage("--throttle must be at least 1".into()).into());
    }
    let io = |p: &Path, e: std::io::Error| SweepError::Io(format!("cannot write {}: {e}", p.display()));
    let dir = std::fs::canonicalize(dir).map_err(|e| io(dir, e))?;
    let logs = dir.join("slurm");
    // Slurm does not create the folder of --output: a task whose log folder is missing fails.
    std::fs::create_dir_all(&logs).map_err(|e| io(&logs, e))?;
    let name =
        format!("cheerios-{}", plan.name.replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "_"));
    let lines = |defaults: &[(&str, String)]| sbatch_lines(options, defaults);
    let throttle = throttle.map(|m| format!("%{m}")).unwrap_or_default();
    let header = |what: &str| header(&dir, what);
    let array = header(&format!(
        "task K runs point K of {}; a finished point exits at once, so the array can be resubmitted whole",
        plan.points
    )) + &format!("#SBATCH --array=0-{}{throttle}\n", plan.points - 1)
        + &lines(&[
            ("job-name", name.clone()),
            ("output", logs.join("point-%a.out").display().to_string()),
            ("ntasks", "1".into()),
            ("cpus-per-task", "1".into()),
        ])
        + &format!(
            "exec {} sweep --point \"$SLURM_ARRAY_TASK_ID\" {}\n",
            quote(&exe.display().to_string()),
            quote(&dir.display().to_string())
        );
    let collect = header("the collect job, submitted to run after every task of the array")
        + &lines(&[
            ("job-name", format!("{name}-collect")),
            ("output", logs.join("collect-%j.out").display().to_string()),
            ("ntasks", "1".into()),
            ("cpus-per-task", "1".into()),
        ])
        + &format!(
            "exec {} sweep --collect {}\n",
            quote(&exe.display().to_string()),
            quote(&dir.display().to_string())
        );
    let scripts = Scripts { array: dir.join("sweep.sbatch"), collect: dir.join("collect.sbatch") };
    for (path, text) in [(&scripts.array, array), (&scripts.collect, collect)] {
        crate::io::atomic::write_bytes_atomically(path, text.as_bytes()).map_err(|e| io(path, e))?;
    }
    Ok(scripts)
}

/// The `#SBATCH` lines: each default whose key the user's `options` do not set, then the options.
fn sbatch_lines(options: &[(String, Option<String>)], defaults: &[(&str, String)]) -> String {
    let has = |k: &str| options.iter().any(|(key, _)| key == k);
    let mut t = String::new();
    for (k, v) in defaults {
        if !has(k) {
            t.push_str(&format!("#SBATCH --{k}={v}\n"));
        }
    }
    for (k, v) in options {
        match v {
            Some(v) => t.push_str(&format!("#SBATCH --{k}={v}\n")),
            None => t.push_str(&format!("#SBATCH --{k}\n")),
        }
    }
    t
}

/// A script's first lines: the shell and what wrote it, for what.
fn header(dir: &Path, what: &str) -> String {
    format!(
        "#!/bin/bash\n# Written by cheerios {} for the sweep in {}: {what} (docs/cluster.md).\n",
        crate::VERSION,
        dir.display()
    )
}

/// Submits the array job, then the collect job after it; returns their job ids.
pub fn submit(scripts: &Scripts) -> Result<(String, String), SweepError> {
    let sbatch = |args: &[&str]| -> Result<String, SweepError> {
        let out = Command::new("sbatch").arg("--parsable").args(args).output().map_err(|e| {
            SweepError::Io(format!("cannot run sbatch: {e} (is Slurm installed and sbatch on PATH?)"))
        })?;
        if !out.status.success() {
            return Err(SweepError::Io(format!(
                "sbatch {} failed ({}): {}",
                args.join(" "),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        // --parsable prints `ID` or `ID;CLUSTER`.
        let text = String::from_utf8_lossy(&out.stdout);
        let id = text.trim().split(';').next().unwrap_or_default().to_string();
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
            return Err(SweepError::Io(format!("sbatch printed no job id: `{}`", text.trim())));
        }
        Ok(id)
    };
    let array = sbatch(&[&scripts.array.display().to_string()])?;
    let collect =
        sbatch(&[&format!("--dependency=afterany:{array}"), &scripts.collect.display().to_string()])?;
    Ok((array, collect))
}
