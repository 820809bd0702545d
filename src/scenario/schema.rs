//! The schema: every table of a scenario file as a typed struct, with every default in its
//! `Default` impl, and what follows from a scenario alone (each cylinder resolved, the
//! resolved scenario a run folder echoes).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use crate::dynamics::friction::{FrictionPatch, FrictionTable};
use crate::dynamics::{BodyParams, ContactModel, Shape};
use crate::force::terms::GelTerms;
use crate::gel::{LatticeKind, Walls};
use crate::io::OutputTable;
use crate::pipeline::StopWhen;
use crate::plugin::deserialize_flat;

/// A whole scenario: the gel, the cylinders on it, friction, the run and its output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name of the run; the default output folder is `runs/<name>/`. Defaults to the file stem.
    pub name: String,
    /// Free text carried into the output folder.
    pub description: String,
    /// Program version that wrote a resolved scenario (informational; ignored on input).
    pub cheerios_version: String,
    /// The file the scenario came from (for messages; not part of the schema).
    #[serde(skip)]
    pub origin: PathBuf,
    /// 2: cylinders on a 2D gel (the paper's model); 3: spheres and rods on a slab
    /// (`scenario::slab`).
    #[serde(skip_serializing_if = "is_two")]
    pub dimensions: u8,
    /// `[gel]`: the bead network.
    pub gel: GelConfig,
    /// `[cylinders]`: the cylinders and where they are placed.
    pub cylinders: CylindersConfig,
    /// `[[bodies]]`: the spheres and rods of a 3D scenario.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodyEntry>,
    /// Friction between a cylinder and the gel (docs/friction.md): `model` and its keys.
    pub friction: FrictionTable,
    /// `[run]`: time step, duration, stop condition.
    pub run: RunConfig,
    /// The run folder's writers (`interval`, and each writer's keys: docs/architecture.md).
    pub output: OutputTable,
    /// `[units]`: the physical system this scenario stands for (SI), if given; its run also
    /// writes `summary_si.json`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<UnitsConfig>,
}

/// The `[units]` table (`scenario::physical` maps it): the same quantities `cheerios units` takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitsConfig {
    /// The gel's shear modulus mu, Pa.
    pub shear_modulus: f64,
    /// The gel layer's thickness, m.
    pub thickness: f64,
    /// The rods' radius, m.
    pub radius: f64,
    /// The density whose weight loads the gel (the rod's, or its excess over the liquid's), kg/m^3.
    pub density: f64,
    /// The gel's density, kg/m^3 (sets the time scale); default 1000.
    #[serde(default = "default_gel_density")]
    pub gel_density: f64,
    /// Gravity, m/s^2; default 9.81.
    #[serde(default = "default_g")]
    pub g: f64,
}

fn is_two(d: &u8) -> bool {
    *d == 2
}

fn default_gel_density() -> f64 {
    1000.0
}

fn default_g() -> f64 {
    9.81
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            description: String::new(),
            cheerios_version: String::new(),
            origin: PathBuf::new(),
            dimensions: 2,
            gel: GelConfig::default(),
            bodies: Vec::new(),
            cylinders: CylindersConfig::default(),
            friction: FrictionTable::default(),
            run: RunConfig::default(),
            output: OutputTable::default(),
            units: None,
        }
    }
}

