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
    for (i, (c, s)) in cylinders.iter().zip(states).enumerate() {
        if s.pos.y - c.radius < BOTTOM_Y {
            return Err(RunError::Unphysical {
                step,
                time,
                quantity: "cylinders.weight".into(),
                detail: format!(
                    "cylinder {i} (weight {:e}, radius {}) sank to the pinned bottom row (centre at y = \
                     {:.4}): the gel cannot hold that weight; lower cylinders.weight (or density) or make \
                     the gel deeper or stiffer",
                    c.weight, c.radius, s.pos.y
                ),
            });
        }
    }
    Ok(())
}
