//! Where the real data lives, for tests that need it.
//!
//! `../shared/data` beside the checkout (or `PLACEKIT_DATA`). When it is missing, a test fails
//! with a clear message if `CI` is set, and otherwise says loudly that it is skipped.

use std::path::PathBuf;

/// The real-data folder, or `None` (after printing why) when it is absent outside CI.
#[allow(clippy::panic)]
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PLACEKIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    if dir.join("README.md").is_file() {
        return Some(dir);
    }
    let msg = format!(
        "real data not found at {} (set PLACEKIT_DATA or put ../shared/data beside the checkout)",
        dir.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this test cannot be skipped");
    }
    eprintln!("SKIPPED: {msg}");
    None
}