/// The bead-network gel (docs/model.md, "The gel"). The optional gel terms' keys (cohesion,
/// gravity: `force::terms`) sit among its own, flat; a key that is neither is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GelConfig {
    /// Spring constant K of every bond.
    pub stiffness: f64,
    /// Bond length parameter L of eq. 5 (spring rest length and the r^-6 scale).
    pub bond_length: f64,
    /// Domain width W: beads fill 0 <= x <= W.
    pub width: f64,
    /// Domain depth H: beads fill 0 <= y <= H; the top row is the free surface.
    pub depth: f64,
    /// Lattice of the beads: triangular (6 neighbours) or square (4 and the diagonals).
    pub lattice: LatticeKind,
    /// Side walls: pinned | roller | free | periodic. The bottom row is always pinned. In 3D,
    /// the walls in x and z unless `walls_x` or `walls_z` says otherwise.
    pub walls: Walls,
    /// 3D: the slab's z extent (beads fill 0 <= z <= length).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// 3D: the walls in x (default `walls`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walls_x: Option<Walls>,
    /// 3D: the walls in z (default `walls`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walls_z: Option<Walls>,
    /// Build the lattice at spacing L (the paper read literally) instead of the stress-free r0.
    pub prestressed: bool,
    /// Viscous damping b of every bead (eq. 4).
    pub damping: f64,
    /// Mass of a bead.
    pub bead_mass: f64,
    /// The optional gel terms' settings (`force::terms`): `cohesion`, `cohesion_cutoff`,
    /// `gravity`.
    #[serde(flatten, deserialize_with = "gel_terms")]
    pub terms: GelTerms,
    /// Gel-only relaxation before loading stops when the largest bead force is below this.
    pub relax_tolerance: f64,
    /// ...or after this many steps, whichever comes first.
    pub relax_max_steps: u64,
}

impl Default for GelConfig {
    fn default() -> Self {
        Self {
            stiffness: 2000.0,
            bond_length: 1.0,
            width: 100.0,
            depth: 40.0,
            lattice: LatticeKind::Triangular,
            walls: Walls::Pinned,
            length: None,
            walls_x: None,
            walls_z: None,
            prestressed: false,
            damping: 10.0,
            bead_mass: 1.0,
            terms: GelTerms::default(),
            relax_tolerance: 1e-6,
            relax_max_steps: 200_000,
        }
    }
}

/// The gel terms' keys of a `[gel]` table: what its own fields leave (a flattened field sees
/// the rest), each value checked as it is read; any other key is refused, naming every key.
fn gel_terms<'de, D: serde::Deserializer<'de>>(d: D) -> Result<GelTerms, D::Error> {
    // Every key of [gel] (its fields and the terms' keys), for the message naming an unknown one.
    let table = toml::Table::try_from(GelConfig::default()).expect("[gel] serialises");
    let mut keys: Vec<&str> = table.keys().map(String::as_str).collect();
    keys.extend(["length", "walls_x", "walls_z"]); // 3D's, absent from the 2D defaults
    keys.sort_unstable();
    let values = deserialize_flat(d, &keys, GelTerms::check_value)?;
    GelTerms::from_values(&values).map_err(|(k, m)| serde::de::Error::custom(format!("`{k}`: {m}")))
}

/// Properties shared by all cylinders; each entry of `list` may override them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylindersConfig {
    /// Number of cylinders in a row centred on the gel (ignored when `list` is given).
    pub count: Option<usize>,
    /// Edge-to-edge gap between neighbours in that row.
    pub gap: f64,
    /// Radius R (the contact radius in Rapier; the weight scale of eq. 6).
    pub radius: f64,
    /// rho of eq. 6: the weight is rho g R^2 unless `weight` is set.
    pub density: f64,
    /// g of eq. 6.
    pub g: f64,
    /// Weight given directly (overrides density * g * radius^2).
    pub weight: Option<f64>,
    /// Inertial mass of a cylinder (docs/model.md: 1).
    pub mass: f64,
    /// Gel-cylinder length scale sigma, in units of the radius (paper: 2).
    pub sigma_factor: f64,
    /// Gel-cylinder cutoff, in units of sigma.
    pub cutoff_factor: f64,
    /// Cylinder-cylinder contact: Rapier's contacts or the paper's soft (2R/r)^12 pair.
    pub contact: ContactModel,
    /// Coulomb friction coefficient of cylinder-cylinder contacts (Rapier).
    pub contact_friction: f64,
    /// Initial height of a centre above the free surface; default 2R + 0.5.
    pub height: Option<f64>,
    /// Cylinders' x is held fixed (and rotation locked) until this time.
    pub release_time: f64,
    /// Uniform random offset in x, in [-jitter, jitter], drawn from `run.seed`.
    pub jitter: f64,
    /// Cylinders one by one; when present it replaces count/gap.
    pub list: Vec<CylinderEntry>,
}

