//! The formats of a run folder's files, as serde types: the one definition that the writers
//! (`dump`, `output`) and the readers (`analysis`, `lone`, `sweep`, `resume`) share.
//!
//! | file | type | written by | read by |
//! |---|---|---|---|
//! | `cylinders.csv` | `CylinderRow`, one per cylinder per output interval | `writers::CylindersCsv` | `analysis::run_data` |
//! | `surface.csv` | `SurfaceRow`, one per top-row bead per output interval | `writers::SurfaceCsv` | `analysis::run_data` |
//! | `summary.json` | `Summary` (the `RunReport` flattened into it) | `RunFolder` | `analysis`, `sweep` |
//! | `frames.xyz` | `FrameHeader`, the comment line of each frame | `writers::ExtendedXyz` | `analysis::frames` |
//! | `checkpoint.bin` | `Checkpoint` (binary, `io::checkpoint`) | `writers::Checkpointer` | `cheerios resume` |
//!
//! CSV numbers are written by `number` (the shortest text that reads back as the same f64), so
//! a row read back is the row written, bit for bit (the round-trip tests below).

use serde::{Deserialize, Serialize};

use crate::dynamics::{Dim2, Dimension};
use crate::gel::LatticeInfo;
use crate::pipeline::{Relaxation, RunReport, State};
use crate::relax::RelaxProgress;

/// Shortest text that reads back as the same f64 (Rust's formatting round-trips); exponent
/// notation for very small or large magnitudes keeps the columns short.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// One row of `cylinders.csv`: one cylinder at one output time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderRow {
    /// Output time.
    pub t: f64,
    /// Cylinder id.
    pub id: usize,
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Rotation angle.
    pub angle: f64,
    /// Velocity of the centre, x.
    pub vx: f64,
    /// Velocity of the centre, y.
    pub vy: f64,
    /// Angular velocity.
    pub omega: f64,
    /// The gel's total force on the cylinder, x.
    pub fx_gel: f64,
    /// The gel's total force on the cylinder, y.
    pub fy_gel: f64,
    /// Friction force, x.
    pub fx_friction: f64,
    /// Friction force, y.
    pub fy_friction: f64,
    /// Cluster label (0, 1, ... from the left).
    pub cluster: usize,
    /// (v_x + omega r_c) / v_x: 0 rolling, 1 sliding; empty at rest or off the gel.
    pub slip_ratio: Option<f64>,
}

impl CylinderRow {
    /// The columns, in order (README, "Output reference").
    pub const HEADER: [&'static str; 14] = [
        "t",
        "id",
        "x",
        "y",
        "angle",
        "vx",
        "vy",
        "omega",
        "fx_gel",
        "fy_gel",
        "fx_friction",
        "fy_friction",
        "cluster",
        "slip_ratio",
    ];

    /// The row as the file's text fields.
    pub fn record(&self) -> [String; 14] {
        [
            number(self.t),
            self.id.to_string(),
            number(self.x),
            number(self.y),
            number(self.angle),
            number(self.vx),
            number(self.vy),
            number(self.omega),
            number(self.fx_gel),
            number(self.fy_gel),
            number(self.fx_friction),
            number(self.fy_friction),
            self.cluster.to_string(),
            self.slip_ratio.map(number).unwrap_or_default(),
        ]
    }
}

/// One row of `surface.csv`: one top-row bead at one output time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfaceRow {
    /// Output time.
    pub t: f64,
    /// Bead x.
    pub x: f64,
    /// Bead y.
    pub y: f64,
    /// Height minus the height in the unloaded gel.
    pub xi: f64,
}

