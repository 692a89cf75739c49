//! Format 6: the model as a safetensors file that any safetensors reader opens.
//!
//! The file is a plain [safetensors](https://github.com/huggingface/safetensors) file: an
//! 8-byte little-endian header length, a JSON header, then the tensors' bytes. Its
//! `__metadata__` has one entry, `placekit`, a JSON document:
//!
//! ```json
//! {"checksum": "fnv1a64:…", "format": "placekit-model", "model": {…},
//!  "placekit_version": "0.1.0", "version": 9}
//! ```
//!
//! `model` is the model's serde tree ([`super::document_writer`]): parameters and small
//! tables inline, every array of at least 64 numbers a reference
//! `{"$tensor": name, "dtype": "F32", "shape": [n]}` to the tensor of that name (its path in
//! the document). The checksum (FNV-1a 64) covers the document without its `checksum` entry,
//! as compact JSON with sorted keys, followed by the tensors' bytes; with the dtype and shape
//! of each reference, which the reader checks against the tensor table, it covers the file.
//!
//! The writer always puts `__metadata__` first with `placekit` its only key, so every file
//! begins, after its 8 length bytes, with [`HEADER_START`]: the format's magic.

use std::collections::HashMap;

use serde_json::{Map, Value};

use super::document_reader::{from_document, TensorData, Tensors};
use super::document_writer::{to_document, Tensor};
use super::Fnv1a64;
use super::Load;
use crate::pipeline::Model;

/// The version this build writes: the newest of this layout it reads.
pub const VERSION: u32 = 9;
/// The first version of this layout: files from it to [`VERSION`] are read (a field added
/// since takes its serde default).
pub const FIRST_VERSION: u32 = 6;
/// The value of the document's `format` entry.
pub const FORMAT: &str = "placekit-model";
/// What every format-6 file holds right after its 8 length bytes.
pub const HEADER_START: &[u8] = br#"{"__metadata__":{"placekit":""#;

/// Why a file could not be read.
pub(super) struct Refusal(pub String);

fn refuse<T>(message: impl Into<String>) -> Result<T, Refusal> {
    Err(Refusal(message.into()))
}

/// Whether `bytes` begin as a format-6 file does (or as a beginning cut short would).
pub fn looks_like(bytes: &[u8]) -> bool {
    match bytes.get(8..) {
        Some(rest) if !rest.is_empty() => {
            let n = rest.len().min(HEADER_START.len());
            rest[..n] == HEADER_START[..n]
        }
        _ => false,
    }
}

/// The checksum of a document (without its `checksum` entry) and the tensor data, in parts.
fn checksum<'d>(document: &Map<String, Value>, data: impl IntoIterator<Item = &'d [u8]>) -> String {
    let text = serde_json::to_string(document).unwrap_or_default();
    let mut sum = Fnv1a64::default();
    sum.update(text.as_bytes());
    for part in data {
        sum.update(part);
    }
    format!("fnv1a64:{:016x}", sum.finish())
}

/// Encodes `model` as a format-6 file.
pub fn to_bytes(model: &Model) -> Result<Vec<u8>, String> {
    let (document, tensors) =
        to_document(model).map_err(|e| format!("cannot encode model: {e}"))?;
    assemble(document, &tensors, VERSION)
}

/// The file of a model document and its tensors, as format `version`.
pub(super) fn assemble(
    model: Value,
    tensors: &[(String, Tensor)],
    version: u32,
) -> Result<Vec<u8>, String> {
    // The order safetensors lays the tensors out in: by alignment (largest first), then name.
    let mut order: Vec<&(String, Tensor)> = tensors.iter().collect();
    order.sort_by(|(a, x), (b, y)| y.dtype.cmp(&x.dtype).then(a.cmp(b)));
    let mut doc = Map::new();
    doc.insert("format".into(), Value::from(FORMAT));
    doc.insert("model".into(), model);
    doc.insert(
        "placekit_version".into(),
        Value::from(env!("CARGO_PKG_VERSION")),
    );
    doc.insert("version".into(), Value::from(version));
    let sum = checksum(&doc, order.iter().map(|(_, t)| t.bytes.as_slice()));
    doc.insert("checksum".into(), Value::from(sum));
    let text = serde_json::to_string(&doc).map_err(|e| format!("cannot encode model: {e}"))?;
    let metadata = HashMap::from([("placekit".to_string(), text)]);
    let bytes = safetensors::serialize(order.iter().map(|(n, t)| (n, t)), Some(metadata))
        .map_err(|e| format!("cannot encode model: {e}"))?;
    debug_assert!(bytes[8..].starts_with(HEADER_START));
    Ok(bytes)
}

/// The document of a format-6 file, its tensors and their bytes, after every check but the
/// model's own.
struct Parsed<'a> {
    document: Map<String, Value>,
    tensors: Tensors<'a>,
    /// The checksum the file states, and the tensor bytes it covers with the document.
    said: Option<String>,
    data: &'a [u8],
}

impl Parsed<'_> {
    /// Whether the stated checksum is that of the document and the tensor bytes.
    fn checksum_holds(&self) -> bool {
        self.said.as_deref() == Some(checksum(&self.document, [self.data]).as_str())
    }
}

