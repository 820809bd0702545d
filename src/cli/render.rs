//! `cheerios render RUN_DIR --gif movie.gif`: an animated movie of a run from its frames.xyz,
//! with a progress bar (a bare file name is written into the run folder, a path with a folder
//! where it says); without --gif, a snapshot of the last frame (snapshot.png/.svg in the run
//! folder, redrawn each time). An existing --gif file is kept unless --force. A 3D run folder
//! is drawn from surface.csv and bodies.csv: the top view of its height field and bodies.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{BAD_INPUT, FAILED};
use cheerios::plot::figures::snapshot_of_last_frame;
use cheerios::plot::movie::{render_gif, MovieOptions};
use cheerios::plot::slab::{draw_section, section_of, top_view};
use cheerios::plot::slab_data::SlabRun;
use cheerios::plot::slab_movie::render_slab_gif;

/// Fewest frames of a movie: one frame is a still (the snapshot is that).
pub const MIN_FRAMES: usize = 2;

pub fn render_command(
    dir: &Path,
    gif: Option<PathBuf>,
    max_frames: usize,
    body: Option<usize>,
    force: bool,
    quiet: bool,
) -> ExitCode {
    if gif.is_some() && max_frames < MIN_FRAMES {
        eprintln!("error: --max-frames must be at least {MIN_FRAMES} (a movie has two frames or more), got {max_frames}");
        return ExitCode::from(BAD_INPUT);
    }
    let name = dir.file_name().map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    if let Ok(true) = cheerios::ops::folder_is_3d(dir) {
        return render_3d(dir, gif, max_frames, body, force, quiet, &name);
    }
    if body.is_some() {
        eprintln!(
            "error: --body: {} is not a 3D run folder; --body picks the body a 3D run's cross-section goes through",
            dir.display()
        );
        return ExitCode::from(BAD_INPUT);
    }
    let xyz = dir.join("frames.xyz");
    if !xyz.is_file() {
        eprintln!(
            "error: {}: missing; run the scenario with --set output.frames=true (and output.frame_interval)",
            xyz.display()
        );
        return ExitCode::from(BAD_INPUT);
    }
    let Some(gif) = gif else {
        return match snapshot_of_last_frame(&xyz, &dir.join("snapshot"), &name) {
            Ok(files) => {
                files.iter().for_each(|f| println!("wrote {}", f.display()));
                ExitCode::SUCCESS
            }
            Err(e) => fail(&e),
        };
    };
    let gif = gif_path(dir, &gif);
    if let Err(e) = claim(&gif, force) {
        eprintln!("error: {e}");
        return ExitCode::from(if e.contains("--force") { BAD_INPUT } else { FAILED });
    }
    movie(&gif, max_frames, quiet, &|opts, progress| render_gif(&xyz, &gif, &name, opts, progress))
}

/// `render` of a 3D run folder: the top view of its height field and bodies (the snapshot at
/// the last output time with the cross-section through body `body`, or a movie of every
/// output time), from surface.csv and bodies.csv.
fn render_3d(
    dir: &Path,
    gif: Option<PathBuf>,
    max_frames: usize,
    body: Option<usize>,
    force: bool,
    quiet: bool,
    name: &str,
) -> ExitCode {
    if let Err(e) = SlabRun::check_files(dir) {
        eprintln!("error: {e}");
        return ExitCode::from(BAD_INPUT);
    }
    let Some(gif) = gif else {
        return snapshot_3d(dir, body, name);
    };
    if let Some(k) = body {
        eprintln!(
            "error: --body {k}: the cross-section is drawn with the snapshot (render without --gif); the movie \
             is the top view"
        );
        return ExitCode::from(BAD_INPUT);
    }
    let gif = gif_path(dir, &gif);
    if let Err(e) = claim(&gif, force) {
        eprintln!("error: {e}");
        return ExitCode::from(if e.contains("--force") { BAD_INPUT } else { FAILED });
    }
    movie(&gif, max_frames, quiet, &|opts, progress| render_slab_gif(dir, &gif, name, opts, progress))
}

