//! Build probe: the AVX-512 path of the lattice kernel (`src/kernel/avx512.rs`) needs the
//! `std::arch` AVX-512 intrinsics, stable since Rust 1.89, while the crate supports 1.85. On
//! older compilers the path is left out (`SimdPath::Avx512` reports itself unavailable).

use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(cheerios_avx512)");
    println!("cargo::rerun-if-changed=build.rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let minor = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        // "rustc 1.95.0 (...)"
        .and_then(|v| v.split_whitespace().nth(1)?.split('.').nth(1)?.parse::<u32>().ok());
    if minor.is_some_and(|m| m >= 89) {
        println!("cargo::rustc-cfg=cheerios_avx512");
    }
}
