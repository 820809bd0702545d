//! The kernel's parameter and option types: bond parameters, leap-frog coefficients, SIMD
//! paths, options, the step report and the errors. Below the sweep files, which all use them.

/// The environment variable that forces a SIMD path (`scalar`, `avx2`, `avx512`, `auto`).
pub const SIMD_ENV: &str = "CHEERIOS_SIMD";

/// Why a structured kernel cannot be built or a SIMD path chosen.
#[derive(Debug, thiserror::Error)]
pub enum KernelError {
    /// The lattice is not one the row sweep covers.
    #[error("the structured kernel does not cover this lattice: {0}")]
    Unsupported(String),
    /// The requested instruction set is missing on this CPU.
    #[error("the {0} path is not available on this CPU")]
    Unavailable(SimdPath),
    /// `CHEERIOS_SIMD` holds an unknown name.
    #[error("{SIMD_ENV}={0:?}: expected scalar, avx2, avx512 or auto")]
    BadSimdName(String),
}

/// An instruction set for the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdPath {
    /// Plain f64 arithmetic.
    Scalar,
    /// 4 lanes of f64.
    Avx2,
    /// 8 lanes of f64.
    Avx512,
}

impl SimdPath {
    /// Every path, narrowest first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Scalar, SimdPath::Avx2, SimdPath::Avx512];

    /// The path's name as `CHEERIOS_SIMD` spells it.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Scalar => "scalar",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run the path.
    pub fn is_available(self) -> bool {
        match self {
            SimdPath::Scalar => true,
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            SimdPath::Avx2 => is_x86_feature_detected!("avx2"),
            #[cfg(all(any(target_arch = "x86", target_arch = "x86_64"), cheerios_avx512))]
            SimdPath::Avx512 => is_x86_feature_detected!("avx512f"),
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The widest available path.
    pub fn best() -> SimdPath {
        *SimdPath::ALL.iter().rev().find(|p| p.is_available()).unwrap_or(&SimdPath::Scalar)
    }

    /// `CHEERIOS_SIMD`, if set: a path, or None for `auto` or unset.
    pub fn from_env() -> Result<Option<SimdPath>, KernelError> {
        match std::env::var(SIMD_ENV) {
            Ok(v) if v.trim().eq_ignore_ascii_case("auto") || v.trim().is_empty() => Ok(None),
            Ok(v) => v.parse().map(Some),
            Err(_) => Ok(None),
        }
    }

    /// The requested path, else the environment's, else the best; an unavailable request is
    /// an error (a forced path that silently ran another would defeat the check it is for).
    pub fn resolve(requested: Option<SimdPath>) -> Result<SimdPath, KernelError> {
        let path = match requested {
            Some(p) => p,
            None => SimdPath::from_env()?.unwrap_or_else(SimdPath::best),
        };
        if path.is_available() {
            Ok(path)
        } else {
            Err(KernelError::Unavailable(path))
        }
    }
}

impl std::fmt::Display for SimdPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SimdPath {
    type Err = KernelError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SimdPath::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| KernelError::BadSimdName(s.into()))
    }
}

/// The bond parameters (the scenario's K, L): rest lengths are `bond_length` times the
/// lattice's bond scale (1, or sqrt 2 for square diagonals), as the engine builds `BondTerm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondParams {
    /// Spring constant K.
    pub stiffness: f64,
    /// Rest length of a nearest-neighbour bond.
    pub bond_length: f64,
    /// L of the -(L/r)^6 term.
    pub lj_length: f64,
}

/// The damped leap-frog's coefficients (`integrate::leapfrog`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leapfrog {
    /// Time step.
    pub dt: f64,
    /// Velocity factor (1 - gamma dt/2) / (1 + gamma dt/2).
    pub keep: f64,
    /// Force-to-velocity factor dt / (m (1 + gamma dt/2)).
    pub kick: f64,
}

impl Leapfrog {
    /// The coefficients for bead mass, damping rate and time step.
    pub fn new(mass: f64, damping: f64, dt: f64) -> Leapfrog {
        let half = 0.5 * damping * dt;
        Leapfrog { dt, keep: (1.0 - half) / (1.0 + half), kick: dt / (mass * (1.0 + half)) }
    }
}

/// How a kernel runs: threads, SIMD path, thread synchronisation.
#[derive(Debug, Clone, Copy, Default)]
pub struct KernelOptions {
    /// Threads, the caller's included (1: no pool at all).
    pub threads: usize,
    /// None: `CHEERIOS_SIMD`, else the best the CPU has.
    pub simd: Option<SimdPath>,
    /// How the bands synchronise.
    pub threading: Threading,
    /// `threads` is the most the kernel may use: it times its own steps on one thread and on
    /// `threads` and keeps the faster, again and again as the run goes on (`kernel::tuner`).
    pub tune_threads: bool,
}

/// Beads below which two kernel threads never beat one on the whole step (`cheerios bench`,
/// 2-core AMD EPYC, quiet: 0.7-0.95x at 977 beads, 0.86-1.24x at 2,031): a step is so short
/// that the barrier and the fixed per-step costs eat what the second band gives. Above it
/// whether they pay depends on the machine and its load (1.07-1.38x at 3,059 and 1.26-1.44x at
/// 4,724 beads one day, 0.98-1.35x at 4,724 another), so the kernel times both on the run
/// (`kernel::tuner`; README, "Performance").
pub const TWO_THREADS_FROM: usize = 3_000;

/// The kernel's threads when the caller does not say: one below `TWO_THREADS_FROM` beads;
/// from there every core, the kernel timing one thread against them on the run and keeping
/// the faster (`kernel::tuner`). The bits do not depend on it.
pub fn auto_threads(beads: usize, simd: Option<SimdPath>) -> KernelOptions {
    let threads = if beads < TWO_THREADS_FROM { 1 } else { crate::util::cores() };
    KernelOptions { threads, simd, tune_threads: threads > 1, ..Default::default() }
}

impl KernelOptions {
    /// Default options with `threads` threads.
    pub fn threads(threads: usize) -> Self {
        KernelOptions { threads, ..Default::default() }
    }
}

/// What a step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// dt |v(n + 1/2)| of the fastest bead (NaN if any velocity is NaN).
    pub max_displacement: f64,
    /// Its id: the first NaN, else the first of the largest.
    pub bead: usize,
    /// Bond energy at x(n), when asked for.
    pub energy: Option<f64>,
}

/// How the bands of a multi-threaded sweep are run (see `bands`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Threading {
    /// Persistent workers meeting at a spin-wait barrier (the default: cheaper per step).
    #[default]
    SpinBarrier,
    /// rayon's scope per phase (kept for the measurement).
    Rayon,
}