/// The snapshot of a 3D run (snapshot.png/.svg, the top view) and its cross-section through
/// body `body` (section.png/.svg; default 0, none for a run without bodies), both at the last
/// output time. A body the run does not have is refused before anything is drawn.
fn snapshot_3d(dir: &Path, body: Option<usize>, name: &str) -> ExitCode {
    let run = match SlabRun::read(dir) {
        Ok(run) => run,
        Err(e) => return fail(&e),
    };
    let k = body.unwrap_or(0);
    let section = body.is_some() || !run.frame_at(None).bodies.is_empty();
    if section {
        if let Err(e) = section_of(&run, k, name) {
            eprintln!("error: --{e} (--body takes a body's index, the id column of bodies.csv)");
            return ExitCode::from(BAD_INPUT);
        }
    }
    let mut drawn = top_view(&run, None, &dir.join("snapshot"), name);
    if section {
        drawn = drawn.and_then(|mut files| {
            files.extend(draw_section(&run, k, &dir.join("section"), name)?);
            Ok(files)
        });
    }
    match drawn {
        Ok(files) => {
            files.iter().for_each(|f| println!("wrote {}", f.display()));
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

/// How a movie is drawn: options and progress callback in, frame count out.
type Render<'a> = &'a dyn Fn(&MovieOptions, &mut dyn FnMut(usize, usize)) -> Result<usize, String>;

/// Where `--gif` writes: a bare file name (`movie.gif`) goes into the run folder, beside the
/// run it shows; a path with a folder in it (`./movie.gif`, `out/movie.gif`, `/tmp/m.gif`) is
/// taken as given, relative to the current directory (README, "render").
fn gif_path(dir: &Path, gif: &Path) -> PathBuf {
    let bare = gif.parent().is_none_or(|p| p.as_os_str().is_empty()) && !gif.starts_with(".");
    if bare {
        dir.join(gif)
    } else {
        gif.to_path_buf()
    }
}

/// Draws the movie into `gif` (claimed) with a progress bar; a failed movie is removed.
fn movie(gif: &Path, max_frames: usize, quiet: bool, render: Render) -> ExitCode {
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} rendering [{elapsed_precise}] {wide_bar} {pos}/{len} frames  ETA {eta}",
        )
        .expect("a valid template"),
    );
    let opts = MovieOptions { max_frames, ..MovieOptions::default() };
    let result = render(&opts, &mut |done, total| {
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
        Err(e) => {
            // A half-written movie is no movie: it goes, and the message says so.
            // Only a regular file is removed (never a device such as /dev/full).
            let removed = gif.metadata().is_ok_and(|m| m.is_file()) && std::fs::remove_file(gif).is_ok();
            fail(&format!(
                "{}{}",
                sentence(&e),
                if removed { format!(" ({} removed)", gif.display()) } else { String::new() }
            ))
        }
    }
}

/// Makes sure the movie can be written where asked before any frame is drawn: an existing
/// file is refused without `force`, and a missing folder or a read-only one is reported as a
/// sentence with the path (the plotting library would report `IOError(Os { .. })`).
fn claim(gif: &Path, force: bool) -> Result<(), String> {
    let mut open = std::fs::OpenOptions::new();
    open.write(true);
    if force {
        open.create(true).truncate(true);
    } else {
        open.create_new(true);
    }
    match open.open(gif) {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            Err(format!("{}: already exists; give --force to replace it", gif.display()))
        }
        Err(e) => Err(format!("cannot write {}: {e}", gif.display())),
    }
}

/// The plotting library's errors carry Rust debug text (`IOError(Os { code: 28, kind:
/// StorageFull, message: "No space left on device" })`): keep the system's message only.
fn sentence(e: &str) -> String {
    let (Some(io), Some(m)) = (e.find("Os {"), e.find("message: \"")) else {
        return e.to_string();
    };
    let message = e[m + "message: \"".len()..].split('"').next().unwrap_or_default();
    // What comes before the library's text is the path ("movie.gif: Drawing backend error: ").
    let path = e[..io].split(": ").next().unwrap_or_default();
    if path.contains('(') {
        return format!("cannot write: {message}");
    }
    format!("cannot write {path}: {message}")
}

/// A corrupt frames.xyz (or a 3D run's surface.csv, bodies.csv, summary.json) is bad input;
/// anything else (a full disk) is a failure.
fn fail(e: &str) -> ExitCode {
    eprintln!("error: {e}");
    if ["frames.xyz", "surface.csv", "bodies.csv", "summary.json", "checksums.json"]
        .iter()
        .any(|f| e.contains(f))
    {
        ExitCode::from(BAD_INPUT)
    } else {
        ExitCode::from(FAILED)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_io_errors_become_a_sentence_with_the_path() {
        let raw = "out/movie.gif: Drawing backend error: IOError(Os { code: 28, kind: StorageFull, \
                   message: \"No space left on device\" })";
        assert_eq!(sentence(raw), "cannot write out/movie.gif: No space left on device");
        let gif = "/dev/full: GifEncodingError(Io(Os { code: 28, kind: StorageFull, message: \"No space \
                   left on device\" }))";
        assert_eq!(sentence(gif), "cannot write /dev/full: No space left on device");
        assert_eq!(sentence("frames.xyz: line 3: bad"), "frames.xyz: line 3: bad");
    }
}
