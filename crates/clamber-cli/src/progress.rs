//! Progress bars for work that takes longer than a second (hidden when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `len` items.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} (eta {eta})")
            .expect("valid template"),
    );
    b.set_message(what.to_owned());
    b
}

/// A spinner with the elapsed time, for work whose length is unknown (a search, a training run). Like the
/// bars, it draws only when standard error is a terminal.
pub fn spinner(what: &str) -> ProgressBar {
    let b = ProgressBar::new_spinner();
    b.set_style(ProgressStyle::with_template("{spinner} {msg} [{elapsed_precise}]").expect("valid template"));
    b.set_message(what.to_owned());
    b.enable_steady_tick(std::time::Duration::from_millis(120));
    b
}
