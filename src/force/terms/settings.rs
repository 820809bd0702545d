//! What a gel term's file implements (`GelTermSettings`) and what it is given to check and
//! build itself (`TermContext`, `TermBuild`).

use rapier2d_f64::math::Vector;

use crate::force::GelForce;
use crate::gel::lattice::Lattice;
use crate::plugin::{KeyProblem, PluginParams};

/// What a term's checks and memory estimate may need.
#[derive(Debug, Clone, Copy)]
pub struct TermContext {
    /// L of the bond energy.
    pub bond_length: f64,
    /// Area per bead of the lattice (its spacing squared times the lattice's factor).
    pub area_per_bead: f64,
}

/// What a term is built on.
pub struct TermBuild<'a> {
    /// The lattice as built (its bonds: a non-bonded term skips them).
    pub lattice: &'a Lattice,
    /// L of the bond energy.
    pub bond_length: f64,
    /// Mass of a bead.
    pub bead_mass: f64,
}

/// A gel term's settings, defined in the term's own file.
pub trait GelTermSettings: PluginParams + 'static {
    /// Range checks of its keys, each problem named by key.
    fn check(&self, ctx: &TermContext, out: &mut Vec<KeyProblem>);
    /// Heap bytes per bead it needs at its peak (0 when it is off), and the key that sets it.
    fn memory_per_bead(&self, _ctx: &TermContext) -> (f64, &'static str) {
        (0.0, "")
    }
    /// Whether it is on and a force among the beads (what `build` builds).
    fn among_beads(&self) -> bool {
        false
    }
    /// Its force among the beads, if it is on and is one.
    fn build(&self, _at: &TermBuild) -> Option<Box<dyn GelForce>> {
        None
    }
    /// A uniform force on every bead, if it is on and is one: its energy's name and the force
    /// on one bead (the kernel adds it in its sweep; its energy is -F . x).
    fn uniform_force(&self, _bead_mass: f64) -> Option<(&'static str, Vector)> {
        None
    }
}