impl SurfaceRow {
    /// The columns, in order.
    pub const HEADER: [&'static str; 4] = ["t", "x", "y", "xi"];

    /// The row as the file's text fields.
    pub fn record(&self) -> [String; 4] {
        [number(self.t), number(self.x), number(self.y), number(self.xi)]
    }
}

/// One row of `bodies.csv` (3D runs): one sphere or rod at one output time. The orientation
/// is Rapier's unit quaternion (w, x, y, z), taking the body's frame to the world's (a rod's
/// axis is its local x); the forces and torques are by term, as the step applied them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyRow {
    /// Output time.
    pub t: f64,
    /// Body id.
    pub id: usize,
    /// Centre.
    pub x: f64,
    /// Centre y (height).
    pub y: f64,
    /// Centre z.
    pub z: f64,
    /// Orientation quaternion, scalar part.
    pub qw: f64,
    /// Orientation quaternion, x.
    pub qx: f64,
    /// Orientation quaternion, y.
    pub qy: f64,
    /// Orientation quaternion, z.
    pub qz: f64,
    /// Velocity of the centre.
    pub vx: f64,
    /// Velocity of the centre, y.
    pub vy: f64,
    /// Velocity of the centre, z.
    pub vz: f64,
    /// Angular velocity, x.
    pub wx: f64,
    /// Angular velocity, y.
    pub wy: f64,
    /// Angular velocity, z.
    pub wz: f64,
    /// The gel's force (the coupling), x, y, z.
    pub f_gel: [f64; 3],
    /// The body-side terms' force (soft contact), x, y, z.
    pub f_contact: [f64; 3],
    /// Friction's force, x, y, z.
    pub f_friction: [f64; 3],
    /// The field's torque about the centre (a rod's coupling and contacts), x, y, z.
    pub t_field: [f64; 3],
    /// Friction's torque, x, y, z.
    pub t_friction: [f64; 3],
    /// Whether static friction holds it.
    pub held: bool,
    /// Cluster label (0, 1, ... by least x).
    pub cluster: usize,
}

impl BodyRow {
    /// The columns, in order (README, "Output reference").
    pub const HEADER: [&'static str; 32] = [
        "t",
        "id",
        "x",
        "y",
        "z",
        "qw",
        "qx",
        "qy",
        "qz",
        "vx",
        "vy",
        "vz",
        "wx",
        "wy",
        "wz",
        "fx_gel",
        "fy_gel",
        "fz_gel",
        "fx_contact",
        "fy_contact",
        "fz_contact",
        "fx_friction",
        "fy_friction",
        "fz_friction",
        "tx_field",
        "ty_field",
        "tz_field",
        "tx_friction",
        "ty_friction",
        "tz_friction",
        "held",
        "cluster",
    ];

    /// The row as the file's text fields.
    pub fn record(&self) -> Vec<String> {
        let mut out = vec![number(self.t), self.id.to_string()];
        let scalars = [self.x, self.y, self.z, self.qw, self.qx, self.qy, self.qz];
        out.extend(
            scalars.into_iter().chain([self.vx, self.vy, self.vz, self.wx, self.wy, self.wz]).map(number),
        );
        for v in [self.f_gel, self.f_contact, self.f_friction, self.t_field, self.t_friction] {
            out.extend(v.into_iter().map(number));
        }
        out.push(self.held.to_string());
        out.push(self.cluster.to_string());
        out
    }
}

/// One row of a 3D run's `surface.csv`, the height field: one top-layer bead at one output
/// time (long format: `pandas.read_csv` loads it whole, `pivot` makes a frame per time).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeightRow {
    /// Output time.
    pub t: f64,
    /// Bead id (the same bead in every frame).
    pub id: usize,
    /// Bead x.
    pub x: f64,
    /// Bead z.
    pub z: f64,
    /// Bead y.
    pub y: f64,
    /// Height minus the height in the unloaded slab (the dent is negative).
    pub height: f64,
}

impl HeightRow {
    /// The columns, in order.
    pub const HEADER: [&'static str; 6] = ["t", "id", "x", "z", "y", "height"];

    /// The row as the file's text fields.
    pub fn record(&self) -> [String; 6] {
        [
            number(self.t),
            self.id.to_string(),
            number(self.x),
            number(self.z),
            number(self.y),
            number(self.height),
        ]
    }
}

/// The comment line of one frame of `frames.xyz` (extended XYZ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameHeader {
    /// The box: the gel's width (or period) and its depth plus room for the cylinders.
    pub cell: [f64; 2],
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Periodic in x.
    pub periodic: bool,
}

impl FrameHeader {
    /// The per-atom columns every frame declares.
    pub const PROPERTIES: &'static str = "species:S:1:pos:R:3:radius:R:1:dy:R:1:sigma:R:1";

    /// The line as written.
    pub fn line(&self) -> String {
        let [w, h] = self.cell;
        let pbc = if self.periodic { "T F F" } else { "F F F" };
        format!(
            "Lattice=\"{w} 0 0 0 {h} 0 0 0 1\" Properties={} Time={} step={} pbc=\"{pbc}\"",
            Self::PROPERTIES,
            self.time,
            self.step
        )
    }

