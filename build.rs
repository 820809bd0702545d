//! Build probe and build identity.
//!
//! - The AVX-512 path of the lattice kernel (`src/kernel/avx512.rs`) needs the `std::arch`
//!   AVX-512 intrinsics, and the run-folder lock (`io::lock`) needs `File::try_lock`, both
//!   stable since Rust 1.89, while the crate supports 1.85. On older compilers the path is left
//!   out (`SimdPath::Avx512` reports itself unavailable) and run folders are not locked.
//! - `CHEERIOS_NUMERICS`: a digest of what decides the bits of a run besides the version: the
//!   source of the numerics modules, the compiler's version, the target, its enabled CPU
//!   features and the optimisation settings. A checkpoint records it and `resume` refuses a
//!   checkpoint of another build (`io::checkpoint`): a build of the same version with other
//!   numerics would continue to other bytes. It is FNV-1a 64 (as `util::Fnv64`), git-independent.

use std::path::Path;
use std::process::Command;

/// The modules whose source decides the numbers a run computes.
const NUMERICS: &[&str] = &[
    "src/kernel",
    "src/force",
    "src/gel",
    "src/integrate",
    "src/dynamics",
    "src/pipeline",
    "src/relax",
    "src/geometry",
];

fn main() {
    println!("cargo::rustc-check-cfg=cfg(cheerios_avx512)");
    println!("cargo::rustc-check-cfg=cfg(cheerios_file_lock)");
    println!("cargo::rerun-if-changed=build.rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .unwrap_or_default();
    // "rustc 1.95.0 (...)"
    let minor = version.split_whitespace().nth(1).and_then(|v| v.split('.').nth(1)?.parse::<u32>().ok());
    if minor.is_some_and(|m| m >= 89) {
        println!("cargo::rustc-cfg=cheerios_avx512");
        println!("cargo::rustc-cfg=cheerios_file_lock");
    }
    let mut hash = Fnv(0xcbf2_9ce4_8422_2325);
    hash.update(version.trim().as_bytes());
    for key in
        ["TARGET", "PROFILE", "OPT_LEVEL", "DEBUG", "CARGO_CFG_TARGET_FEATURE", "CARGO_ENCODED_RUSTFLAGS"]
    {
        println!("cargo::rerun-if-env-changed={key}");
        hash.update(key.as_bytes());
        hash.update(std::env::var(key).unwrap_or_default().as_bytes());
    }
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    for dir in NUMERICS {
        println!("cargo::rerun-if-changed={dir}");
        let mut files = Vec::new();
        sources(&Path::new(&root).join(dir), &mut files);
        files.sort();
        for f in files {
            hash.update(f.strip_prefix(&root).unwrap_or(&f).to_string_lossy().as_bytes());
            hash.update(&std::fs::read(&f).unwrap_or_default());
        }
    }
    println!("cargo::rustc-env=CHEERIOS_NUMERICS={:016x}", hash.0);
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// FNV-1a 64 (the build script cannot use the crate's `util::Fnv64`).
struct Fnv(u64);

impl Fnv {
    fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
