//! The error type shared by placekit's library crates.
//!
//! Every variant that concerns a file carries its path, so that a message printed by the CLI
//! names the file and the problem. Library code never panics on user input: parameters, files
//! and models that are wrong come back as one of these.

use std::fmt;
use std::path::PathBuf;

/// Result alias used throughout placekit.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in placekit's library crates.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An operating-system error while reading or writing `path`.
    #[error("{path}: {error}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error (already part of the message, so not chained as a source).
        error: std::io::Error,
    },
    /// An image file that could not be decoded.
    #[error("{path}: cannot decode image: {message}")]
    Decode {
        /// The image file.
        path: PathBuf,
        /// What the decoder said.
        message: String,
    },
    /// An image larger than the configured pixel limit (refused before allocating it).
    #[error(
        "{path}: image is {width}x{height} = {pixels} pixels, over the limit of {limit} pixels"
    )]
    ImageTooLarge {
        /// The image file.
        path: PathBuf,
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// width * height.
        pixels: u64,
        /// The configured limit.
        limit: u64,
    },
    /// A parameter outside its valid range.
    #[error("invalid parameter `{name}`: {message}")]
    InvalidParameter {
        /// The parameter's name, as the CLI flag or builder setter spells it.
        name: &'static str,
        /// What is wrong and what would be right.
        message: String,
    },
    /// Input data that cannot be used (too few samples, a class without examples, NaN, ...).
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// A dataset file or folder whose content does not follow its format.
    #[error("{path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Dataset {
        /// The file or folder.
        path: PathBuf,
        /// 1-based line number, when the problem is on one line.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A model file that cannot be loaded or saved.
    #[error("{path}: {message}")]
    Model {
        /// The model file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An output path that cannot be used (checked before the work starts, so that hours of
    /// training are not lost to a typo in `--out`).
    #[error("{path}: cannot write the output here: {message}")]
    Output {
        /// The output path as given.
        path: PathBuf,
        /// Why not.
        message: String,
    },
    /// Options that do not combine, or a needed one missing (`--protocol needs --data`): how a
    /// run was asked for, found before any work (the CLI's exit code 2).
    #[error("{0}")]
    Usage(String),
    /// A plot that could not be drawn.
    #[error("{path}: cannot draw plot: {message}")]
    Plot {
        /// The output file.
        path: PathBuf,
        /// What the plotting backend said.
        message: String,
    },
}

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            error: source,
        }
    }

    /// A dataset error at a given (1-based) line. A message that quotes a very long line or
    /// field is cut to its first [`MAX_MESSAGE_CHARS`] characters and its size: an error
    /// names the problem, it does not echo 400 KB of the file back (issue 29).
    pub fn dataset(
        path: impl Into<PathBuf>,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Error::Dataset {
            path: path.into(),
            line,
            message: cut_message(message.into()),
        }
    }

    /// A usage error: options that do not combine.
    pub fn usage(message: impl Into<String>) -> Self {
        Error::Usage(message.into())
    }

    /// An invalid-parameter error.
    pub fn param(name: &'static str, message: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name,
            message: message.into(),
        }
    }

    /// This error, said of `what` (a file, a fold): its message prefixed by `what`, as
    /// invalid data. A parameter or usage error passes through unchanged, so that it keeps its
    /// kind and its exit code (2): a bad `--resolution` is not the log's fault (it used to
    /// read `invalid data: LOG: invalid parameter ...` and exit 1; issue 29).
    pub fn about(self, what: &str) -> Self {
        match self {
            e @ (Error::InvalidParameter { .. } | Error::Usage(_)) => e,
            Error::InvalidData(m) => Error::InvalidData(format!("{what}: {m}")),
            e => Error::InvalidData(format!("{what}: {e}")),
        }
    }
}

/// The most characters of a dataset error's message.
pub const MAX_MESSAGE_CHARS: usize = 300;

/// `message`, or its first [`MAX_MESSAGE_CHARS`] characters and how long it was (what
/// [`Error::dataset`] keeps, and what a lenient reader reports of a skipped line).
pub fn cut_message(message: String) -> String {
    match message.char_indices().nth(MAX_MESSAGE_CHARS) {
        None => message,
        Some((cut, _)) => format!(
            "{}... (cut: the message is {} bytes)",
            &message[..cut],
            message.len()
        ),
    }
}

/// Checks a count given by a user or read from a file (trials, splits: each costs a training
/// run): `1..=max`, else an invalid-parameter error named `name`, saying `zero` for 0 and
/// `N name; use 1..=max (hint)` above the bound.
pub fn check_count(name: &'static str, n: usize, max: usize, zero: &str, hint: &str) -> Result<()> {
    if n == 0 {
        return Err(Error::param(name, zero));
    }
    if n > max {
        return Err(Error::param(
            name,
            format!("{n} {name}; use 1..={max} ({hint})"),
        ));
    }
    Ok(())
}

/// A string that is not a value of the choice it was given for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// The string as given.
    pub given: String,
    /// What would have been accepted.
    pub expected: String,
}

impl ParseError {
    /// `given` is not one of `expected`.
    pub fn new(given: &str, expected: impl Into<String>) -> Self {
        ParseError {
            given: given.to_string(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: expected {}", self.given, self.expected)
    }
}

impl std::error::Error for ParseError {}

#[cfg(test)]
mod message_tests {
    use super::*;

    #[test]
    fn long_dataset_messages_are_cut_and_say_their_size() {
        let short = Error::dataset("f.log", Some(3), "a range `x` is not a number").to_string();
        assert!(short.ends_with("a range `x` is not a number"), "{short}");
        let garbage = "é".repeat(200_000);
        let e = Error::dataset("f.log", Some(3), format!("a range `{garbage}`")).to_string();
        assert!(e.len() < 1000, "{} bytes", e.len());
        assert!(e.contains("(cut: the message is 400010 bytes)"), "{e}");
    }

    #[test]
    fn a_parameter_error_said_of_a_file_stays_a_parameter_error() {
        let p = Error::param("resolution", "0: metres per cell, > 0").about("run.log");
        assert!(
            matches!(
                p,
                Error::InvalidParameter {
                    name: "resolution",
                    ..
                }
            ),
            "{p:?}"
        );
        let u = Error::usage("no").about("run.log");
        assert!(matches!(u, Error::Usage(_)), "{u:?}");
        let d = Error::InvalidData("a map of no cells".into()).about("run.log");
        assert_eq!(d.to_string(), "invalid data: run.log: a map of no cells");
    }
}
