//! The kernel's thread count when the caller leaves it to the engine: measured on the run
//! itself, not guessed from the gel's size. Whether two bands beat one depends on the machine
//! (its cores' cache and barrier latency), on what else runs on it (a busy second core makes
//! the barrier wait) and on the rest of the step (on the paper's 4.7k-bead gel Rapier and the
//! coupling take a constant ~6-9 us, during which the worker waits), so no fixed size
//! threshold holds on every machine of this kind (README, "Threads").
//!
//! A trial times whole steps (from one `LatticeKernel::step` to the next, so the other
//! stages and the worker's wait count too) in windows that alternate between one thread and
//! every thread, and keeps the faster by the median step; one thread on a tie, since it
//! leaves the other core free. Trials repeat while the run goes on, each after fifty times its
//! own length has passed, so a run whose machine gets busier or quieter follows it at a cost
//! of at most ~1 % of its steps in the slower choice. The bits do not depend on any of this:
//! every thread count gives the same bytes (`tests/determinism.rs`).

use std::time::{Duration, Instant};

/// Steps per window; the first `WARM_UP` after a switch are not counted (the other band's
/// caches and a parked worker's wake-up belong to the switch, not to the choice).
const WINDOW: usize = 40;
const WARM_UP: usize = 8;
/// Windows per choice in a trial, alternating. On the 2-core VM of 2026-12-22 a window of two
/// threads now and then ran at twice its neighbours' step for tens of milliseconds (430-470 us
/// against 190-215 at 74k beads); with four windows each, one such window cannot decide.
const ROUNDS: usize = 4;
/// Every thread must beat one thread's median step by this factor to be kept.
const MARGIN: f64 = 0.95;
/// A trial repeats after this many times its own wall time, and never sooner than `MIN_GAP`.
const GAP_FACTOR: u32 = 50;
const MIN_GAP: Duration = Duration::from_millis(500);

/// What the last trial measured: each choice's median wall time per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreadTrial {
    /// The thread count kept.
    pub threads: usize,
    /// (threads, median seconds per step) of one thread, then of every thread.
    pub per_step: [(usize, f64); 2],
}

enum Phase {
    /// Timing window `window` (even: one thread, odd: every thread); `steps` of it started.
    Trial { started: Instant, window: usize, steps: usize },
    /// Keeping the last trial's choice until `until`.
    Settled { until: Instant },
}

/// Chooses between one thread and `most` threads by timing the run's own steps.
pub(crate) struct Tuner {
    choices: [usize; 2],
    phase: Phase,
    last_tick: Option<Instant>,
    /// The choice the running step was given, if its time counts in a trial.
    timing: Option<usize>,
    samples: [Vec<f64>; 2],
    last_trial: Option<ThreadTrial>,
}

impl Tuner {
    pub(crate) fn new(most: usize) -> Tuner {
        Tuner {
            choices: [1, most],
            // The first tick starts the first trial.
            phase: Phase::Settled { until: Instant::now() },
            last_tick: None,
            timing: None,
            samples: [Vec::new(), Vec::new()],
            last_trial: None,
        }
    }

    /// The thread count the next step should run on, given that it starts `now` (and so
    /// that the step before it ended now).
    pub(crate) fn tick(&mut self, now: Instant) -> usize {
        if let (Some(last), Some(choice)) = (self.last_tick.replace(now), self.timing.take()) {
            self.samples[choice].push((now - last).as_secs_f64());
        }
        if let Phase::Settled { until } = self.phase {
            if now < until {
                return self.last_trial.map_or(self.choices[0], |t| t.threads);
            }
            self.samples.iter_mut().for_each(Vec::clear);
            self.phase = Phase::Trial { started: now, window: 0, steps: 0 };
        }
        let Phase::Trial { started, window, steps } = &mut self.phase else { unreachable!() };
        if *steps == WINDOW {
            *window += 1;
            *steps = 0;
        }
        if *window == 2 * ROUNDS {
            let gap = ((now - *started) * GAP_FACTOR).max(MIN_GAP);
            let trial = self.decide();
            self.last_trial = Some(trial);
            self.phase = Phase::Settled { until: now + gap };
            return trial.threads;
        }
        let choice = *window % 2;
        if *steps >= WARM_UP {
            self.timing = Some(choice);
        }
        *steps += 1;
        self.choices[choice]
    }

