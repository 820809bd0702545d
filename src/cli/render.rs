//! `cheerios render RUN_DIR --gif movie.gif`: an animated movie of a run from its frames.xyz,
//! with a progress bar; without --gif, a snapshot of the last frame.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{BAD_INPUT, FAILED};
use cheerios::plot::figures::snapshot_of_last_frame;
use cheerios::plot::movie::{render_gif, MovieOptions};

pub fn render_command(dir: &Path, gif: Option<PathBuf>, max_frames: usize, quiet: bool) -> ExitCode {
    let xyz = dir.join("frames.xyz");
    if !xyz.is_file() {
        eprintln!(
            "error: {}: missing; run the scenario with --set output.frames=true (and output.frame_interval)",
            xyz.display()
        );
        return ExitCode::from(BAD_INPUT);
    }
    let name = dir.file_name().map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    let Some(gif) = gif else {
        return match snapshot_of_last_frame(&xyz, &dir.join("snapshot"), &name) {
            Ok(files) => {
                files.iter().for_each(|f| println!("wrote {}", f.display()));
                ExitCode::SUCCESS
            }
            Err(e) => fail(&e),
        };
    };
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} rendering [{elapsed_precise}] {wide_bar} {pos}/{len} frames  ETA {eta}",
        )
        .expect("a valid template"),
    );
    let opts = MovieOptions { max_frames, ..MovieOptions::default() };
    let result = render_gif(&xyz, &gif, &name, &opts, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    match result {
        Ok(n) => {
            if !quiet {
                println!("wrote {} ({n} frames)", gif.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

/// A corrupt frames.xyz is bad input; anything else (a full disk) is a failure.
fn fail(e: &str) -> ExitCode {
    eprintln!("error: {e}");
    if e.contains("frames.xyz") {
        ExitCode::from(BAD_INPUT)
    } else {
        ExitCode::from(FAILED)
    }
}
