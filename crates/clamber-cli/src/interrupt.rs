//! Ctrl-C (SIGINT) and SIGTERM: work that can stop cleanly asks for it with [`arm`]; a first signal then
//! asks that work to stop (it keeps what it finished), a second one, or one outside such work, ends the
//! program at once with exit code 130, as the shell's default would.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
static ARMED: AtomicBool = AtomicBool::new(false);

fn flag() -> &'static Arc<AtomicBool> {
    FLAG.get_or_init(|| {
        let f = Arc::new(AtomicBool::new(false));
        let handler_flag = f.clone();
        // If no handler can be installed, signals keep their default action (the program ends).
        let _ = ctrlc::set_handler(move || {
            if !ARMED.load(Ordering::SeqCst) || handler_flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
        f
    })
}

/// The flag that the next signal raises, cleared; until [`disarm`], a signal stops the work instead of the
/// program.
pub fn arm() -> Arc<AtomicBool> {
    let f = flag().clone();
    f.store(false, Ordering::SeqCst);
    ARMED.store(true, Ordering::SeqCst);
    f
}

/// Signals end the program again.
pub fn disarm() {
    ARMED.store(false, Ordering::SeqCst);
}
