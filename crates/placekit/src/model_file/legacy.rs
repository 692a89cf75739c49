//! Formats 2 to 5: a postcard payload inside placekit's own envelope.
//!
//! Layout (little-endian):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `PLACEKIT` |
//! | 4 | format version (`u32`) |
//! | 8 | payload length (`u64`) |
//! | 8 | FNV-1a 64 checksum of the payload |
//! | n | payload: the [`Model`] in postcard (serde) encoding |
//!
//! Versions: 1 (naive Bayes models only) is refused with a message to retrain; 2 (SVMs
//! before power-normalised features) is read through its old layout (`format2`) and
//! converted; 3 (camera models before the laser ones) is read as it is, since format 4 only
//! appended enum variants (the laser descriptor, the boosted classifier), which leaves the
//! postcard encoding of every format-3 model unchanged; 4 (models before their training
//! configuration was recorded) is read as it is plus the one byte of "no configuration": the
//! configuration is the payload's last field, so a format-4 payload is a format-5 one cut
//! before it; 5 is the last postcard format. postcard is not self-describing, so these
//! readers hold only while the model types keep their format-5 layout (the fixture tests
//! `tests/format3_fixture.rs` and `tests/format5_fixture.rs` would fail first).

use super::fnv1a64;
use crate::format2::ModelV2;
use crate::pipeline::Model;

/// The envelope's first eight bytes.
pub const MAGIC: &[u8; 8] = b"PLACEKIT";
/// The last version in this layout.
pub const LAST_VERSION: u32 = 5;
const HEADER: usize = 8 + 4 + 8 + 8;

/// The header for `payload` in format `version`, then the payload (for tests and fuzz seeds
/// of the old formats).
#[doc(hidden)]
pub fn envelope(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// A model in format 5 (for tests of the old reader).
#[doc(hidden)]
pub fn to_bytes_v5(model: &Model) -> Result<Vec<u8>, String> {
    let payload = placekit_core::postcard_layout::within(|| postcard::to_stdvec(model))
        .map_err(|e| format!("cannot encode model: {e}"))?;
    Ok(envelope(LAST_VERSION, &payload))
}

/// The format version in an envelope's header (`None` if the bytes are not one).
pub fn version(bytes: &[u8]) -> Option<u32> {
    if bytes.len() < HEADER || &bytes[..MAGIC.len()] != MAGIC {
        return None;
    }
    Some(u32::from_le_bytes(bytes[8..12].try_into().ok()?))
}

/// Decodes an envelope whose magic was checked; the error is the message to show.
pub(super) fn from_bytes(bytes: &[u8]) -> Result<Model, String> {
    if bytes.len() < HEADER {
        return Err(format!(
            "truncated model file: {} bytes, shorter than the {HEADER}-byte header",
            bytes.len()
        ));
    }
    let word = |at: usize, n: usize| -> u64 {
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(&bytes[at..at + n]);
        u64::from_le_bytes(b)
    };
    let version = word(8, 4) as u32;
    if version > LAST_VERSION {
        return Err(format!(
            "model format version {version} in a PLACEKIT envelope: this build writes format {} as safetensors, so the file is damaged or from another placekit line",
            super::FORMAT_VERSION
        ));
    }
    if version == 0 {
        return Err("model format version 0 is not a valid version".into());
    }
    if version < 2 {
        return Err(format!(
            "model format version {version} was written by an older placekit (before SVMs); retrain the model with this build (format {})",
            super::FORMAT_VERSION
        ));
    }
    let len = word(12, 8);
    let payload = &bytes[HEADER..];
    if (payload.len() as u64) < len {
        return Err(format!(
            "truncated model file: payload has {} of {len} bytes",
            payload.len()
        ));
    }
    if (payload.len() as u64) > len {
        return Err(format!(
            "corrupt model file: {} bytes after the payload",
            payload.len() as u64 - len
        ));
    }
    if fnv1a64(payload) != word(20, 8) {
        return Err("corrupt model file: checksum mismatch".into());
    }
    // Structs that gained fields since read their format-5 layout (postcard has no names).
    let decoded = placekit_core::postcard_layout::within(|| {
        if version == 2 {
            postcard::from_bytes::<ModelV2>(payload)
                .map_err(|e| format!("corrupt model payload: {e}"))?
                .try_into()
                .map_err(|e| format!("inconsistent model: {e}"))
        } else if version < 5 {
            // `Provenance::config`, the last field, as `None`.
            let mut extended = Vec::with_capacity(payload.len() + 1);
            extended.extend_from_slice(payload);
            extended.push(0);
            postcard::from_bytes::<Model>(&extended)
                .map_err(|e| format!("corrupt model payload: {e}"))
        } else {
            postcard::from_bytes::<Model>(payload)
                .map_err(|e| format!("corrupt model payload: {e}"))
        }
    });
    let model: Model = decoded?;
    model
        .validate()
        .map_err(|e| format!("inconsistent model: {e}"))?;
    Ok(model)
}
