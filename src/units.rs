//! The lattices' elastic constants (Cauchy-Born: second derivatives of the bond energy summed
//! over a bead's neighbours, the r^-6 term included) and the map between a physical gel with
//! heavy rods on it and the model's dimensionless units (docs/model.md, "Elastic constants
//! and physical units").

use serde::Serialize;

use crate::force::bond::rest_length;
use crate::force::{bond_curvature, bond_energy};
use crate::gel::LatticeKind;

/// Elastic constants of an infinite lattice of `kind` at a spacing, per unit area (in 2D a
/// modulus is a force per length). `A` below is the tensor of the nominal stress's change,
/// `A_iJkL = d2W / dF_iJ dF_kL` with W the energy per reference area: what a strain test
/// whose boundary moves by a given displacement measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ElasticConstants {
    /// The lattice spacing a.
    pub spacing: f64,
    /// Pre-stress sigma_xx = sigma_yy (positive in tension): zero for a triangular lattice at
    /// r0; the square lattice's diagonals carry some at every spacing.
    pub prestress: f64,
    /// Shear modulus A_xyxy: the x traction on a face of normal y per unit shear strain
    /// du_x/dy (rows parallel to x, the simple shear of a layer).
    pub shear: f64,
    /// The same with the axes turned by 45 degrees (the square lattice is not isotropic).
    pub shear_diagonal: f64,
    /// Uniaxial-strain (confined compression) modulus A_yyyy: the y traction per unit du_y/dy
    /// with u_x = 0 (a layer squeezed between its dish and a plate).
    pub uniaxial: f64,
    /// Bulk (area) modulus: d2W/dtheta2 under an isotropic strain F = (1 + theta/2) I.
    pub bulk: f64,
}

impl ElasticConstants {
    /// The 2D Poisson ratio (B - mu) / (B + mu) of an isotropic lattice (1/3 for the
    /// stress-free triangular one; an incompressible gel has 1).
    pub fn poisson_ratio(&self) -> f64 {
        (self.bulk - self.shear) / (self.bulk + self.shear)
    }
}

/// Each neighbour of a bead at unit spacing, and its spring's rest length in units of L.
fn neighbours(kind: LatticeKind) -> Vec<([f64; 2], f64)> {
    match kind {
        LatticeKind::Triangular => (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::FRAC_PI_3;
                ([t.cos(), t.sin()], 1.0)
            })
            .collect(),
        LatticeKind::Square => {
            let straight = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]].map(|v| (v, 1.0));
            let diagonal = [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]].map(|v| (v, 2f64.sqrt()));
            straight.into_iter().chain(diagonal).collect()
        }
    }
}

/// Area per bead at unit spacing.
fn cell_area(kind: LatticeKind) -> f64 {
    match kind {
        LatticeKind::Triangular => 3f64.sqrt() / 2.0,
        LatticeKind::Square => 1.0,
    }
}

/// The constants of a lattice with bond law U(r) = K/2 (r - l)^2 - (L/r)^6 (l = L, or sqrt 2 L
/// for the square's diagonals) at spacing `spacing`. With phi' and phi'' the bond's derivatives
/// at its length r and R its vector,
/// `A_iJkL = 1/(2 A0) sum [ (phi'' - phi'/r) R_i R_J R_k R_L / r^2 + (phi'/r) delta_ik R_J R_L ]`,
/// the second term the pre-stress's share; `B = 1/(8 A0) sum phi'' r^2`.
pub fn elastic_constants(
    kind: LatticeKind,
    stiffness: f64,
    bond_length: f64,
    spacing: f64,
) -> ElasticConstants {
    let l6 = bond_length.powi(6);
    let area2 = 2.0 * cell_area(kind) * spacing * spacing;
    // (A_xyxy, A_yyyy, sigma_yy, B) with the lattice turned by `turn`.
    let sums = |turn: f64| {
        let (c, s) = (turn.cos(), turn.sin());
        let mut out = [0.0; 4];
        for ([vx, vy], scale) in neighbours(kind) {
            let (rx, ry) = (spacing * (c * vx - s * vy), spacing * (s * vx + c * vy));
            let r = rx.hypot(ry);
            let tension = bond_energy(stiffness, scale * bond_length, l6, r).1 / r;
            let curvature = bond_curvature(stiffness, l6, r);
            let bend = (curvature - tension) / (r * r);
            out[0] += bend * rx * rx * ry * ry + tension * ry * ry;
            out[1] += bend * ry.powi(4) + tension * ry * ry;
            out[2] += tension * ry * ry;
            out[3] += curvature * r * r / 4.0;
        }
        out.map(|v| v / area2)
    };
    let [shear, uniaxial, prestress, bulk] = sums(0.0);
    let shear_diagonal = sums(std::f64::consts::FRAC_PI_4)[0];
    ElasticConstants { spacing, prestress, shear, shear_diagonal, uniaxial, bulk }
}

