//! Running the `placekit` binary from the CLI tests.

#![allow(dead_code, clippy::expect_used)]

use std::process::{Command, Output};

/// Runs `placekit` with `args` and collects its output.
pub fn placekit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(args)
        .output()
        .expect("the placekit binary runs")
}

/// Bytes of an output stream as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}
