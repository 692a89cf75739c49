//! How results are printed: frame lines (CSV or JSON lines), notes, everything on stdout.
//!
//! Everything goes to stdout through [`out!`] / [`outln!`], which return a write error instead of
//! panicking as `print!` does: a closed pipe (`placekit eval ... | head -1`) then ends the command
//! quietly (see `main`).

/// `print!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        write!(o, $($arg)*)?;
        o.flush()?;
    }};
}

/// `eprintln!` that never panics: with stderr closed, full or piped into a reader that
/// exited, the message is lost but the command goes on and keeps its exit code (issue 29,
/// class 2). Every message of the CLI to stderr goes through it.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

/// `println!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! outln {
    () => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        writeln!(o)?;
        o.flush()?;
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        writeln!(o, $($arg)*)?;
        o.flush()?;
    }};
}

use std::io::Write;

use anyhow::Result;
use placekit::core::ClassSet;

pub use placekit::frame_lines::{csv_field, FrameFormat, FrameWriter};

/// Standard output, buffered, whose errors say they are standard output's: a full disk under
/// `> file` reads `stdout: No space left on device`, not a bare OS message (issue 29). The
/// error keeps its kind, so a closed pipe still ends the command quietly. Every write of the
/// CLI to stdout goes through it (`out!`, `outln!`, [`frame_writer`], `describe`).
pub struct Stdout(std::io::BufWriter<std::io::StdoutLock<'static>>);

/// Standard output for one command's results (flushed when dropped, or by `flush`).
pub fn stdout() -> Stdout {
    Stdout(std::io::BufWriter::new(std::io::stdout().lock()))
}

fn named(e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("stdout: {e}"))
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf).map_err(named)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush().map_err(named)
    }
}

impl Drop for Stdout {
    fn drop(&mut self) {
        // An error here was (or will be) reported by the write or flush that met it.
        let _ = self.0.flush();
    }
}

/// A writer of `classify`'s lines to standard output, buffered.
pub fn frame_writer(format: FrameFormat, classes: ClassSet) -> Result<FrameWriter<Stdout>> {
    Ok(FrameWriter::new(stdout(), format, classes)?)
}