    /// The per-atom columns of a 3D frame: a body's orientation is its unit quaternion in
    /// OVITO's order (x, y, z, w; beads 0 0 0 1), `length` a rod's axis (0 for beads, spheres).
    pub const PROPERTIES_3D: &'static str =
        "species:S:1:pos:R:3:radius:R:1:dy:R:1:sigma:R:1:orientation:R:4:length:R:1";

    /// The line of a 3D frame: the box `cell` (x, y, z extents) and which horizontal axes are
    /// periodic (x, z).
    pub fn line_3d(cell: [f64; 3], periodic: [bool; 2], time: f64, step: u64) -> String {
        let [w, h, l] = cell;
        let flag = |p: bool| if p { "T" } else { "F" };
        format!(
            "Lattice=\"{w} 0 0 0 {h} 0 0 0 {l}\" Properties={} Time={time} step={step} pbc=\"{} F {}\"",
            Self::PROPERTIES_3D,
            flag(periodic[0]),
            flag(periodic[1])
        )
    }

    /// Reads a comment line back; `Err` says which field is missing or malformed.
    pub fn parse(line: &str) -> Result<FrameHeader, String> {
        let field = |key: &str| -> Result<&str, String> {
            let start =
                line.find(&format!("{key}=")).ok_or_else(|| format!("no {key}= field"))? + key.len() + 1;
            let rest = &line[start..];
            Ok(match rest.strip_prefix('"') {
                Some(q) => q.split('"').next().unwrap_or(""),
                None => rest.split_whitespace().next().unwrap_or(""),
            })
        };
        let num = |key: &str, text: &str| {
            text.parse::<f64>().map_err(|_| format!("{key} is not a number: {text:?}"))
        };
        let lattice: Vec<&str> = field("Lattice")?.split_whitespace().collect();
        if lattice.len() != 9 {
            return Err(format!("Lattice holds {} numbers, expected 9", lattice.len()));
        }
        let properties = field("Properties")?;
        if properties != Self::PROPERTIES {
            return Err(format!("Properties={properties}, expected {}", Self::PROPERTIES));
        }
        let step = field("step")?;
        Ok(FrameHeader {
            cell: [num("Lattice", lattice[0])?, num("Lattice", lattice[4])?],
            time: num("Time", field("Time")?)?,
            step: step.parse().map_err(|_| format!("step is not a whole number: {step:?}"))?,
            periodic: field("pbc")?.starts_with('T'),
        })
    }
}

/// How a run ended (`status` in summary.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// It ran to its end (duration or stop condition).
    Finished,
    /// It stopped on an error (`error` says which).
    Failed,
    /// A signal stopped it; `checkpoint.bin` holds its state (`cheerios resume`).
    Interrupted,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Version of the program that ran.
    pub cheerios_version: String,
    /// Scenario name.
    pub scenario: String,
    /// How the run ended.
    pub status: RunStatus,
    /// The error of a failed or interrupted run.
    pub error: Option<String>,
    /// Steps taken when an interrupted run stopped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interrupted_at_step: Option<u64>,
    /// The run report of a finished run (its fields written at the top level).
    #[serde(flatten)]
    pub report: Option<RunReport>,
    /// The lattice as built.
    pub lattice: LatticeInfo,
    /// The gel-only relaxation before loading.
    pub gel_relaxation: Relaxation,
    /// The time step.
    pub dt: f64,
    /// The stability bound dt was checked against.
    pub dt_stability_bound: f64,
    /// Each cylinder's resolved properties (2D runs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cylinders: Vec<CylinderSummary>,
    /// Each sphere's and rod's resolved properties (3D runs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodySummary>,
    /// A 3D slab's period in z with periodic z walls (`lattice.period` is x's); absent in 2D.
    /// Not in `LatticeInfo`: that is part of a checkpoint's state, whose binary encoding
    /// cannot leave out a field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_z: Option<f64>,
    /// What the minimisation did (`cheerios relax`'s run folders only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relax: Option<crate::relax::RelaxReport>,
}

/// One cylinder in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CylinderSummary {
    /// Cylinder id (the `id` of cylinders.csv).
    pub id: usize,
    /// Radius R.
    pub radius: f64,
    /// Gel-cylinder length scale sigma.
    pub sigma: f64,
    /// Weight.
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
}