impl Default for CylindersConfig {
    fn default() -> Self {
        Self {
            count: None,
            gap: 10.0,
            radius: 3.0,
            density: 0.35,
            g: 9.81,
            weight: None,
            mass: 1.0,
            sigma_factor: 2.0,
            cutoff_factor: 2.0,
            contact: ContactModel::Rapier,
            contact_friction: 0.0,
            height: None,
            release_time: 0.0,
            jitter: 0.0,
            list: Vec::new(),
        }
    }
}

/// One cylinder; unset properties come from `[cylinders]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CylinderEntry {
    /// Centre x.
    pub x: f64,
    /// Initial height of the centre above the relaxed surface.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Radius R.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// rho of eq. 6.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Weight, given directly (overrides rho g R^2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Inertial mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Friction of this cylinder, over the `[friction]` table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionPatch>,
}

/// `[run]`: time stepping, how long to run and when to stop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Time step of the gel and of Rapier alike.
    pub dt: f64,
    /// Simulated time to run (at most; see stop_when).
    pub duration: f64,
    /// When to stop before `duration`: never, once coalesced, or once the outcome is decided.
    pub stop_when: StopWhen,
    /// Two cylinders whose gap is below this are in one cluster; default 0.05 (rapier), 2.5 (soft).
    pub cluster_gap: Option<f64>,
    /// The gel and the cylinders are at rest (one clause of an arrest) when no bead and no
    /// cylinder moves faster than this.
    pub rest_speed: f64,
    /// Rapier substeps per step (IntegrationParameters::num_solver_iterations).
    pub solver_iterations: usize,
    /// Seed of the (only) random draw: the initial jitter.
    pub seed: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            dt: 0.01,
            duration: 1000.0,
            stop_when: StopWhen::Never,
            cluster_gap: None,
            rest_speed: 1e-9,
            solver_iterations: 4,
            seed: 0,
        }
    }
}

/// A cylinder with every property resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderSpec {
    /// Centre x at the start (jitter included).
    pub x: f64,
    /// Initial height of the centre above the relaxed surface.
    pub height: f64,
    /// Radius R.
    pub radius: f64,
    /// Weight: rho g R^2, or as given.
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
    /// The gel-cylinder length scale, `sigma_factor` R (this and `cutoff` are computed here
    /// only).
    pub sigma: f64,
    /// The gel-cylinder wall's cutoff, `cutoff_factor` sigma.
    pub cutoff: f64,
    /// Its whole friction table (`[friction]`, with its own table over it).
    pub friction: FrictionTable,
}

impl Scenario {
    /// The cylinder-cylinder gap below which two cylinders belong to one cluster.
    pub fn cluster_gap(&self) -> f64 {
        self.run.cluster_gap.unwrap_or(match self.cylinders.contact {
            ContactModel::Rapier => 0.05,
            ContactModel::Soft => 2.5,
        })
    }

    /// The frame interval of the writer that writes frames, if one is on.
    pub fn frame_interval(&self) -> Option<f64> {
        self.output.frame_interval()
    }

