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

/// The library pipeline's [`Report`](clamber::learn::pipeline::Report) on the command line: lines on standard
/// output, a spinner for each long step.
#[derive(Default)]
pub struct Lines {
    spinner: Option<ProgressBar>,
}

impl clamber::learn::pipeline::Report for Lines {
    fn say(&mut self, line: &str) {
        crate::say!("{line}");
    }
    fn begin(&mut self, what: &str) {
        self.spinner = Some(spinner(what));
    }
    fn end(&mut self) {
        if let Some(s) = self.spinner.take() {
            s.finish_and_clear();
        }
    }
}

/// A bar for a labelling run: its position the records labelled, its length the records expected.
pub fn labelling() -> ProgressBar {
    bar(0, "labelling")
}

/// Runs `work` while the spinner `spin` (of `what`) shows how far the run has climbed: the height of its best
/// partial climb, its motions and the round, refreshed every 50 ms. The watcher wakes as soon as `work`
/// returns (it waits on a channel that `work`'s end closes), so a run of a few milliseconds is not held up
/// for the rest of a refresh period.
pub fn watch_climb<T>(
    spin: &ProgressBar,
    what: &str,
    climbed: &clamber::prm::ClimbProgress,
    work: impl FnOnce() -> T,
) -> T {
    let (done, finished) = std::sync::mpsc::channel::<()>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            let period = std::time::Duration::from_millis(50);
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(period) {
                if let Some(h) = climbed.height() {
                    let round = climbed.round();
                    let round = if round > 0 { format!(", round {}", round + 1) } else { String::new() };
                    spin.set_message(format!("{what}: climbed to {h:.2} m ({} motions){round}", climbed.motions()));
                }
            }
        });
        let out = work();
        drop(done);
        out
    })
}
