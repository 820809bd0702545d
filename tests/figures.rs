//! Every figure is produced, non-empty and of the expected pixel size: Fig. 2B from a single
//! run, Figs. 2C, 2D and 3 from a short pair run, a snapshot and a GIF from frames.xyz.

mod common;

use cheerios::analysis::lone::analyze_run;
use cheerios::plot::figures::draw_for_run;
use cheerios::plot::movie::{render_gif, MovieOptions};
use cheerios::plot::FIGURE_SIZE;

/// A pair 3 apart coalesces in a few hundred time units (a few seconds), past the lone
/// reference's settling time that Fig. 2C needs; frames every 50 give a short movie.
#[test]
fn figures_of_a_pair_run_have_their_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("pair");
    common::run_into(
        &common::scenario_path("pair.toml"),
        &run,
        &["cylinders.gap=3", "output.frames=true", "output.frame_interval=50"],
    );
    let a = analyze_run(&run, None).unwrap();
    let files = draw_for_run(&a, &run).unwrap();
    for stem in ["fig2b_profile", "fig2c_depth", "fig2d_coalescence", "fig3_spacetime"] {
        let png = run.join(format!("{stem}.png"));
        assert!(files.contains(&png), "{stem} not drawn");
        assert_eq!(common::png_size(&png), FIGURE_SIZE, "{stem}");
        let svg = std::fs::read_to_string(run.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.len() > 1000, "{stem}.svg");
    }
    // The snapshot keeps equal scales in x and y: its height follows the shown region.
    let (w, h) = common::png_size(&run.join("snapshot.png"));
    assert_eq!(w, FIGURE_SIZE.0);
    assert!(h > 300 && h < w, "snapshot {w}x{h}");

    let gif = run.join("movie.gif");
    let opts = MovieOptions { width: 480, max_frames: 5, frame_delay_ms: 50 };
    let mut calls = 0;
    let n = render_gif(&run.join("frames.xyz"), &gif, "pair", &opts, &mut |_, _| calls += 1).unwrap();
    assert!((2..=6).contains(&n) && calls == n, "{n} frames, {calls} progress calls");
    let b = std::fs::read(&gif).unwrap();
    assert_eq!(&b[..3], b"GIF");
    assert_eq!(u16::from_le_bytes([b[6], b[7]]) as u32, 480);
}

/// `cheerios render` on a folder without frames.xyz is bad input (exit 2, file named).
#[test]
fn render_without_frames_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario_path("single.toml"), dir.path(), &["run.duration=1"]);
    let (code, _, err) = common::cheerios(&["render", dir.path().to_str().unwrap(), "--gif", "x.gif"]);
    assert_eq!(code, 2);
    assert!(err.contains("frames.xyz"), "{err}");
}
