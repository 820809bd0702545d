//! Small helpers with no physics in them.

/// SplitMix64: a tiny, well-known generator, so a seed means the same numbers on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The cores this process may use (1 when the system cannot say).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Fsyncs a folder so that a rename inside it survives a crash (best effort: some file
/// systems cannot open a folder for syncing, and then nothing more can be done).
pub fn sync_dir(dir: &std::path::Path) {
    let dir = if dir.as_os_str().is_empty() { std::path::Path::new(".") } else { dir };
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// FNV-1a, 64 bits: a small, fixed, well-known hash for digests that must be the same on
/// every machine and version (settings digests, the recorded content of finished files). It
/// detects accidental change, not tampering.
#[derive(Debug, Clone)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// Feeds `bytes`.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The digest as a number.
    pub fn value(&self) -> u64 {
        self.0
    }

    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }

    /// The digest of `bytes` as 16 hex digits.
    pub fn of(bytes: &[u8]) -> String {
        let mut h = Self::default();
        h.update(bytes);
        h.hex()
    }
}

/// The largest magnitude a physical parameter may have (stiffness, weights, densities,
/// gravities), in the model's units: far above any study (the defaults are 1 to 2000), and
/// far enough below overflow that the time-step bound, built of their products, stays finite.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// The longest line of an echoed input in a message, in characters.
pub const MAX_ECHO_CHARS: usize = 300;

/// `text` with every line over `MAX_ECHO_CHARS` cut there and the cut said (a parser's message
/// echoes the offending line in full: a 2 MB line must not make a 2 MB message).
pub fn cap_lines(text: &str) -> String {
    let cut = |line: &str| match line.char_indices().nth(MAX_ECHO_CHARS) {
        Some((at, _)) => format!("{}... ({} more characters)", &line[..at], line[at..].chars().count()),
        None => line.to_string(),
    };
    text.split('\n').map(cut).collect::<Vec<_>>().join("\n")
}

/// A number for a message: plain where that is short, else in scientific notation (so that
/// `1e308` is not printed with 309 digits).
pub fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `v` with `digits` decimals where that is readable (1e-4 <= |v| < 1e9, or 0), else in
/// scientific notation with `digits` decimals of the mantissa.
pub fn decimals(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&v.abs()) {
        format!("{v:.digits$}")
    } else {
        format!("{v:.digits$e}")
    }
}
