//! Static equilibria without dynamics: the loaded gel and its cylinders relaxed by FIRE energy
//! minimisation over every bead position and every cylinder position, with each cylinder's
//! weight as a dead load, far faster than waiting for damped dynamics to settle.
//!
//! - `fire`: the minimiser on flat degrees of freedom. Writing a relaxed state as a one-frame
//!   run folder is an operation (`ops::write_relaxed`).
//!
//! The energy minimised is U_gel + U_coupling + U_contact + sum_i W_i y_i; forces come from
//! the simulation's force field in its minimisation mode (`force::Mode`): the same terms as the
//! dynamics, with each weight as a dead load instead of Rapier's gravity.
//! Friction is left out of the cylinders' forces whatever the model: the result is an
//! equilibrium of the frictionless energy (viscous and velocity-dependent models only change
//! how it is reached; static friction could also hold states this does not find).
//! Holds (`release_time`) are ignored: every cylinder is free.
//! With Rapier contacts, cylinders that would overlap after a step are pushed apart along their
//! line of centres (the contact is a constraint, not an energy).

pub mod fire;

use rapier2d_f64::math::Vector;
use serde::Serialize;

use crate::error::RunError;
use crate::Simulation;
use fire::{Fire, FireParams};

/// When the minimisation stops.
#[derive(Debug, Clone, Copy)]
pub struct RelaxOptions {
    /// Converged when every free force component is below this.
    pub force_tolerance: f64,
    /// ...or after this many FIRE steps.
    pub max_steps: u64,
}

impl Default for RelaxOptions {
    /// The one place these defaults live: the command line and Python pass `None` for them.
    fn default() -> Self {
        Self { force_tolerance: 1e-7, max_steps: 500_000 }
    }
}

impl RelaxOptions {
    /// The options a front was given, each `None` at its default; `Err` says why a value is
    /// refused.
    pub fn given(force_tolerance: Option<f64>, max_steps: Option<u64>) -> Result<Self, String> {
        let d = Self::default();
        let force_tolerance = force_tolerance.unwrap_or(d.force_tolerance);
        if !(force_tolerance.is_finite() && force_tolerance > 0.0) {
            return Err(format!("the tolerance must be a positive number, got {force_tolerance}"));
        }
        Ok(Self { force_tolerance, max_steps: max_steps.unwrap_or(d.max_steps) })
    }
}

/// What a minimisation did (written under `relax` in summary.json).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RelaxReport {
    /// Whether the residual fell below `force_tolerance`.
    pub converged: bool,
    /// FIRE steps taken.
    pub steps: u64,
    /// Largest free force component at the end.
    pub residual_force: f64,
    /// The tolerance it ran to.
    pub force_tolerance: f64,
    /// Total energy of the minimum (gel + coupling + contact + weights' potential).
    pub energy: f64,
    /// Wall-clock time, in seconds.
    pub wall_seconds: f64,
    /// The signal that stopped the minimisation before it converged or ran out of steps
    /// (2 SIGINT, 15 SIGTERM), if one did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interrupted_by: Option<i32>,
}

/// Where a minimisation stands between two FIRE steps: with the simulation's positions, all
/// it needs to go on bit for bit (an interrupted `relax` writes it into `checkpoint.bin`;
/// `cheerios resume` continues from it).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct RelaxProgress {
    /// The force tolerance it runs to (`RelaxOptions`).
    pub force_tolerance: f64,
    /// The most FIRE steps it takes (`RelaxOptions`).
    pub max_steps: u64,
    /// FIRE steps taken.
    pub steps: u64,
    /// The minimiser's own state (time step, mixing, velocities).
    pub fire: Fire,
}

/// Minimises the simulation's energy in place; the state it leaves has zero velocities and
/// forces evaluated at the final positions.
pub fn relax(sim: &mut Simulation, opts: RelaxOptions) -> Result<RelaxReport, RunError> {
    relax_until(sim, opts, &|| None)
}

/// `relax`, stopped between two FIRE steps when `stop` returns a signal (a front's Ctrl-C):
/// the report then says so (`interrupted_by`) and the state is the last step's, whole.
pub fn relax_until(
    sim: &mut Simulation,
    opts: RelaxOptions,
    stop: &dyn Fn() -> Option<i32>,
) -> Result<RelaxReport, RunError> {
    relax_from(sim, opts, stop, None).map(|(report, _)| report)
}

