//! Ctrl-C and SIGTERM for the commands that run: the first one raises the run's stop flag
//! (the run finishes its step, writes a checkpoint and an `interrupted` summary, and exits
//! 130 or 143). A second one exits at once with the same status once that checkpoint is in
//! place; before (the step still running, or the checkpoint being written: its rename is what
//! keeps the folder resumable) it only repeats the first, and the run stops right after the
//! checkpoint. A third exits at once whatever is being written (a process that does not stop
//! can always be ended from the keyboard).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use cheerios::io::atomic::writing;
use cheerios::io::checkpoint::stop_saved;
use cheerios::io::StopFlag;
use signal_hook::consts::{SIGINT, SIGTERM};

/// Handles SIGXFSZ (a write past `ulimit -f`) with a handler that does nothing, so that the
/// write fails with EFBIG and is reported naming the file, as a full disk is, instead of the
/// signal killing the process with a core dump and torn files.
pub fn catch_file_size_signal() {
    let seen = Arc::new(AtomicBool::new(false));
    if let Err(e) = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, seen) {
        eprintln!("warning: cannot handle SIGXFSZ ({e}): a file size limit will kill the program");
    }
}

/// Installs the handlers and returns the flag they raise. Failing to install them (which does
/// not happen on Linux) leaves the default behaviour, said once on stderr.
pub fn install() -> StopFlag {
    let stop = StopFlag::new();
    let seen = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        let (seen, flag) = (seen.clone(), stop.0.clone());
        let handler = move || {
            // Async-signal-safe: atomics and _exit only.
            let count = seen.fetch_add(1, Ordering::SeqCst) + 1;
            if count >= 3 || (count == 2 && stop_saved() && !writing()) {
                signal_hook::low_level::exit(128 + signal);
            }
            flag.store(signal as usize, Ordering::SeqCst);
        };
        // SAFETY: the handler only touches atomics and calls `_exit`, both async-signal-safe.
        let installed = unsafe { signal_hook::low_level::register(signal, handler) };
        if let Err(e) = installed {
            eprintln!(
                "warning: cannot handle signal {signal} ({e}): it will stop the run without a checkpoint"
            );
        }
    }
    stop
}
