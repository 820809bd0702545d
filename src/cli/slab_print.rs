//! The lines `cheerios analyze` prints for a 3D run folder: a few per part of the
//! `SlabAnalysis` (the lone sphere's laws, two spheres' depths and law, two rods, clusters).

use std::path::Path;

use cheerios::analysis::radial::RadialProfile;
use cheerios::analysis::slab::SlabAnalysis;
use cheerios::analysis::slab_pair::SpherePair;
use cheerios::analysis::slab_rods::RodPair;
use cheerios::compute::Outcome;

/// Prints every part present, then the notes.
pub fn print_slab(dir: &Path, a: &SlabAnalysis) {
    let count = |shape: &str| a.shapes.iter().filter(|s| *s == shape).count();
    let (spheres, rods) = (count("sphere"), count("rod"));
    // The words `cheerios run` printed (not_applicable says why).
    let outcome = match a.outcome.as_deref() {
        Some(o) => serde_json::from_value::<Outcome>(o.into()).map_or(o.to_string(), |o| o.describe()),
        None => "?".into(),
    };
    println!(
        "analysis of {} ({spheres} sphere(s), {rods} rod(s), t = {:.2}, outcome {outcome})",
        dir.display(),
        a.final_time,
    );
    if let Some(p) = &a.radial {
        print_radial(p);
    }
    if let Some(p) = &a.pair {
        print_pair(p);
    }
    if let Some(r) = &a.rods {
        print_rods(r);
    }
    if let Some(c) = &a.clusters {
        for e in &c.events {
            println!("  t = {:9.2}  cluster of {} forms: {:?}", e.t, e.size, e.members);
        }
        let last = c.count.last().map_or(0, |q| q.1);
        println!("  clusters     {last} at the end, sizes {:?}", c.final_sizes);
    }
    for n in &a.notes {
        println!("  note         {n}");
    }
}

/// The lone sphere: both laws, the verdict and the contact zone.
fn print_radial(p: &RadialProfile) {
    for f in [&p.exponential, &p.bessel_k0] {
        println!(
            "  {:<12} length {:.4} ± {:.4}, A = {:.5} ± {:.5}, R^2 = {:.5}, residual sum {:.3e} ({} rings)",
            f.law, f.length, f.length_se, f.amplitude, f.amplitude_se, f.r_squared, f.residual_sum, f.points
        );
    }
    let agree = p.window_sensitivity.iter().filter(|w| w.better == p.better).count();
    println!(
        "  better       {} over r in [{:.2}, {:.2}] (and in {agree} of {} shifted windows)",
        p.better,
        p.window[0],
        p.window[1],
        p.window_sensitivity.len()
    );
    println!("  contact      r <= {:.2}; settling depth {:.5}", p.contact_radius, p.settling_depth);
}

/// Two spheres: the depths at the first and last output times, and the law.
fn print_pair(p: &SpherePair) {
    if let (Some(a), Some(b)) = (p.depth.first(), p.depth.last()) {
        println!(
            "  depths       {:.5}, {:.5} at gap {:.3} (t = {:.1}); {:.5}, {:.5} at gap {:.3} (t = {:.1})",
            a.depths[0], a.depths[1], a.gap, a.t, b.depths[0], b.depths[1], b.gap, b.t
        );
    }
    if let Some(c) = &p.coalescence {
        let f = &c.free;
        println!(
            "  law          Lc = {:.4} ± {:.4}, dY/dt = {:.4e}, R^2 = {:.5}, rms residual {:.2e} over t in [{:.1}, {:.1}]",
            f.decay_length, f.decay_length_se, f.y_slope, f.r_squared, f.rms_residual, c.window[0], c.window[1]
        );
        if let (Some(lc), Some(q)) = (c.lone_decay_length, c.decay_length_ratio) {
            println!("  law          lone sphere's Lc = {lc:.4}: ratio {q:.4}");
        }
        println!("  law holds    {}", if c.holds { "yes" } else { "no" });
    }
}

/// Two rods: the angle's range and rate, torques at the end, closest gap, tilt.
fn print_rods(r: &RodPair) {
    println!(
        "  rods         angle {:.3} -> {:.3} degrees (mean rate {:.4e} per time unit)",
        r.angle_range[0], r.angle_range[1], r.mean_rate
    );
    if let Some(p) = r.series.last() {
        println!(
            "  torque (y)   field {:.4e}, {:.4e}; friction {:.4e}, {:.4e} at t = {:.1}",
            p.field_torque[0], p.field_torque[1], p.friction_torque[0], p.friction_torque[1], p.t
        );
    }
    println!(
        "  rods         closest gap {:.4} at t = {:.1}; largest tilt {:.3} degrees at t = {:.1}",
        r.closest_gap[0], r.closest_gap[1], r.max_tilt[0], r.max_tilt[1]
    );
    if let Some(a) = &r.alone {
        println!(
            "  alone        rod {} alone ({}): heading {:.3} to {:.3}, mean {:.3} alone and {:.3} in the pair \
             (shift {:.3} degrees); torque {:.4e} per degree about {:.3} (R^2 {:.3})",
            a.id,
            a.run,
            a.heading_range[0],
            a.heading_range[1],
            a.mean_heading[0],
            a.mean_heading[1],
            a.measured_shift,
            a.stiffness[0],
            a.stiffness[1],
            a.stiffness[2]
        );
        println!(
            "  predicted    the neighbour's dent, superposed: mean torque {:.4e}, shift {:.3} degrees",
            a.predicted_mean_torque, a.predicted_shift
        );
    }
}
