//! SIGINT, SIGTERM and SIGHUP alike: a command that can finish what it has written (a
//! recording) is asked to, once; otherwise, or on a second signal, every temporary file is
//! removed and the process exits with 130. Either way no `.partial` file survives.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

static SIGNALS: AtomicU32 = AtomicU32::new(0);
static FINISHING: AtomicBool = AtomicBool::new(false);

/// Installs the one handler for the three signals (ctrlc's `termination` feature).
pub fn install() {
    // Without a handler (one is already set, in a test harness) signals end the process as usual.
    let _ = ctrlc::set_handler(on_signal);
}

fn on_signal() {
    let n = SIGNALS.fetch_add(1, Ordering::SeqCst) + 1;
    if n == 1 && FINISHING.load(Ordering::SeqCst) {
        eprintln!("\nstopping: finishing the output written so far (signal again to abort)");
        return;
    }
    emberpath::io::remove_pending_files();
    eprintln!("\ninterrupted: unfinished output files removed");
    std::process::exit(130);
}

/// Whether a signal came.
pub fn interrupted() -> bool {
    SIGNALS.load(Ordering::SeqCst) > 0
}

/// While alive, the first signal only sets [`interrupted`], for the caller to finish and stop.
pub struct Finishing(());

impl Finishing {
    pub fn start() -> Self {
        FINISHING.store(true, Ordering::SeqCst);
        Finishing(())
    }
}

impl Drop for Finishing {
    fn drop(&mut self) {
        FINISHING.store(false, Ordering::SeqCst);
    }
}
