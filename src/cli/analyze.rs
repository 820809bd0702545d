//! `cheerios analyze RUN_DIR`: measures a run folder, writes `analysis.json` and the figures
//! that fit the run (profile for one cylinder; Figs. 2C and 2D for two; Fig. 3 for more).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{BAD_INPUT, FAILED};
use cheerios::analysis::lone::analyze_run;
use cheerios::analysis::slab::{analyze_slab_folder, SlabReference};
use cheerios::analysis::Analysis;
use cheerios::plot::figures;

use super::slab_print::print_slab;

pub fn analyze_command(dir: &Path, reference: Option<PathBuf>, quiet: bool) -> ExitCode {
    if let Ok(true) = cheerios::ops::folder_is_3d(dir) {
        return analyze_3d(dir, reference.as_deref(), quiet);
    }
    let a = match analyze_run(dir, reference.as_deref()) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let json = serde_json::to_string_pretty(&a).expect("an analysis serialises");
    let out = dir.join("analysis.json");
    // Atomically (temporary file, fsync, rename): a full disk leaves the old analysis.json or
    // none, never a torn one, and the error is the system's, naming the file.
    if let Err(e) = cheerios::io::atomic::write_bytes_atomically(&out, (json + "\n").as_bytes()) {
        eprintln!("error: cannot write {}: {e}", out.display());
        return ExitCode::from(FAILED);
    }
    let drawn = match figures::draw_for_run(&a, dir) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: drawing the figures of {}: {e}", dir.display());
            return ExitCode::from(FAILED);
        }
    };
    if !quiet {
        print_analysis(&a);
        for p in drawn {
            println!("  figure     {}", p.display());
        }
        println!("  wrote      {}", out.display());
    }
    ExitCode::SUCCESS
}

/// A 3D run folder: `analysis::slab`'s parts, each printed in a few lines, and the figures
/// that fit them (`figures::draw_for_slab`).
fn analyze_3d(dir: &Path, reference: Option<&Path>, quiet: bool) -> ExitCode {
    let analysed = reference
        .map(SlabReference::read)
        .transpose()
        .and_then(|lone| analyze_slab_folder(dir, lone.as_ref()));
    let a = match analysed {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let json = serde_json::to_string_pretty(&a).expect("an analysis serialises");
    let out = dir.join("analysis.json");
    if let Err(e) = cheerios::io::atomic::write_bytes_atomically(&out, (json + "\n").as_bytes()) {
        eprintln!("error: cannot write {}: {e}", out.display());
        return ExitCode::from(FAILED);
    }
    let drawn = match figures::draw_for_slab(&a, dir) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: drawing the figures of {}: {e}", dir.display());
            return ExitCode::from(FAILED);
        }
    };
    if !quiet {
        print_slab(dir, &a);
        for p in drawn {
            println!("  figure       {}", p.display());
        }
        println!("  wrote        {}", out.display());
    }
    ExitCode::SUCCESS
}

fn print_analysis(a: &Analysis) {
    let p = &a.reference.profile;
    println!("analysis of {} ({} cylinder(s), t = {:.2})", a.run, a.cylinders, a.final_time);
    let w = &p.window_sensitivity;
    println!(
        "  profile    ({}) Lc = {:.4} ± {:.4}, A = {:.5} ± {:.5}, R^2 = {:.5} over d in [{:.2}, {:.2}] ({} points)",
        a.reference.source,
        p.fit.decay_length,
        p.fit.decay_length_se,
        p.fit.amplitude,
        p.fit.amplitude_se,
        p.fit.r_squared,
        p.window[0],
        p.window[1],
        p.fit.points
    );
    println!(
        "  window     spread over {} other windows: Lc {:.4}-{:.4}, A {:.5}-{:.5} (± is the fit's standard error)",
        w.variants.len(),
        w.decay_length_range[0],
        w.decay_length_range[1],
        w.amplitude_range[0],
        w.amplitude_range[1]
    );
    println!(
        "  contact    {} beads within |x - x_c| <= {:.2}; lone settling depth {:.5}",
        p.contact_zone.beads, p.contact_zone.half_width, p.settling_depth
    );
    for c in &a.settling {
        println!(
            "  cylinder {} x = {:.3}, settling depth {:.5}, centre {:.4} above the unloaded surface",
            c.id, c.x, c.settling_depth, c.centre_height
        );
    }
    if let Some(l) = &a.coalescence {
        println!(
            "  Fig. 2D    slope {:.5e} ± {:.1e} (R^2 = {:.5}) over t in [{:.1}, {:.1}], predicted {:.5e}",
            l.fit.slope, l.fit.slope_se, l.fit.r_squared, l.window[0], l.window[1], l.predicted_slope
        );
        println!(
            "  Fig. 2D    measured/predicted {:.4} ± {:.4} ({:.4}-{:.4} over the Lc fit windows)",
            l.slope_ratio, l.slope_ratio_se, l.slope_ratio_window_range[0], l.slope_ratio_window_range[1]
        );
    }
    if let Some(c) = &a.clusters {
        for e in &c.events {
            println!("  t = {:9.2}  cluster of {} forms: {:?}", e.t, e.size, e.members);
        }
        println!(
            "  final      {} cluster(s), outcome {}",
            c.final_clusters,
            a.outcome.as_deref().unwrap_or("?")
        );
    }
    for n in &a.notes {
        println!("  note       {n}");
    }
}
