//! Physical sanity of a running simulation: states that integrate without a non-finite
//! number but mean the model has stopped describing a gel, so that a run ends with an error
//! (exit 1) naming the quantity instead of finishing with numbers that mean nothing.
//!
//! Checked at every output time (a pass over the beads' y, cheap beside a step):
//! - a mobile bead below the pinned bottom row (y < 0; `gel::lattice::build` puts that row at
//!   y = 0): gravity or a load pushed the gel through its own base (`gel.gravity = 1e6`);
//! - a cylinder whose lowest point is below the bottom row: its weight is more than the gel
//!   can hold, and it rests on the pinned beads, not on an elastic gel (`cylinders.weight`).

use crate::dynamics::{Cylinder, CylinderState};
use crate::error::RunError;
use crate::gel::Gel;

/// y of the pinned bottom row.
const BOTTOM_Y: f64 = 0.0;

/// `Err(RunError::Unphysical)` for the first state above that is not physical.
pub fn check(
    gel: &Gel,
    cylinders: &[Cylinder],
    states: &[CylinderState],
    step: u64,
    time: f64,
) -> Result<(), RunError> {
    check_beads(gel, step, time)?;
    let bodies =
        cylinders.iter().zip(states).map(|(c, s)| Sinking { radius: c.radius, weight: c.weight, y: s.pos.y });
    check_bodies(bodies, ("cylinder", "cylinders.weight"), step, time)
}

/// `check` of a 3D slab: its beads, then each body's lowest point (a rod lies flat: its
/// centre's height less its radius) against the pinned bottom layer, named by `bodies.weight`.
pub fn check_slab(
    gel: &Gel,
    bodies: impl Iterator<Item = Sinking>,
    step: u64,
    time: f64,
) -> Result<(), RunError> {
    check_beads(gel, step, time)?;
    check_bodies(bodies, ("body", "bodies.weight"), step, time)
}

/// What the bottom check needs of a body: its radius, its weight and its centre's height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinking {
    /// Radius.
    pub radius: f64,
    /// Weight (for the message).
    pub weight: f64,
    /// Height of the centre.
    pub y: f64,
}

fn check_beads(gel: &Gel, step: u64, time: f64) -> Result<(), RunError> {
    let through = gel
        .positions()
        .zip(gel.mobilities())
        .enumerate()
        .find(|(_, (p, m))| p.y < BOTTOM_Y && (m.x != 0.0 || m.y != 0.0));
    if let Some((i, (p, _))) = through {
        return Err(RunError::Unphysical {
            step,
            time,
            quantity: "gel.gravity".into(),
            detail: format!(
                "bead {i} at ({:.4}, {:.4}) was pushed through the pinned bottom row (y = {BOTTOM_Y}): the \
                 load on the gel (its gravity, bead mass {}, or the cylinders' weight) crushes it; lower \
                 gel.gravity or the weight, or make the gel stiffer",
                p.x,
                p.y,
                gel.bead_mass(),
            ),
        });
    }
    Ok(())
}

/// The first body (named `noun`, its weight the field `quantity`) whose lowest point is below
/// the bottom row.
fn check_bodies(
    bodies: impl Iterator<Item = Sinking>,
    (noun, quantity): (&str, &str),
    step: u64,
    time: f64,
) -> Result<(), RunError> {
    for (i, b) in bodies.enumerate() {
        if b.y - b.radius < BOTTOM_Y {
            return Err(RunError::Unphysical {
                step,
                time,
                quantity: quantity.into(),
                detail: format!(
                    "{noun} {i} (weight {:e}, radius {}) sank to the pinned bottom row (centre at y = {:.4}): \
                     the gel cannot hold that weight; lower {quantity} (or density) or make the gel deeper or \
                     stiffer",
                    b.weight, b.radius, b.y
                ),
            });
        }
    }
    Ok(())
}