    /// Every cylinder with its own properties resolved, in order of x.
    pub fn cylinder_specs(&self) -> Vec<CylinderSpec> {
        let c = &self.cylinders;
        let weight_of = |radius: f64, density: f64, weight: Option<f64>| {
            weight.unwrap_or(density * c.g * radius * radius)
        };
        let mut specs: Vec<CylinderSpec> = if c.list.is_empty() {
            let n = c.count.unwrap_or(0);
            let pitch = 2.0 * c.radius + c.gap;
            let x0 = 0.5 * self.gel.width - 0.5 * pitch * (n as f64 - 1.0);
            (0..n)
                .map(|i| CylinderSpec {
                    x: x0 + pitch * i as f64,
                    height: c.height.unwrap_or(2.0 * c.radius + 0.5),
                    radius: c.radius,
                    weight: weight_of(c.radius, c.density, c.weight),
                    mass: c.mass,
                    sigma: c.sigma_factor * c.radius,
                    cutoff: c.cutoff_factor * c.sigma_factor * c.radius,
                    friction: self.friction.clone(),
                })
                .collect()
        } else {
            c.list
                .iter()
                .map(|e| {
                    let radius = e.radius.unwrap_or(c.radius);
                    CylinderSpec {
                        x: e.x,
                        height: e.height.or(c.height).unwrap_or(2.0 * radius + 0.5),
                        radius,
                        weight: weight_of(radius, e.density.unwrap_or(c.density), e.weight.or(c.weight)),
                        mass: e.mass.unwrap_or(c.mass),
                        sigma: c.sigma_factor * radius,
                        cutoff: c.cutoff_factor * c.sigma_factor * radius,
                        // A patch that does not read keeps [friction] here: validation refuses
                        // the scenario with the key named (`validate::check_friction`).
                        friction: e
                            .friction
                            .as_ref()
                            .and_then(|f| self.friction.with(f).ok())
                            .unwrap_or_else(|| self.friction.clone()),
                    }
                })
                .collect()
        };
        if c.jitter > 0.0 {
            let mut rng = crate::util::SplitMix64::new(self.run.seed);
            for s in &mut specs {
                s.x += c.jitter * (2.0 * rng.next_f64() - 1.0);
            }
        }
        specs
    }

    /// The scenario as run: defaults filled in, cylinders listed one by one, the version stamped.
    pub fn resolved(&self) -> Scenario {
        let mut s = self.clone();
        s.cheerios_version = crate::VERSION.to_string();
        s.output = self.output.resolved();
        s.cylinders.list = self
            .cylinder_specs()
            .into_iter()
            .map(|c| CylinderEntry {
                x: c.x,
                height: Some(c.height),
                radius: Some(c.radius),
                density: None,
                weight: Some(c.weight),
                mass: Some(c.mass),
                // Written out in full where it differs from [friction], absent where it does not.
                friction: (c.friction != self.friction).then(|| c.friction.to_patch()),
            })
            .collect();
        s.cylinders.count = None;
        s.cylinders.jitter = 0.0;
        s.bodies = self.resolved_bodies();
        s.run.cluster_gap = Some(self.cluster_gap());
        s
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario serialises")
    }
}

/// A body's shape in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BodyShape {
    /// A sphere (a Rapier ball).
    #[default]
    Sphere,
    /// A rod (a Rapier capsule), `length` its axis between the caps' centres.
    Rod,
}

/// One `[[bodies]]` entry: a body, or `count` equal ones in a line (`row` per row: a grid);
/// unset properties come from `[cylinders]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BodyEntry {
    /// `sphere` or `rod`.
    #[serde(default)]
    pub shape: BodyShape,
    /// Centre x (of the line or grid, with `count`); default the slab's middle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    /// Centre z (of the line or grid); default the slab's middle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// Radius R.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A rod's length: its axis between the centres of its caps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// A rod's axis in the horizontal plane, degrees from x towards z.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle: f64,
    /// rho: the weight is rho g R^3 for a sphere, rho g R^2 length for a rod (eq. 6's rho g R^2
    /// per unit length), unless `weight` is set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Weight, given directly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Inertial mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Initial height of the centre above the relaxed surface; default 2R + 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Equal bodies this entry places (default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Edge-to-edge gap between neighbours of a line or grid; default `[cylinders].gap`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// Bodies per row along x: `count` bodies in rows of `row`, rows stacked along z (a
    /// square grid with `row` = sqrt(count)); default all in one row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row: Option<usize>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A body with every property resolved (entry `entry` of `[[bodies]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// The `[[bodies]]` entry it comes from.
    pub entry: usize,
    /// A rod's angle as the scenario gives it, in degrees.
    pub angle_degrees: f64,
    /// Its parameters.
    pub params: BodyParams,
}

