//! Analysis of a run folder (docs/model.md, "Observables"): the surface profile and its decay
//! length, settling depths, depth against gap (Fig. 2C), the coalescence law (Fig. 2D) and the
//! cluster history with the space-time data of Fig. 3. `analyze` reads a folder and returns
//! everything as one serialisable `Analysis` (`cheerios analyze` writes it to analysis.json).
//!
//! - `run_data`: reading the run folder back;
//! - `frames`: reading frames.xyz frame by frame (movies, snapshots);
//! - `fit`: least squares (exponential by Levenberg-Marquardt, line), R^2, local decay length;
//! - `profile`: contact zone, window, fit, settling depth;
//! - `reference`: the lone-cylinder reference of a many-cylinder run;
//! - `coalescence`, `depth`, `history`: the two- and many-cylinder observables (the cluster
//!   history is read from the run's own cluster labels);
//! - `radial`, `bessel`: a 3D run's lone-sphere dent, azimuthally averaged, fitted by the
//!   exponential and by K0 (A&S's approximations of K0 and K1);
//! - `slab`, over `slab_data`, `slab_pair`, `slab_rods`: a 3D run folder whole (the lone
//!   sphere, two spheres' depths and coalescence law, two rods' angle and torques, clusters in
//!   the plane; docs/analysis-3d.md).

mod analyze;
pub mod bessel;
pub mod coalescence;
pub mod depth;
mod error;
pub mod fit;
pub mod frames;
pub mod history;
pub mod lone;
pub mod profile;
pub mod radial;
pub mod reference;
pub mod rod_dent;
pub mod run_data;
pub mod slab;
pub mod slab_data;
pub mod slab_pair;
pub mod slab_rods;

pub(crate) use analyze::disks;
pub use analyze::{analyze, own_profile, Analysis, CylinderDepth};
pub use error::AnalysisError;
