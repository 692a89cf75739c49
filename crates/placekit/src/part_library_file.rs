//! The part library file that `placekit learn-parts` writes and `--parts FILE` reads: the
//! learned sHoP hierarchy (Uršič et al. 2013) as JSON, `{"format": "placekit-part-library",
//! "version": 1, "library": ...}`, written atomically.

use std::path::Path;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};
use placekit_laser::shop::PartLibrary;

/// The `format` field.
pub const FORMAT: &str = "placekit-part-library";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;

/// Reads and validates a part library file.
pub fn read(path: &Path) -> Result<PartLibrary> {
    let bad = |message: String| Error::Model {
        path: path.to_path_buf(),
        message,
    };
    let text = placekit_core::bounded_read::read_text(path, placekit_core::bounded_read::DOCUMENT)?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not a part library (JSON): {e}")))?;
    if v["format"] != FORMAT {
        return Err(bad("not a placekit part library".into()));
    }
    let version = v["version"].as_u64().unwrap_or(0);
    if version != VERSION as u64 {
        return Err(bad(format!(
            "part library version {version}; this build reads version {VERSION}"
        )));
    }
    let library: PartLibrary = serde_json::from_value(v["library"].clone())
        .map_err(|e| bad(format!("corrupt part library: {e}")))?;
    library
        .validate()
        .map_err(|e| bad(format!("inconsistent part library: {e}")))?;
    Ok(library)
}

/// Writes a part library file (to a temporary name, then renamed).
pub fn write(path: &Path, library: &PartLibrary) -> Result<()> {
    let v = serde_json::json!({
        "format": FORMAT,
        "version": VERSION,
        "library": library,
    });
    let text = serde_json::to_string(&v)
        .map_err(|e| Error::InvalidData(format!("cannot encode the part library: {e}")))?;
    write_atomic(path, text.as_bytes())
}
