//! The lone-cylinder reference of a many-cylinder run: the profile of the same cylinder alone
//! on the same gel. It supplies Lc, A and the lone settling depth that Figs. 2C and 2D scale
//! by. The analysis only reads it: a single-cylinder run is its own reference; for a
//! many-cylinder run the caller passes one in (`crate::analysis::lone` makes it).

use serde::Serialize;

use super::profile::ProfileAnalysis;

/// Settling time of the lone cylinder: the default gel's dent is settled to < 0.1 % by then
/// (single.toml runs this long).
pub const LONE_SETTLE_TIME: f64 = 100.0;

/// A lone cylinder's settled profile.
#[derive(Debug, Clone, Serialize)]
pub struct LoneReference {
    /// Where it came from: "this run", "lone-cylinder simulation" or a run folder.
    pub source: String,
    /// Its profile analysis (fit, window, settling depth).
    pub profile: ProfileAnalysis,
    /// The lone cylinder's centre height.
    pub centre_y: f64,
}