fn parse(bytes: &[u8]) -> Result<Parsed<'_>, Refusal> {
    use safetensors::SafeTensorError as E;
    let (header_len, file) = match safetensors::SafeTensors::read_metadata(bytes) {
        Ok(parsed) => parsed,
        Err(E::HeaderTooSmall | E::InvalidHeaderLength) => {
            return refuse(format!(
                "truncated model file: {} bytes, shorter than its header says",
                bytes.len()
            ))
        }
        Err(E::MetadataIncompleteBuffer) => {
            return refuse(format!(
                "truncated or corrupt model file: {} bytes do not match the tensor table",
                bytes.len()
            ))
        }
        Err(e) => return refuse(format!("corrupt model file: {e}")),
    };
    // `read_metadata` checked that the tensors' offsets fit the bytes after the header.
    let data = &bytes[8 + header_len..];
    let Some(text) = file.metadata().as_ref().and_then(|m| m.get("placekit")) else {
        return refuse("a safetensors file, but not a placekit model (no placekit metadata)");
    };
    let mut document = match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(map)) => map,
        Ok(_) => return refuse("corrupt model file: the placekit metadata is not an object"),
        Err(e) => return refuse(format!("corrupt model file: placekit metadata: {e}")),
    };
    if document.get("format").and_then(Value::as_str) != Some(FORMAT) {
        return refuse("a safetensors file, but not a placekit model (wrong format entry)");
    }
    let version = document
        .get("version")
        .and_then(Value::as_u64)
        .ok_or_else(|| Refusal("corrupt model file: no format version".into()))?;
    if version > VERSION as u64 {
        return refuse(format!(
            "model format version {version} was written by a newer placekit; this build reads versions up to {VERSION}"
        ));
    }
    if version < FIRST_VERSION as u64 {
        return refuse(format!(
            "corrupt model file: format version {version} is not a safetensors layout (formats before {FIRST_VERSION} are PLACEKIT envelopes)"
        ));
    }
    let said = document
        .remove("checksum")
        .and_then(|v| v.as_str().map(str::to_string));
    let tensors: Tensors<'_> = file
        .tensors()
        .into_iter()
        .map(|(name, info)| {
            let (start, end) = info.data_offsets;
            let tensor = TensorData {
                dtype: info.dtype,
                shape: info.shape.clone(),
                bytes: &data[start..end],
            };
            (name, tensor)
        })
        .collect();
    Ok(Parsed {
        document,
        tensors,
        said,
        data,
    })
}

/// The format version of a format-6 file (`None` if the bytes are not one).
pub fn version(bytes: &[u8]) -> Option<u32> {
    let file = safetensors::SafeTensors::read_metadata(bytes).ok()?.1;
    let text = file.metadata().as_ref()?.get("placekit")?;
    let doc: Value = serde_json::from_str(text).ok()?;
    doc.get("version")?.as_u64()?.try_into().ok()
}

/// Decodes a format-6 file; with [`Load::Unverified`] (for fuzzing the decoder), a damaged
/// document is decoded rather than refused.
///
/// The checksum (FNV-1a, a byte at a time: about 0.6 GB/s) is computed on a second thread
/// while this one decodes the model; a mismatch is reported before any decoding error, as if
/// the checksum had been checked first.
/// With [`Load::Prepared`] the decoding thread also prepares the model for prediction.
pub(super) fn from_bytes(bytes: &[u8], load: Load) -> Result<Model, Refusal> {
    let parsed = parse(bytes)?;
    if load == Load::Unverified {
        return decode(&parsed);
    }
    let (holds, model) = std::thread::scope(|s| {
        let sum = s.spawn(|| parsed.checksum_holds());
        let model = decode(&parsed);
        if let (Ok(m), Load::Prepared) = (&model, load) {
            m.prepare();
        }
        // The checksum thread cannot panic; were it to, the file counts as damaged.
        (sum.join().unwrap_or(false), model)
    });
    if !holds {
        return refuse("corrupt model file: checksum mismatch");
    }
    model
}

/// The model of a parsed file, validated.
fn decode(parsed: &Parsed<'_>) -> Result<Model, Refusal> {
    let model = parsed
        .document
        .get("model")
        .ok_or_else(|| Refusal("corrupt model file: no model in the document".into()))?;
    let model: Model = from_document(model, &parsed.tensors)
        .map_err(|e| Refusal(format!("corrupt model document: {e}")))?;
    model
        .validate()
        .map_err(|e| Refusal(format!("inconsistent model: {e}")))?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file_with_document(text: &str) -> Vec<u8> {
        let metadata = HashMap::from([("placekit".to_string(), text.to_string())]);
        safetensors::serialize(std::iter::empty::<(&str, &Tensor)>(), Some(metadata)).unwrap()
    }

    #[test]
    fn a_document_nested_a_million_levels_deep_is_an_error_not_a_stack_overflow() {
        let deep = format!(
            r#"{{"format":"placekit-model","version":6,"model":{}{}}}"#,
            "[".repeat(1_000_000),
            "]".repeat(1_000_000)
        );
        let bytes = file_with_document(&deep);
        assert!(looks_like(&bytes));
        let Err(Refusal(message)) = from_bytes(&bytes, Load::Unverified) else {
            panic!("read a nested document");
        };
        assert!(message.contains("recursion limit"), "{message}");
    }

    #[test]
    fn documents_without_a_model_or_a_version_are_refused() {
        for (text, says) in [
            (r#"{"format":"placekit-model","version":6}"#, "no model"),
            (r#"{"format":"placekit-model"}"#, "no format version"),
            (
                r#"{"format":"placekit-model","version":3,"model":{}}"#,
                "not a safetensors layout",
            ),
            (
                r#"{"format":"other","version":6,"model":{}}"#,
                "wrong format entry",
            ),
            (r#"[1,2]"#, "not an object"),
            (r#"{"format":"#, "placekit metadata"),
        ] {
            let Err(Refusal(message)) = from_bytes(&file_with_document(text), Load::Unverified)
            else {
                panic!("read {text}");
            };
            assert!(message.contains(says), "{text}: {message}");
        }
    }
}