/// One sphere or rod in `summary.json` (3D runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodySummary {
    /// Body id (the `id` of bodies.csv).
    pub id: usize,
    /// `sphere` or `rod`.
    pub shape: String,
    /// Radius R.
    pub radius: f64,
    /// A rod's axis length (0 for a sphere).
    pub length: f64,
    /// Gel-body length scale sigma.
    pub sigma: f64,
    /// Weight.
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
}

/// The first bytes of `checkpoint.bin` (the format's name and version; then `Checkpoint` in
/// postcard's binary encoding, then `CHECKSUM_BYTES` of checksum). Version 02 added the
/// checksum, the build identity, the run identity and the prefix digests; 03 the progress of
/// an interrupted relaxation.
pub const CHECKPOINT_MAGIC: &[u8; 16] = b"cheerios-ckpt-03";

/// The checkpoint's last bytes: FNV-1a 64 (`util::Fnv64`) of everything before them, little
/// endian. It detects accidental damage (a flipped bit, a torn copy), not tampering.
pub const CHECKSUM_BYTES: usize = 8;

/// One output file when a checkpoint was written: its length, and a digest of those bytes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileLength {
    /// The file's name in the run folder.
    pub file: String,
    /// Its length then.
    pub bytes: u64,
    /// FNV-1a 64 of its first `bytes` bytes (16 hex digits): a resume refuses a file whose
    /// checkpointed part was edited, or that belongs to another run.
    pub fnv1a64: String,
}

/// `checkpoint.bin`: everything a run needs to continue from a step as if it had never stopped.
#[derive(Clone, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Checkpoint<D: Dimension = Dim2> {
    /// Version of the program that wrote it (a resume refuses another version: the same bits
    /// are only promised by the same program).
    pub cheerios_version: String,
    /// The build identity of the numerics that wrote it (`crate::NUMERICS`; a resume refuses
    /// another build of the same version).
    pub numerics: String,
    /// The run it belongs to: FNV-1a 64 of `scenario_toml` (16 hex digits).
    pub run: String,
    /// The run folder's `scenario.toml` as it was (a resume refuses an edited one).
    pub scenario_toml: String,
    /// Each output file's length and digest (a resume checks them, then truncates each file).
    pub files: Vec<FileLength>,
    /// The simulation's state (`pipeline::State`, whole).
    pub state: State<D>,
    /// The minimisation's progress, when the checkpoint is of an interrupted `relax` (whose
    /// folder is then written again when it ends), not of a run.
    pub relax: Option<RelaxProgress>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv_round_trip<T: serde::de::DeserializeOwned>(header: &[&str], record: &[String]) -> T {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(header).unwrap();
        w.write_record(record).unwrap();
        let bytes = w.into_inner().unwrap();
        let mut r = csv::Reader::from_reader(bytes.as_slice());
        r.deserialize().next().expect("one row").expect("it reads")
    }

    /// Awkward values (tiny, huge, negative zero's sign lost to 0 only in text "-0", a missing
    /// slip ratio) come back as the same bits: the reader measures what the writer wrote.
    #[test]
    fn csv_rows_round_trip() {
        for slip in [None, Some(0.25), Some(-3.0e-17)] {
            let row = CylinderRow {
                t: 0.1 + 0.2,
                id: 3,
                x: 1e-300,
                y: -7.25e20,
                angle: std::f64::consts::PI,
                vx: -1.0 / 3.0,
                vy: 5e-5,
                omega: 0.0,
                fx_gel: 123456.789,
                fy_gel: f64::MIN_POSITIVE,
                fx_friction: -0.0001,
                fy_friction: 9.999999999999999e14,
                cluster: 1,
                slip_ratio: slip,
            };
            let back: CylinderRow = csv_round_trip(&CylinderRow::HEADER, &row.record());
            assert_eq!(back, row);
        }
        let s = SurfaceRow { t: 2.5, x: 1.0 / 7.0, y: 39.99999999999999, xi: -3.3e-9 };
        let back: SurfaceRow = csv_round_trip(&SurfaceRow::HEADER, &s.record());
        assert_eq!(back, s);
    }

    #[test]
    fn frame_header_round_trips_and_names_bad_fields() {
        let h = FrameHeader { cell: [100.0, 43.25], time: 0.1 + 0.2, step: 60, periodic: true };
        assert_eq!(FrameHeader::parse(&h.line()), Ok(h));
        let bad = h.line().replace("step=60", "step=6x");
        assert!(FrameHeader::parse(&bad).unwrap_err().contains("step"), "the field is named");
    }
}