/// The constants of the default, stress-free build: the lattice at the bond's zero-force
/// length r0 (`None` when K is too soft for the r^-6 term to have one).
pub fn stress_free_constants(
    kind: LatticeKind,
    stiffness: f64,
    bond_length: f64,
) -> Option<ElasticConstants> {
    let r0 = rest_length(stiffness, bond_length, bond_length)?;
    Some(elastic_constants(kind, stiffness, bond_length, r0))
}

/// A physical gel layer with rods lying on it, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Physical {
    /// The gel's shear modulus mu, Pa.
    pub shear_modulus: f64,
    /// The gel layer's thickness, m.
    pub thickness: f64,
    /// The rod's radius, m.
    pub radius: f64,
    /// The density whose weight loads the gel, kg/m^3: the rod's own for a rod resting on the
    /// surface, a density difference for an immersed one. The load per length of rod is
    /// `density g pi R^2`, and the rod's mass is taken from the same density.
    pub density: f64,
    /// The gel's density, kg/m^3: sets the time scale (the beads carry the gel's inertia) and
    /// the elastogravity length mu / (rho_gel g) the model lacks.
    pub gel_density: f64,
    /// Gravity, m/s^2.
    pub g: f64,
}

/// What the model keeps fixed: one of K and rho is chosen, the map gives the other.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Anchor {
    /// The bond stiffness K (the model's default 2000): the map gives rho.
    Stiffness(f64),
    /// The cylinders' rho (default 0.35): the map gives K.
    Rho(f64),
}

/// The model's side of the map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelChoice {
    /// The lattice (built stress-free, at r0).
    pub lattice: LatticeKind,
    /// The cylinder radius R in lattice units (default 3): with the rod's radius it sets the
    /// length scale.
    pub radius: f64,
    /// K or rho.
    pub anchor: Anchor,
    /// L (default 1).
    pub bond_length: f64,
    /// A bead's mass (default 1).
    pub bead_mass: f64,
    /// The model's g (default 9.81, the paper's).
    pub g: f64,
}

impl Default for ModelChoice {
    fn default() -> Self {
        Self {
            lattice: LatticeKind::Triangular,
            radius: 3.0,
            anchor: Anchor::Stiffness(2000.0),
            bond_length: 1.0,
            bead_mass: 1.0,
            g: 9.81,
        }
    }
}

/// A physical system in the model's units, and the scales that map the model's outputs back.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnitMap {
    /// K, lattice units.
    pub stiffness: f64,
    /// H (`gel.depth`), lattice units.
    pub depth: f64,
    /// Rows of beads the lattice builder puts in that depth.
    pub rows: usize,
    /// R (`cylinders.radius`), lattice units.
    pub radius: f64,
    /// rho of the weight rho g R^2 (paper eq. 6).
    pub rho: f64,
    /// The cylinder's mass (`mass`) from the same density, model units.
    pub cylinder_mass: f64,
    /// The lattice's elastic constants at r0, model units.
    pub moduli: ElasticConstants,
    /// Metres per lattice unit.
    pub length_scale: f64,
    /// Seconds per model time unit (the beads carry the gel's inertia).
    pub time_scale: f64,
    /// Newtons per metre of rod per model force unit (the 2D model is a slice of unit depth).
    pub force_scale: f64,
    /// Pascals per model stress unit (force per lattice length).
    pub stress_scale: f64,
    /// Kilograms per metre of rod per model mass unit.
    pub mass_scale: f64,
    /// The load number: weight per length over mu R, the same on both sides by construction
    /// (the model is linear, so the strains it simulates are of this order).
    pub load_number: f64,
    /// mu / (rho_gel g), metres: the length the gel's own weight brings, absent from the model.
    pub elastogravity_length: f64,
    /// What the map cannot fix for this system, in words.
    pub warnings: Vec<String>,
}

impl UnitMap {
    /// A length in lattice units, in metres.
    pub fn length_to_si(&self, lattice_units: f64) -> f64 {
        lattice_units * self.length_scale
    }
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} must be a positive finite number, got {v}"))
    }
}

