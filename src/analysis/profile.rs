//! The surface profile around one cylinder and its decay length (docs/model.md, "Observables"):
//! contact zone, fit window, the fit of `xi = -A exp(-d / Lc)` with the standard errors of A
//! and Lc, the same fit over shifted windows (the window sensitivity), the local decay length
//! along d, and the settling depth (the dent under a cylinder).

use serde::Serialize;

use super::fit::{fit_exponential, local_decay_length, ExpFit};
use crate::compute::SurfacePoint;
use crate::force::coupling::wall_energy;

/// A cylinder as the analysis needs it.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Disk {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Radius R.
    pub radius: f64,
    /// Gel-cylinder length scale sigma.
    pub sigma: f64,
    /// Cutoff of the gel-cylinder wall.
    pub cutoff: f64,
    /// Weight.
    pub weight: f64,
}

/// The beads that feel more than `CONTACT_FRACTION` of the largest per-bead cylinder force.
pub const CONTACT_FRACTION: f64 = 0.01;

/// The default window ends at this fraction of the distance to the nearest wall (docs/model.md:
/// "half the distance to the nearest wall").
pub const END_FRACTION: f64 = 0.5;

/// Window sensitivity: the window starting this many top-row beads (lattice spacings) further
/// out on each side than the default start, the default end kept...
pub const START_SHIFTS: [usize; 3] = [1, 2, 3];
/// ...and the window ending at these fractions of the wall distance, the default start kept.
pub const END_FRACTIONS: [f64; 2] = [0.4, 0.6];

/// The fit over one alternative window.
#[derive(Debug, Clone, Serialize)]
pub struct WindowVariant {
    /// Beads dropped at the start of the default window on each side (one lattice spacing each).
    pub start_shift: usize,
    /// End of the window as a fraction of the distance to the nearest wall.
    pub end_fraction: f64,
    /// [first d used, last d allowed].
    pub window: [f64; 2],
    /// The fit over this window.
    pub fit: ExpFit,
}

/// How much Lc and A move when the window moves (docs/analysis.md, "Uncertainty of Lc").
#[derive(Debug, Clone, Serialize)]
pub struct WindowSensitivity {
    /// One entry per alternative window (`START_SHIFTS`, then `END_FRACTIONS`); a window left
    /// with fewer than 3 points is skipped.
    pub variants: Vec<WindowVariant>,
    /// [smallest, largest] Lc over the default window and every variant: the window spread.
    pub decay_length_range: [f64; 2],
    /// The same for A.
    pub amplitude_range: [f64; 2],
}

impl WindowSensitivity {
    /// The largest distance of a variant's Lc from `lc` (the default window's).
    pub fn decay_length_deviation(&self, lc: f64) -> f64 {
        (self.decay_length_range[1] - lc).max(lc - self.decay_length_range[0])
    }
}

/// The top-row beads the cylinder pushes on (more than `CONTACT_FRACTION` of the largest push).
#[derive(Debug, Clone, Serialize)]
pub struct ContactZone {
    /// Number of contact beads.
    pub beads: usize,
    /// Largest |x - x_c| of a contact bead.
    pub half_width: f64,
    /// The largest wall force on a top-row bead.
    pub max_bead_force: f64,
}

/// The surface profile around one cylinder, analysed.
#[derive(Debug, Clone, Serialize)]
pub struct ProfileAnalysis {
    /// The cylinder's centre x.
    pub cylinder_x: f64,
    /// The beads it pushes on, left out of the fit.
    pub contact_zone: ContactZone,
    /// Fit window in d = |x - x_c|: from the first bead outside the contact zone (the farther
    /// of the two sides, so the window is the same on both) to half the distance to the nearest
    /// wall.
    pub window: [f64; 2],
    /// The fit of `xi = -A exp(-d / Lc)` over `window`.
    pub fit: ExpFit,
    /// The fit over shifted windows.
    pub window_sensitivity: WindowSensitivity,
    /// (d, -xi / xi') along the profile, both sides, sorted by d.
    pub local_decay_length: Vec<(f64, f64)>,
    /// Depth of the dent under the cylinder, -xi(x_c) (linear interpolation of the top row).
    pub settling_depth: f64,
    /// (x - x_c, xi) of every top-row bead, for plots.
    pub points: Vec<(f64, f64)>,
}