/// What a 3D scenario resolves (`dimensions = 3`: README, "Three-dimensional scenarios").
impl Scenario {
    /// Whether this is a 3D scenario.
    pub fn is_3d(&self) -> bool {
        self.dimensions == 3
    }

    /// The slab's walls in x and z.
    pub fn slab_walls(&self) -> (Walls, Walls) {
        (self.gel.walls_x.unwrap_or(self.gel.walls), self.gel.walls_z.unwrap_or(self.gel.walls))
    }

    /// Every body of a 3D scenario, resolved, in entry order (a line or grid row by row, x
    /// fastest).
    pub fn body_specs(&self) -> Vec<BodySpec> {
        let c = &self.cylinders;
        let centre = (0.5 * self.gel.width, 0.5 * self.gel.length.unwrap_or(0.0));
        let mut out = Vec::new();
        for (k, e) in self.bodies.iter().enumerate() {
            let radius = e.radius.unwrap_or(c.radius);
            let length = match e.shape {
                BodyShape::Sphere => 0.0,
                BodyShape::Rod => e.length.unwrap_or(0.0),
            };
            let angle = e.angle.to_radians();
            let density = e.density.unwrap_or(c.density);
            let weight = e.weight.or(c.weight).unwrap_or(match e.shape {
                BodyShape::Sphere => density * c.g * radius.powi(3),
                BodyShape::Rod => density * c.g * radius * radius * length,
            });
            let sigma = c.sigma_factor * radius;
            let gap = e.gap.unwrap_or(c.gap);
            // Pitches: the body's extent along x and z, and the gap.
            let pitch_x = 2.0 * radius + length * angle.cos().abs() + gap;
            let pitch_z = 2.0 * radius + length * angle.sin().abs() + gap;
            let n = e.count.unwrap_or(1);
            let per_row = e.row.unwrap_or(n).clamp(1, n.max(1));
            let rows = n.div_ceil(per_row);
            let (x0, z0) = (e.x.unwrap_or(centre.0), e.z.unwrap_or(centre.1));
            for i in 0..n {
                let (col, row) = (i % per_row, i / per_row);
                let in_row = per_row.min(n - row * per_row);
                out.push(BodySpec {
                    entry: k,
                    angle_degrees: e.angle,
                    params: BodyParams {
                        shape: match e.shape {
                            BodyShape::Sphere => Shape::Sphere,
                            BodyShape::Rod => Shape::Rod { length },
                        },
                        x: x0 + pitch_x * (col as f64 - 0.5 * (in_row as f64 - 1.0)),
                        z: z0 + pitch_z * (row as f64 - 0.5 * (rows as f64 - 1.0)),
                        height: e.height.or(c.height).unwrap_or(2.0 * radius + 0.5),
                        angle,
                        radius,
                        weight,
                        mass: e.mass.unwrap_or(c.mass),
                        sigma,
                        cutoff: c.cutoff_factor * sigma,
                        friction: self.friction.friction(),
                    },
                });
            }
        }
        out
    }

    /// Every body of a 3D scenario as its own `[[bodies]]` entry, each property written out (the
    /// resolved scenario's).
    pub(super) fn resolved_bodies(&self) -> Vec<BodyEntry> {
        self.body_specs()
            .into_iter()
            .map(|b| {
                let (shape, length) = match b.params.shape {
                    Shape::Sphere => (BodyShape::Sphere, None),
                    Shape::Rod { length } => (BodyShape::Rod, Some(length)),
                };
                let p = b.params;
                BodyEntry {
                    shape,
                    x: Some(p.x),
                    z: Some(p.z),
                    radius: Some(p.radius),
                    length,
                    angle: b.angle_degrees,
                    density: None,
                    weight: Some(p.weight),
                    mass: Some(p.mass),
                    height: Some(p.height),
                    count: None,
                    gap: None,
                    row: None,
                }
            })
            .collect()
    }
}
