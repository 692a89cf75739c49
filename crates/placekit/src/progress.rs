//! Progress reporting for long library calls, without tying the library to a terminal.
//!
//! The CLI implements [`Progress`] with progress bars (and prints its notes on stderr); library users pass [`NoProgress`] or
//! their own logger. Calls may come from several threads at once.

/// Receives progress from long-running calls.
pub trait Progress: Sync {
    /// A new stage of `total` steps begins (e.g. "describing images", 1500).
    fn stage(&self, name: &str, total: usize);
    /// `n` more steps of the current stage are done.
    fn advance(&self, n: usize);
    /// The current stage is over (a bar is cleared before results are printed).
    fn finish(&self) {}
    /// Something the user should know while the work goes on (a memory budget exceeded,
    /// lines skipped by `--lenient`); the CLI prints it on stderr, `placekit: {message}`.
    fn note(&self, message: &str) {
        let _ = message;
    }
}

/// Ignores all progress.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _: &str, _: usize) {}
    fn advance(&self, _: usize) {}
}

/// Notes the first 10 of `notes`, then how many more there are (`... and N more{what}`).
pub fn note_all<T: std::fmt::Display>(
    progress: &dyn Progress,
    notes: impl IntoIterator<Item = T>,
    what: &str,
) {
    let mut n = 0;
    for note in notes {
        if n < 10 {
            progress.note(&note.to_string());
        }
        n += 1;
    }
    if n > 10 {
        progress.note(&format!("... and {} more{what}", n - 10));
    }
}