/// Analyses the profile around `disk`. `width` is the gel width; with `periodic` walls the
/// nearest "wall" is the midpoint to the next periodic image, W/2 away.
pub fn analyse_profile(
    surface: &[SurfacePoint],
    disk: &Disk,
    width: f64,
    periodic: bool,
) -> Result<ProfileAnalysis, String> {
    if surface.len() < 5 {
        return Err(format!("only {} surface beads", surface.len()));
    }
    let (contact_zone, contact) = contact_zone(surface, disk)?;
    let d_min = window_start(surface, disk, &contact, contact_zone.half_width);
    let wall = if periodic { 0.5 * width } else { disk.x.min(width - disk.x) };
    let d_max = END_FRACTION * wall;
    if !(d_min.is_finite() && d_max > d_min) {
        return Err(format!(
            "the fit window is empty: the contact zone reaches d = {d_min:.2}, half the distance to the \
             nearest wall is {d_max:.2}"
        ));
    }
    let fit = fit_window(surface, disk.x, d_min, 0, d_max)
        .ok_or_else(|| format!("the fit failed on the window {d_min:.2} <= d <= {d_max:.2}"))?
        .0;
    Ok(ProfileAnalysis {
        cylinder_x: disk.x,
        contact_zone,
        window: [d_min, d_max],
        fit,
        window_sensitivity: window_sensitivity(surface, disk.x, d_min, wall, &fit),
        local_decay_length: local_decay_profile(surface, disk.x),
        settling_depth: settling_depth(surface, disk.x),
        points: surface.iter().map(|p| (p.x - disk.x, p.xi)).collect(),
    })
}

/// The contact zone of `disk` and which beads are in it; an error when no bead feels the
/// cylinder at all.
fn contact_zone(surface: &[SurfacePoint], disk: &Disk) -> Result<(ContactZone, Vec<bool>), String> {
    let force: Vec<f64> = surface
        .iter()
        .map(|p| {
            let r = ((p.x - disk.x).powi(2) + (p.y - disk.y).powi(2)).sqrt();
            if r < disk.cutoff {
                wall_energy(disk.sigma, disk.cutoff, r).1
            } else {
                0.0
            }
        })
        .collect();
    let max_force = force.iter().cloned().fold(0.0, f64::max);
    if max_force <= 0.0 {
        return Err(format!(
            "no bead within the cutoff of the cylinder at x = {:.3}: it is not on the gel",
            disk.x
        ));
    }
    let contact: Vec<bool> = force.iter().map(|&f| f > CONTACT_FRACTION * max_force).collect();
    let half_width = surface
        .iter()
        .zip(&contact)
        .filter(|(_, &c)| c)
        .map(|(p, _)| (p.x - disk.x).abs())
        .fold(0.0, f64::max);
    let beads = contact.iter().filter(|&&c| c).count();
    Ok((ContactZone { beads, half_width, max_bead_force: max_force }, contact))
}

/// The start of the default fit window: the first bead outside the contact zone on each
/// side, the farther of the two.
fn window_start(surface: &[SurfacePoint], disk: &Disk, contact: &[bool], half_width: f64) -> f64 {
    let first_outside = |right: bool| {
        surface
            .iter()
            .zip(contact)
            .filter(|(p, &c)| !c && ((p.x > disk.x) == right) && (p.x - disk.x).abs() > half_width)
            .map(|(p, _)| (p.x - disk.x).abs())
            .fold(f64::INFINITY, f64::min)
    };
    first_outside(true).max(first_outside(false))
}

