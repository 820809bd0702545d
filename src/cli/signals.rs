//! Ctrl-C and SIGTERM for the commands that run: the first one raises the run's stop flag
//! (the run finishes its step, writes a checkpoint and an `interrupted` summary, and exits
//! 130 or 143); a second one exits at once with the same status.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use cheerios::io::StopFlag;
use signal_hook::consts::{SIGINT, SIGTERM};

/// Installs the handlers and returns the flag they raise. Failing to install them (which does
/// not happen on Linux) leaves the default behaviour, said once on stderr.
pub fn install() -> StopFlag {
    let stop = StopFlag::new();
    let asked = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // Order matters: the conditional exit sees `asked` as the previous signal left it.
        let installed = signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, asked.clone())
            .and_then(|_| signal_hook::flag::register(signal, asked.clone()))
            .and_then(|_| signal_hook::flag::register_usize(signal, stop.0.clone(), signal as usize));
        if let Err(e) = installed {
            eprintln!(
                "warning: cannot handle signal {signal} ({e}): it will stop the run without a checkpoint"
            );
        }
    }
    stop
}
