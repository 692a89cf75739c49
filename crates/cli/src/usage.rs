//! Usage errors: an invalid argument or combination of flags found by the CLI itself (exit
//! code 2, as clap's own and the library's), the library's [`Usage`](placekit::core::Error::Usage).

/// A usage error as an `anyhow::Error`.
pub(crate) fn usage(msg: impl Into<String>) -> anyhow::Error {
    placekit::core::Error::usage(msg).into()
}