    fn decide(&mut self) -> ThreadTrial {
        let [one, most] = [0, 1].map(|c| median(&mut self.samples[c]));
        let threads = if most < MARGIN * one { self.choices[1] } else { self.choices[0] };
        ThreadTrial { threads, per_step: [(self.choices[0], one), (self.choices[1], most)] }
    }

    /// Whether a trial is running.
    pub(crate) fn in_trial(&self) -> bool {
        matches!(self.phase, Phase::Trial { .. })
    }

    /// The last finished trial (None before the first ends).
    pub(crate) fn last_trial(&self) -> Option<ThreadTrial> {
        self.last_trial
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::INFINITY;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives the tuner with a clock on which a step takes `cost(threads)` seconds, and
    /// returns the threads it settles on after its first trial and how many steps that took.
    fn settle(mut cost: impl FnMut(usize) -> f64) -> (usize, usize) {
        let mut tuner = Tuner::new(2);
        let start = Instant::now();
        let mut now = start;
        for step in 0..10_000 {
            let threads = tuner.tick(now);
            if let Some(t) = tuner.last_trial() {
                assert_eq!(t.threads, threads);
                return (threads, step);
            }
            now += Duration::from_secs_f64(cost(threads));
        }
        panic!("no decision in 10,000 steps");
    }

    /// The faster choice wins, by the per-step time it was timed at; a tie (within the
    /// margin) keeps one thread; the trial takes its stated number of steps.
    #[test]
    fn keeps_the_faster_choice_and_one_thread_on_a_tie() {
        let (threads, steps) = settle(|t| if t == 2 { 18e-6 } else { 28e-6 });
        assert_eq!(threads, 2);
        assert_eq!(steps, 2 * ROUNDS * WINDOW);
        assert_eq!(settle(|t| if t == 2 { 30e-6 } else { 28e-6 }).0, 1);
        assert_eq!(settle(|t| if t == 2 { 27e-6 } else { 28e-6 }).0, 1, "within the margin");
        let mut tuner = Tuner::new(2);
        let mut now = Instant::now();
        while tuner.last_trial().is_none() {
            let t = tuner.tick(now);
            now += Duration::from_micros(if t == 2 { 10 } else { 20 });
        }
        let trial = tuner.last_trial().unwrap();
        assert_eq!(trial.per_step, [(1, 20e-6), (2, 10e-6)], "medians of the timed steps");
    }

    /// A step that writes output (a slow outlier in every window) does not move the median.
    #[test]
    fn outliers_do_not_decide() {
        let mut n = 0;
        let (threads, _) = settle(|t| {
            n += 1;
            let outlier = if n % 7 == 0 && t == 2 { 1e-3 } else { 0.0 };
            outlier + if t == 2 { 15e-6 } else { 25e-6 }
        });
        assert_eq!(threads, 2);
    }

    /// After the gap the tuner tries again and follows a machine that has become busy.
    #[test]
    fn a_later_trial_follows_the_machine() {
        let mut tuner = Tuner::new(2);
        let mut now = Instant::now();
        let mut busy = false;
        let mut choices = Vec::new();
        for _ in 0..2_000_000 {
            let t = tuner.tick(now);
            if let Some(trial) = tuner.last_trial() {
                if choices.last() != Some(&trial.threads) {
                    choices.push(trial.threads);
                    busy = true;
                }
            }
            let fast_two = !busy;
            now += Duration::from_micros(if (t == 2) == fast_two { 10 } else { 20 });
            if choices.len() == 2 {
                break;
            }
        }
        assert_eq!(choices, [2, 1]);
    }
}