/// The model's K and rho, its H and R, and the scales, for a physical system. Errors name the
/// input at fault (a non-positive value, or a K too soft for the r^-6 term).
pub fn map(p: &Physical, m: &ModelChoice) -> Result<UnitMap, String> {
    for (name, v) in [
        ("shear_modulus", p.shear_modulus),
        ("thickness", p.thickness),
        ("radius", p.radius),
        ("density", p.density),
        ("gel_density", p.gel_density),
        ("g", p.g),
        ("model_radius", m.radius),
        ("bond_length", m.bond_length),
        ("bead_mass", m.bead_mass),
        ("model_g", m.g),
    ] {
        positive(name, v)?;
    }
    let length = p.radius / m.radius;
    let weight = p.density * p.g * std::f64::consts::PI * p.radius * p.radius;
    let load_number = weight / (p.shear_modulus * p.radius);
    let (stiffness, moduli) = match m.anchor {
        Anchor::Stiffness(k) => {
            positive("stiffness", k)?;
            let c = stress_free_constants(m.lattice, k, m.bond_length).ok_or_else(|| {
                format!("stiffness K = {k} is too soft: the r^-6 term leaves the bond no rest length")
            })?;
            (k, c)
        }
        Anchor::Rho(rho) => {
            positive("rho", rho)?;
            stiffness_for_shear(m, rho * m.g * m.radius / load_number)?
        }
    };
    let rho = load_number * moduli.shear / (m.g * m.radius);
    let stress = p.shear_modulus / moduli.shear;
    let force = stress * length;
    let mass = p.gel_density * length * length * cell_area(m.lattice) * moduli.spacing.powi(2) / m.bead_mass;
    let time = (mass * length / force).sqrt();
    let depth = p.thickness / length;
    let pitch = match m.lattice {
        LatticeKind::Triangular => moduli.spacing * 3f64.sqrt() / 2.0,
        LatticeKind::Square => moduli.spacing,
    };
    let elastogravity = p.shear_modulus / (p.gel_density * p.g);
    Ok(UnitMap {
        stiffness,
        depth,
        rows: ((depth + 1e-9 * pitch) / pitch).floor() as usize + 1,
        radius: m.radius,
        rho,
        cylinder_mass: p.density * std::f64::consts::PI * p.radius * p.radius / mass,
        moduli,
        length_scale: length,
        time_scale: time,
        force_scale: force,
        stress_scale: stress,
        mass_scale: mass,
        load_number,
        elastogravity_length: elastogravity,
        warnings: warnings(p, load_number, elastogravity),
    })
}

/// What the map cannot fix for this system: a load past the linear regime, the gel's weight.
fn warnings(p: &Physical, load_number: f64, elastogravity: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    if load_number > 0.1 {
        warnings.push(format!(
            "load number {load_number:.3e} (weight per length / mu R): strains of that order, far past the \
             few-percent strains the model is linear and validated in"
        ));
    }
    let self_weight = p.gel_density * p.g * p.thickness / p.shear_modulus;
    if self_weight > 0.1 {
        warnings.push(format!(
            "the gel's own weight matters (rho_gel g h / mu = {self_weight:.3e}; elastogravity length \
             {elastogravity:.3e} m) but the model has no gravity on its beads"
        ));
    }
    warnings
}