/// The fit over every alternative window (`START_SHIFTS`, then `END_FRACTIONS` of the wall
/// distance `wall`) and the spread of Lc and A over them and the default window's `fit`.
fn window_sensitivity(
    surface: &[SurfacePoint],
    xc: f64,
    d_min: f64,
    wall: f64,
    fit: &ExpFit,
) -> WindowSensitivity {
    let mut variants = Vec::new();
    let shifted = START_SHIFTS.iter().map(|&k| (k, END_FRACTION));
    for (k, f) in shifted.chain(END_FRACTIONS.iter().map(|&f| (0, f))) {
        if let Some(v) = fit_window(surface, xc, d_min, k, f * wall) {
            variants.push(WindowVariant { start_shift: k, end_fraction: f, window: v.1, fit: v.0 });
        }
    }
    let range = |g: fn(&ExpFit) -> f64| {
        variants.iter().map(|v| g(&v.fit)).fold([g(fit), g(fit)], |[lo, hi], x| [lo.min(x), hi.max(x)])
    };
    WindowSensitivity {
        decay_length_range: range(|f| f.decay_length),
        amplitude_range: range(|f| f.amplitude),
        variants,
    }
}

/// The local decay length along both sides of the profile around `xc`, sorted by d.
fn local_decay_profile(surface: &[SurfacePoint], xc: f64) -> Vec<(f64, f64)> {
    let mut local = Vec::new();
    for right in [true, false] {
        let (sd, sxi): (Vec<f64>, Vec<f64>) = sorted_side(surface, xc, right).into_iter().unzip();
        local.extend(local_decay_length(&sd, &sxi));
    }
    local.sort_by(|a, b| a.0.total_cmp(&b.0));
    local
}

/// The fit over d_min <= d <= d_max with the first `skip` beads of each side dropped (each
/// side's beads are one lattice spacing apart, so the start moves out by `skip` spacings),
/// and the window [first d used, d_max]. None when fewer than 3 points remain or the fit fails.
fn fit_window(
    surface: &[SurfacePoint],
    xc: f64,
    d_min: f64,
    skip: usize,
    d_max: f64,
) -> Option<(ExpFit, [f64; 2])> {
    let in_window = |d: f64| d >= d_min - 1e-12 && d <= d_max + 1e-12;
    // Each side's start: its (skip + 1)-th bead inside the window (none: the side is left out).
    let start_of = |right: bool| {
        let side = sorted_side(surface, xc, right);
        side.into_iter().map(|q| q.0).filter(|&d| in_window(d)).nth(skip).unwrap_or(f64::INFINITY)
    };
    let (right_start, left_start) = (start_of(true), start_of(false));
    let (d, xi): (Vec<f64>, Vec<f64>) = surface
        .iter()
        .map(|p| ((p.x - xc).abs(), p.xi, p.x >= xc))
        .filter(|&(d, _, right)| in_window(d) && d >= if right { right_start } else { left_start })
        .map(|(d, x, _)| (d, x))
        .unzip();
    let start = d.iter().cloned().fold(f64::INFINITY, f64::min);
    fit_exponential(&d, &xi).map(|f| (f, [start, d_max]))
}

/// (d, xi) of one side of the profile, sorted by d.
fn sorted_side(surface: &[SurfacePoint], xc: f64, right: bool) -> Vec<(f64, f64)> {
    let mut side: Vec<(f64, f64)> =
        surface.iter().filter(|p| (p.x >= xc) == right).map(|p| ((p.x - xc).abs(), p.xi)).collect();
    side.sort_by(|a, b| a.0.total_cmp(&b.0));
    side
}

/// -xi at x by linear interpolation between the two nearest top-row beads.
pub fn settling_depth(surface: &[SurfacePoint], x: f64) -> f64 {
    let right = surface.iter().filter(|p| p.x >= x).min_by(|a, b| a.x.total_cmp(&b.x));
    let left = surface.iter().filter(|p| p.x < x).max_by(|a, b| a.x.total_cmp(&b.x));
    match (left, right) {
        (Some(l), Some(r)) if r.x > l.x => -(l.xi + (r.xi - l.xi) * (x - l.x) / (r.x - l.x)),
        (_, Some(p)) | (Some(p), None) => -p.xi,
        (None, None) => f64::NAN,
    }
}