/// `relax_until` from `from` (the progress of an interrupted minimisation of this simulation,
/// whose positions are those it stopped at; `None`: from the start); also returns where it
/// ended, to go on from there.
pub fn relax_from(
    sim: &mut Simulation,
    opts: RelaxOptions,
    stop: &dyn Fn() -> Option<i32>,
    from: Option<RelaxProgress>,
) -> Result<(RelaxReport, RelaxProgress), RunError> {
    let rapier_contacts = sim.rapier_contacts();
    let started = std::time::Instant::now();
    let nb = sim.gel().len();
    let (mut x, mass) = flat_positions(sim);
    // The MD step of FIRE obeys the same bound as the leap-frog (the gel's stiffest mode). Near
    // the bound the stiffest modes ring and keep turning the power negative: on the default gel
    // dt_max = 0.9 bound took 7,500 steps to 1e-7, 0.5-0.8 bound took 490-610; 0.7 is the middle.
    let (mut fire, mut steps) = match from {
        Some(p) if p.fire.vel.len() == x.len() => (p.fire, p.steps),
        _ => (Fire::new(FireParams::new(sim.dt(), 0.7 * sim.dt_bound()), x.len()), 0),
    };
    let mut f = vec![0.0; x.len()];
    let mut interrupted_by = None;
    let (residual, energy) = loop {
        load(sim, &x);
        let energy = forces(sim, &mut f)?;
        let residual = f.iter().map(|v| v.abs()).fold(0.0, f64::max);
        if !residual.is_finite() {
            return Err(RunError::Unstable {
                step: steps,
                time: 0.0,
                particle: "a bead or cylinder".into(),
                term: "FIRE relaxation".into(),
                detail: "; the minimisation diverged".into(),
            });
        }
        if residual < opts.force_tolerance || steps >= opts.max_steps {
            break (residual, energy);
        }
        interrupted_by = stop();
        if interrupted_by.is_some() {
            break (residual, energy);
        }
        fire.step(&mut x, &f, &mass);
        if rapier_contacts {
            separate_overlaps(sim, nb, &mut x, &mut fire.vel);
        }
        steps += 1;
    };
    let report = RelaxReport {
        converged: residual < opts.force_tolerance,
        steps,
        residual_force: residual,
        force_tolerance: opts.force_tolerance,
        energy,
        wall_seconds: started.elapsed().as_secs_f64(),
        interrupted_by,
    };
    Ok((
        report,
        RelaxProgress { force_tolerance: opts.force_tolerance, max_steps: opts.max_steps, steps, fire },
    ))
}

/// The flat degrees of freedom (every bead's x and y, then every cylinder's) and their masses.
fn flat_positions(sim: &Simulation) -> (Vec<f64>, Vec<f64>) {
    let nb = sim.gel().len();
    let nc = sim.cylinder_count();
    let mut x = vec![0.0; 2 * (nb + nc)];
    let mut mass = vec![sim.gel().bead_mass(); 2 * (nb + nc)];
    for (i, p) in sim.gel().positions().enumerate() {
        x[2 * i] = p.x;
        x[2 * i + 1] = p.y;
    }
    for i in 0..nc {
        let s = sim.state().bodies().state(i);
        x[2 * (nb + i)] = s.pos.x;
        x[2 * (nb + i) + 1] = s.pos.y;
        mass[2 * (nb + i)] = sim.cylinders()[i].mass;
        mass[2 * (nb + i) + 1] = sim.cylinders()[i].mass;
    }
    (x, mass)
}

/// Puts the flat positions into the gel and the Rapier bodies, all at rest.
fn load(sim: &mut Simulation, x: &[f64]) {
    let nb = sim.gel().len();
    let centres: Vec<Vector> = x[2 * nb..].chunks_exact(2).map(|c| Vector::new(c[0], c[1])).collect();
    sim.place(&x[..2 * nb], &centres);
}

/// Free forces (masked by mobility) into `f`, from the force field in its minimisation mode
/// (the dynamics' own terms, each cylinder's weight as a dead load); returns the total energy.
fn forces(sim: &mut Simulation, f: &mut [f64]) -> Result<f64, RunError> {
    sim.minimisation_forces()?;
    let nb = sim.gel().len();
    for (i, (force, m)) in sim.bead_forces().iter().zip(sim.gel().mobilities()).enumerate() {
        f[2 * i] = force.x * m.x;
        f[2 * i + 1] = force.y * m.y;
    }
    for (i, record) in sim.records().iter().enumerate() {
        f[2 * (nb + i)] = record.field_force.x;
        f[2 * (nb + i) + 1] = record.field_force.y;
    }
    Ok(sim.energies().total())
}

/// Rapier contacts as a constraint: overlapping pairs are moved apart symmetrically along the
/// line of centres and lose their approaching velocity.
fn separate_overlaps(sim: &Simulation, nb: usize, x: &mut [f64], v: &mut [f64]) {
    let n = sim.cylinder_count();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (2 * (nb + i), 2 * (nb + j));
            let d = Vector::new(x[b] - x[a], x[b + 1] - x[a + 1]);
            let r = d.length();
            let overlap = sim.cylinders()[i].radius + sim.cylinders()[j].radius - r;
            if overlap > 0.0 && r > 0.0 {
                let nrm = d / r;
                for (k, sign) in [(a, -0.5), (b, 0.5)] {
                    x[k] += sign * overlap * nrm.x;
                    x[k + 1] += sign * overlap * nrm.y;
                }
                let closing = (Vector::new(v[b], v[b + 1]) - Vector::new(v[a], v[a + 1])).dot(nrm);
                if closing < 0.0 {
                    for (k, sign) in [(a, 0.5), (b, -0.5)] {
                        v[k] += sign * closing * nrm.x;
                        v[k + 1] += sign * closing * nrm.y;
                    }
                }
            }
        }
    }
}
