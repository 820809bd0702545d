//! The divider bound of the kernel: every bond costs one correctly rounded square root and one
//! division (`sweep::bond`), which share the divider, the one unit that cannot issue every
//! cycle. This file measures what that pair costs per lane on a SIMD path of the machine at
//! hand, so that `cheerios bench` can state the kernel's speed as a share of the bound
//! `1 / (bond lanes per bead x seconds per lane)` instead of a figure from another CPU.

use std::time::Instant;

use super::lanes::{Lanes, LANES};
use super::params::SimdPath;

/// Independent chains: enough to cover the pair's latency (a square root then a division, ~30
/// to 50 cycles) with its throughput (~10 to 20 cycles per register) on any x86 core.
const CHAINS: usize = 6;

/// `rounds` times, `1 / sqrt(v)` on `CHAINS` independent blocks of lanes; v -> 1 / sqrt v
/// converges to 1, so the values stay normal for ever. Returns a sum so nothing is elided.
#[inline(always)]
fn pairs<V: Lanes>(rounds: u64) -> f64 {
    let one = V::splat(1.0);
    let mut v: [V; CHAINS] = std::array::from_fn(|k| V::splat(2.0 + k as f64));
    for _ in 0..rounds {
        for x in v.iter_mut() {
            *x = one.div(x.sqrt());
        }
    }
    v.iter().map(|x| x.to_array()[0]).sum()
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
unsafe fn pairs_avx2(rounds: u64) -> f64 {
    pairs::<super::avx2::Avx2>(rounds)
}

#[cfg(all(any(target_arch = "x86", target_arch = "x86_64"), cheerios_avx512))]
#[allow(clippy::incompatible_msrv)]
#[target_feature(enable = "avx512f")]
unsafe fn pairs_avx512(rounds: u64) -> f64 {
    pairs::<super::avx512::Avx512>(rounds)
}

fn pairs_on(path: SimdPath, rounds: u64) -> f64 {
    match path {
        // SAFETY: only reached for a path the CPU has (`measure` checks `is_available`).
        #[cfg(all(any(target_arch = "x86", target_arch = "x86_64"), cheerios_avx512))]
        SimdPath::Avx512 => unsafe { pairs_avx512(rounds) },
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        SimdPath::Avx2 => unsafe { pairs_avx2(rounds) },
        _ => pairs::<super::scalar::Scalar>(rounds),
    }
}

/// Seconds per lane of one square root and one division on `path` (None if the CPU lacks
/// it), on each of `threads` threads running the chains at once: the best of five runs of
/// about `seconds / 5` each, a run timed by its slowest thread. Two threads whose CPUs share
/// one divider (the two hardware threads of one core, which a VM may present as two cores)
/// take twice one thread's time per lane, so the kernel's bound on them is one core's.
pub fn bond_pair_seconds(path: SimdPath, seconds: f64, threads: usize) -> Option<f64> {
    if !path.is_available() {
        return None;
    }
    let lanes_per_round = (CHAINS * LANES) as f64;
    // Size a run from a short calibration on one thread.
    let mut rounds = 1000u64;
    loop {
        let t = Instant::now();
        std::hint::black_box(pairs_on(path, rounds));
        let took = t.elapsed().as_secs_f64();
        if took > 0.01 || rounds > 1 << 40 {
            rounds = ((rounds as f64) * (0.2 * seconds / took.max(1e-9))).max(1000.0) as u64;
            break;
        }
        rounds *= 8;
    }
    let best = (0..5).map(|_| concurrent_run(path, rounds, threads.max(1))).fold(f64::INFINITY, f64::min);
    Some(best / (rounds as f64 * lanes_per_round))
}

/// Wall seconds of `rounds` rounds on each of `threads` threads started together.
fn concurrent_run(path: SimdPath, rounds: u64, threads: usize) -> f64 {
    let start = std::sync::Barrier::new(threads);
    let run = || {
        start.wait();
        let t = Instant::now();
        std::hint::black_box(pairs_on(path, std::hint::black_box(rounds)));
        t.elapsed().as_secs_f64()
    };
    std::thread::scope(|s| {
        let others: Vec<_> = (1..threads).map(|_| s.spawn(run)).collect();
        let mine = run();
        others.into_iter().map(|h| h.join().unwrap_or(f64::INFINITY)).fold(mine, f64::max)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// v -> 1 / sqrt v from 2 + k stays finite and converges to 1 (so the measurement runs on
    /// normal numbers, not on denormals or NaN, whose timing differs).
    #[test]
    fn the_chain_stays_normal() {
        let s = pairs::<super::super::scalar::Scalar>(200);
        assert!((s - CHAINS as f64).abs() < 1e-12, "{s}");
    }
}