/// The K whose stress-free lattice has shear modulus `target` (the modulus grows with K), by
/// bisection between the softest K with a rest length and 1e12.
fn stiffness_for_shear(m: &ModelChoice, target: f64) -> Result<(f64, ElasticConstants), String> {
    let shear = |k: f64| stress_free_constants(m.lattice, k, m.bond_length).map(|c| c.shear);
    let (mut lo, mut hi) = (1e-6f64, 1e12f64);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if shear(mid).is_some() {
            hi = mid
        } else {
            lo = mid
        }
    }
    let softest = hi;
    let floor = shear(softest).unwrap_or(f64::INFINITY);
    if target < floor {
        return Err(format!(
            "rho: the load needs a lattice shear modulus of {target:.4e}, softer than the softest stable \
             lattice (K = {softest:.4e}, mu = {floor:.4e}): take a smaller rho or fix K instead"
        ));
    }
    let (mut lo, mut hi) = (softest, 1e12);
    if shear(hi).is_none_or(|s| s < target) {
        return Err(format!("rho: the load needs a shear modulus of {target:.4e}, beyond K = 1e12"));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shear(mid).is_some_and(|s| s < target) {
            lo = mid
        } else {
            hi = mid
        }
    }
    let c = stress_free_constants(m.lattice, hi, m.bond_length).expect("stable above the softest K");
    Ok((hi, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stress_free_triangular_lattice_has_the_spring_network_moduli() {
        // At r0 the bonds carry no tension, so the lattice is a spring network of stiffness
        // phi''(r0): mu = sqrt3 phi'' / 4, B = sqrt3 phi'' / 2 (the textbook triangular
        // network, e.g. Boal, Mechanics of the Cell, ch. 5), isotropic, Poisson ratio 1/3.
        // Only rounding separates them.
        for k in [200.0, 2000.0, 1e6] {
            let c = stress_free_constants(LatticeKind::Triangular, k, 1.0).unwrap();
            let d2 = bond_curvature(k, 1.0, c.spacing);
            assert!((c.shear / (3f64.sqrt() / 4.0 * d2) - 1.0).abs() < 1e-12, "{c:?}");
            assert!((c.bulk / (3f64.sqrt() / 2.0 * d2) - 1.0).abs() < 1e-12, "{c:?}");
            assert!((c.shear_diagonal / c.shear - 1.0).abs() < 1e-12, "isotropic: {c:?}");
            assert!((c.uniaxial / (c.bulk + c.shear) - 1.0).abs() < 1e-12, "{c:?}");
            assert!((c.poisson_ratio() - 1.0 / 3.0).abs() < 1e-12);
        }
        // Pre-stressed (a = L, tension phi'(L) = 6/L): the shear modulus gains the pre-stress.
        let p = elastic_constants(LatticeKind::Triangular, 2000.0, 1.0, 1.0);
        assert!((p.prestress - 3f64.sqrt() * 6.0).abs() < 1e-9, "{p:?}");
        let bare = 3f64.sqrt() / 4.0 * (bond_curvature(2000.0, 1.0, 1.0) - 6.0) + p.prestress;
        assert!((p.shear / bare - 1.0).abs() < 1e-12, "{p:?} vs {bare}");
    }

    #[test]
    fn stress_free_lattice_has_no_prestress_and_k2000_loses_two_percent() {
        let c = stress_free_constants(LatticeKind::Triangular, 2000.0, 1.0).unwrap();
        assert!(c.prestress.abs() < 1e-9, "{c:?}");
        // phi''(r0) = K - 42 / r0^8 ~ K - 43.1: the r^-6 term softens mu by about 2.2 %.
        let ratio = c.shear / (3f64.sqrt() / 4.0 * 2000.0);
        assert!((0.975..0.982).contains(&ratio), "{ratio}");
        // The square lattice at r0: its diagonals are squeezed (their spring rest length is
        // sqrt2 L, but the r^-6 term at sqrt2 r0 pulls 8 sqrt2 times less).
        let s = stress_free_constants(LatticeKind::Square, 2000.0, 1.0).unwrap();
        assert!(s.prestress < -1.0, "{s:?}");
        assert!(s.shear > 1.5 * s.shear_diagonal, "anisotropic: {s:?}");
    }

    #[test]
    fn the_map_round_trips_and_names_bad_inputs() {
        let p = Physical {
            shear_modulus: 18.0,
            thickness: 0.01,
            radius: 2.38125e-3,
            density: 2800.0,
            gel_density: 1000.0,
            g: 9.81,
        };
        let m = map(&p, &ModelChoice::default()).unwrap();
        // The load number is the same on both sides: rho g R^2 / (mu_model R).
        let model_load = m.rho * 9.81 * 9.0 / (m.moduli.shear * 3.0);
        assert!((model_load / m.load_number - 1.0).abs() < 1e-12);
        assert!((m.length_to_si(m.depth) - 0.01).abs() < 1e-15);
        // Fixing rho instead gives back the same K when rho is the one K gave.
        let again = map(&p, &ModelChoice { anchor: Anchor::Rho(m.rho), ..Default::default() }).unwrap();
        assert!((again.stiffness / 2000.0 - 1.0).abs() < 1e-9, "{}", again.stiffness);
        // The paper's rho = 0.35 under this load needs a far softer lattice (K ~ 122).
        let soft = map(&p, &ModelChoice { anchor: Anchor::Rho(0.35), ..Default::default() }).unwrap();
        assert!((100.0..150.0).contains(&soft.stiffness), "{}", soft.stiffness);
        assert!((soft.load_number / m.load_number - 1.0).abs() < 1e-12);
        let err = map(&Physical { thickness: -1.0, ..p }, &ModelChoice::default()).unwrap_err();
        assert!(err.starts_with("thickness"), "{err}");
    }
}
