//! Rolling resistance: a torque -c omega opposing the cylinder's spin, added on top of any
//! other model (`friction.rolling > 0`). Explicit like the drags, stable for c dt / I < 2.

use rapier2d_f64::math::Vector;

use super::{FrictionInput, FrictionMemory, FrictionModel, FrictionOutput};
use crate::geometry::SpaceVector;

/// Rolling resistance on top of another model: its output, with the torque -coefficient omega
/// added (in 3D, against the whole angular velocity).
pub struct Rolling<V: SpaceVector = Vector> {
    /// The model it wraps.
    pub inner: Box<dyn FrictionModel<V>>,
    /// c of the torque -c omega (`friction.rolling`).
    pub coefficient: f64,
}

impl<V: SpaceVector> FrictionModel<V> for Rolling<V> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn apply(
        &self,
        input: &FrictionInput<V>,
        memory: &mut FrictionMemory,
        bead_reactions: &mut Vec<(u32, V)>,
    ) -> FrictionOutput<V> {
        let mut out = self.inner.apply(input, memory, bead_reactions);
        out.torque -= input.omega * self.coefficient;
        out
    }

    /// A cylinder drifting at a steady speed need not turn, so rolling resistance leaves the
    /// drift law of the model it wraps.
    fn drift_speed(&self, force: f64, load: f64) -> Option<f64> {
        self.inner.drift_speed(force, load)
    }
}
