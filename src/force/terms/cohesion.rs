//! Cohesion between non-bonded beads (the surface-tension term T of eq. 1, an option of
//! docs/model.md, off by default): U(r) = -(L/r)^6 + (L/rc)^6 for r < rc, found through a
//! Verlet list with a skin. Its `[gel]` keys are `cohesion` and `cohesion_cutoff`.

use rapier2d_f64::math::Vector;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

use super::settings::{GelTermSettings, TermBuild, TermContext};
use crate::force::GelForce;
use crate::gel::Gel;
use crate::geometry::{separation, CellGrid};
use crate::plugin::{KeyProblem, PluginParams};
use crate::util::number;

/// Largest `gel.cohesion_cutoff`, in bond lengths L: the -(L/r)^6 cohesion at 10 L is 1e-6
/// of its value at L, and each bead's neighbour list grows as the cutoff squared.
pub const MAX_COHESION_CUTOFF: f64 = 10.0;

/// Heap bytes per cohesion pair (its bead pair and the neighbour list's bookkeeping); a bead
/// has about pi (cutoff / spacing)^2 / 2 pairs (`tests/fuzz_input.rs` measures it).
pub const BYTES_PER_COHESION_PAIR: f64 = 16.0;

/// The `[gel]` keys of the cohesion term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cohesion {
    /// Non-bonded cohesion -(L/r)^6 (the surface-tension term T of eq. 1).
    pub cohesion: bool,
    /// Cohesion cutoff, in units of L.
    pub cohesion_cutoff: f64,
}

impl Default for Cohesion {
    fn default() -> Self {
        Self { cohesion: false, cohesion_cutoff: 2.5 }
    }
}

impl PluginParams for Cohesion {}

impl GelTermSettings for Cohesion {
    fn check(&self, _ctx: &TermContext, out: &mut Vec<KeyProblem>) {
        let rc = self.cohesion_cutoff;
        let bad = |message: String| KeyProblem { key: "cohesion_cutoff".into(), message };
        if !rc.is_finite() {
            out.push(bad(format!("must be a finite number, got {}", number(rc))));
        } else if rc < 1.0 {
            out.push(bad(format!("must be >= 1 (in units of L, beyond the bond), got {}", number(rc))));
        } else if rc > MAX_COHESION_CUTOFF {
            out.push(bad(format!("must be at most {MAX_COHESION_CUTOFF} (bond lengths), got {}", number(rc))));
        }
    }

    fn memory_per_bead(&self, ctx: &TermContext) -> (f64, &'static str) {
        if !self.cohesion {
            return (0.0, "cohesion_cutoff");
        }
        let cutoff = self.cohesion_cutoff * ctx.bond_length;
        let pairs = 0.5 * std::f64::consts::PI * cutoff * cutoff / ctx.area_per_bead;
        (pairs * BYTES_PER_COHESION_PAIR, "cohesion_cutoff")
    }

    fn among_beads(&self) -> bool {
        self.cohesion
    }

    fn build(&self, at: &TermBuild) -> Option<Box<dyn GelForce>> {
        let l = at.bond_length;
        self.cohesion.then(|| {
            Box::new(CohesionTerm::new(l, self.cohesion_cutoff * l, &at.lattice.bonds, at.lattice.info.period))
                as Box<dyn GelForce>
        })
    }
}

/// The non-bonded -(L/r)^6 cohesion, shifted to 0 at its cutoff (a `GelForce`).
pub struct CohesionTerm {
    lj_length: f64,
    cutoff: f64,
    skin: f64,
    period: Option<f64>,
    bonded: HashSet<(u32, u32)>,
    pairs: Vec<[u32; 2]>,
    /// Positions when `pairs` was built; rebuilt once any bead has moved half the skin.
    built_at: Vec<Vector>,
    grid: CellGrid,
}

impl CohesionTerm {
    /// Cohesion with length L = `lj_length` cut at `cutoff` (length units) between every two beads
    /// not bonded in `bonds`.
    pub fn new(lj_length: f64, cutoff: f64, bonds: &[[u32; 2]], period: Option<f64>) -> Self {
        Self {
            lj_length,
            cutoff,
            skin: 0.3 * lj_length,
            period,
            bonded: bonds.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect(),
            pairs: Vec::new(),
            built_at: Vec::new(),
            grid: CellGrid::default(),
        }
    }

    fn needs_rebuild(&self, pos: &[Vector]) -> bool {
        if self.built_at.len() != pos.len() {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        pos.iter().zip(&self.built_at).any(|(p, q)| (*p - *q).length_squared() > limit)
    }

    fn rebuild(&mut self, pos: &[Vector]) {
        let reach = self.cutoff + self.skin;
        self.grid.build(pos, reach, self.period);
        self.pairs.clear();
        for (i, &p) in pos.iter().enumerate() {
            let i = i as u32;
            self.grid.for_each_near(p, reach, |j| {
                let j = j as u32;
                if j > i
                    && !self.bonded.contains(&(i, j))
                    && separation(p, pos[j as usize], self.period).length() < reach
                {
                    self.pairs.push([i, j]);
                }
            });
        }
        self.pairs.sort_unstable();
        self.pairs.dedup();
        self.built_at = pos.to_vec();
    }
}

impl GelForce for CohesionTerm {
    fn name(&self) -> &'static str {
        "cohesion"
    }

    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        if self.needs_rebuild(pos) {
            self.rebuild(pos);
        }
        let l6 = self.lj_length.powi(6);
        let rc2 = self.cutoff * self.cutoff;
        let shift = l6 / rc2.powi(3);
        let mut energy = 0.0;
        for &[a, b] in &self.pairs {
            let (a, b) = (a as usize, b as usize);
            let d = separation(pos[a], pos[b], self.period);
            let r2 = d.length_squared();
            if r2 >= rc2 {
                continue;
            }
            let s6 = l6 / (r2 * r2 * r2);
            energy += shift - s6;
            // dU/dr = 6 s6 / r; the force on a is dU/dr * d / r.
            let f = d * (6.0 * s6 / r2);
            force[a] += f;
            force[b] -= f;
        }
        energy
    }

    /// Gershgorin's bound on the term's Hessian at the gel's positions: per bead, each pair
    /// within the cutoff adds at most |U''| + |U'/r| (42 and 6 L^6 / r^8) to its row twice.
    fn max_mode_rate(&self, gel: &Gel) -> f64 {
        let pos: Vec<Vector> = gel.positions().collect();
        let l6 = self.lj_length.powi(6);
        let mut grid = CellGrid::default();
        grid.build(&pos, self.cutoff, self.period);
        let mut worst: f64 = 0.0;
        for (i, &p) in pos.iter().enumerate() {
            let mut row = 0.0;
            grid.for_each_near(p, self.cutoff, |j| {
                let r = separation(p, pos[j], self.period).length();
                let pair = (i.min(j) as u32, i.max(j) as u32);
                if j != i && r < self.cutoff && r > 0.0 && !self.bonded.contains(&pair) {
                    row += 2.0 * 48.0 * l6 / r.powi(8);
                }
            });
            worst = worst.max(row);
        }
        worst / gel.mass
    }
}
