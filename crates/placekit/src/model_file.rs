//! The model file: the whole trained pipeline in one versioned, checksummed file.
//!
//! Layout (little-endian):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `PLACEKIT` |
//! | 4 | format version (`u32`), currently [`FORMAT_VERSION`] |
//! | 8 | payload length (`u64`) |
//! | 8 | FNV-1a 64 checksum of the payload |
//! | n | payload: the [`Model`] in postcard (serde) encoding |
//!
//! Saving writes a temporary file and renames it. Loading refuses, each with its own message
//! naming the file: a file too short for the header or its payload (truncated), a wrong magic
//! (not a placekit model), a newer format version, a checksum mismatch (corrupt), a payload
//! that does not decode or whose parts do not fit together.
//!
//! Versions: 1 (naive Bayes models only) is refused with a message to retrain; 2 (SVMs
//! before power-normalised features) is read through its old layout (`format2`) and
//! converted; 3 (camera models before the laser ones) is read as it is, since format 4 only
//! appended enum variants (the laser descriptor, the boosted classifier), which leaves the
//! postcard encoding of every format-3 model unchanged; 4 (models before their training
//! configuration was recorded) is read as it is plus the one byte of "no configuration": the
//! configuration is the payload's last field, so a format-4 payload is a format-5 one cut
//! before it; 5 is today's.

use std::path::Path;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};

use crate::format2::ModelV2;
use crate::pipeline::Model;

/// The file's first eight bytes.
pub const MAGIC: &[u8; 8] = b"PLACEKIT";
/// The format version this build writes and the newest it reads.
pub const FORMAT_VERSION: u32 = 5;
const HEADER: usize = 8 + 4 + 8 + 8;

/// FNV-1a, 64 bits: cheap, and enough to catch truncation and bit rot (not an adversary).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Encodes a model as the file's bytes.
pub fn to_bytes(model: &Model) -> Result<Vec<u8>> {
    let payload = postcard::to_stdvec(model)
        .map_err(|e| Error::InvalidData(format!("cannot encode model: {e}")))?;
    Ok(envelope(FORMAT_VERSION, &payload))
}

/// The header for `payload` in format `version`, then the payload.
fn envelope(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// The format version in a model file's header (`None` if the bytes are not one).
pub fn format_version(bytes: &[u8]) -> Option<u32> {
    if bytes.len() < HEADER || &bytes[..MAGIC.len()] != MAGIC {
        return None;
    }
    Some(u32::from_le_bytes(bytes[8..12].try_into().ok()?))
}

/// Decodes the file's bytes; `path` is only used in error messages.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Model> {
    let err = |message: String| Error::Model {
        path: path.to_path_buf(),
        message,
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(err("not a placekit model file (wrong magic bytes)".into()));
    }
    if bytes.len() < HEADER {
        return Err(err(format!(
            "truncated model file: {} bytes, shorter than the {HEADER}-byte header",
            bytes.len()
        )));
    }
    let word = |at: usize, n: usize| -> u64 {
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(&bytes[at..at + n]);
        u64::from_le_bytes(b)
    };
    // Both conditions of `format_version` were checked above, each with its own message.
    let version =
        format_version(bytes).ok_or_else(|| err("not a placekit model file header".into()))?;
    if version > FORMAT_VERSION {
        return Err(err(format!(
            "model format version {version} was written by a newer placekit; this build reads versions up to {FORMAT_VERSION}"
        )));
    }
    if version == 0 {
        return Err(err("model format version 0 is not a valid version".into()));
    }
    if version < 2 {
        return Err(err(format!(
            "model format version {version} was written by an older placekit (before SVMs); retrain the model with this build (format {FORMAT_VERSION})"
        )));
    }
    let len = word(12, 8);
    let payload = &bytes[HEADER..];
    if (payload.len() as u64) < len {
        return Err(err(format!(
            "truncated model file: payload has {} of {len} bytes",
            payload.len()
        )));
    }
    if (payload.len() as u64) > len {
        return Err(err(format!(
            "corrupt model file: {} bytes after the payload",
            payload.len() as u64 - len
        )));
    }
    if fnv1a64(payload) != word(20, 8) {
        return Err(err("corrupt model file: checksum mismatch".into()));
    }
    let decoded = if version == 2 {
        postcard::from_bytes::<ModelV2>(payload)
            .map_err(|e| err(format!("corrupt model payload: {e}")))?
            .try_into()
            .map_err(|e| err(format!("inconsistent model: {e}")))
    } else if version < 5 {
        // `Provenance::config`, the last field, as `None`.
        let mut extended = Vec::with_capacity(payload.len() + 1);
        extended.extend_from_slice(payload);
        extended.push(0);
        postcard::from_bytes::<Model>(&extended)
            .map_err(|e| err(format!("corrupt model payload: {e}")))
    } else {
        postcard::from_bytes::<Model>(payload)
            .map_err(|e| err(format!("corrupt model payload: {e}")))
    };
    let model: Model = decoded?;
    model
        .validate()
        .map_err(|e| err(format!("inconsistent model: {e}")))?;
    Ok(model)
}

/// Saves `model` to `path` (atomically).
pub fn save(model: &Model, path: &Path) -> Result<()> {
    write_atomic(path, &to_bytes(model)?)
}

/// Loads a model from `path`.
pub fn load(path: &Path) -> Result<Model> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_bytes(&bytes, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NoProgress, TrainParams};
    use placekit_eval::dataset::synthetic::SyntheticWorld;

    fn model() -> Model {
        let w = SyntheticWorld::new(3);
        let p = TrainParams {
            codebook: crate::CodebookSpec::PerWindowKMeans(placekit_learn::kmeans::KMeansParams {
                k: 5,
                ..Default::default()
            }),
            ..TrainParams::default()
        };
        Model::train_images(
            &p,
            w.classes(),
            &w.training_set(8, 0.0).unwrap(),
            &NoProgress,
        )
        .unwrap()
    }

    #[test]
    fn round_trip_is_exact() {
        let m = model();
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("m.placekit");
        save(&m, &p).unwrap();
        assert_eq!(load(&p).unwrap(), m);
        // Saving is deterministic: the same model gives the same bytes.
        assert_eq!(std::fs::read(&p).unwrap(), to_bytes(&m).unwrap());
    }

    #[test]
    fn temporal_bag_of_words_model_round_trips() {
        let w = SyntheticWorld::new(5);
        let mut p = TrainParams::temporal_bag_of_words(4, Some(20));
        if let crate::CodebookSpec::Som { som, pca } = &mut p.codebook {
            som.epochs = 3;
            *pca = Some(placekit_learn::pca::Components::Count(10));
        }
        let m = Model::train_images(
            &p,
            w.classes(),
            &w.training_set(12, 0.0).unwrap(),
            &NoProgress,
        )
        .unwrap();
        assert!(matches!(m.quantizer(), crate::Quantizer::Som { .. }));
        let back = from_bytes(&to_bytes(&m).unwrap(), Path::new("tbow")).unwrap();
        assert_eq!(back, m);
        // The loaded model classifies exactly as the trained one.
        let frame = w.image(1, 77).unwrap();
        let (mut a, mut b) = (m.stream().unwrap(), back.stream().unwrap());
        assert_eq!(a.push(&frame).unwrap(), b.push(&frame).unwrap());
    }

    #[test]
    fn svm_models_round_trip_and_classify_identically() {
        use crate::{Descriptor, FeatureSpec, GridSpec};
        use placekit_learn::svm::Kernel;
        use placekit_vision::pyramid::PyramidParams;
        let w = SyntheticWorld::new(6);
        let train = w.training_set(10, 0.0).unwrap();
        let pyramid = TrainParams::svm(
            Descriptor::PyramidCentrist(PyramidParams::default()),
            FeatureSpec {
                block_pca: Some(5),
                standardise: true,
                standardise_input: true,
                scale: true,
                ..FeatureSpec::default()
            },
            Kernel::Rbf { gamma: 1.0 },
            10.0,
            Some(GridSpec {
                folds: 3,
                ..GridSpec::relative_gamma(10.0)
            }),
        );
        let crfh = TrainParams::svm(
            Descriptor::Crfh(
                placekit_vision::crfh::CrfhParams::parse("Lxx(2,16)+Lyy(2,16)").unwrap(),
            ),
            FeatureSpec::default(),
            Kernel::ChiSquare { gamma: 1.0 },
            100.0,
            None,
        );
        for p in [pyramid, crfh] {
            let m = Model::train_images(&p, w.classes(), &train, &NoProgress).unwrap();
            assert!(matches!(m.classifier(), crate::Classifier::Svm(_)));
            let back = from_bytes(&to_bytes(&m).unwrap(), Path::new("svm")).unwrap();
            assert_eq!(back, m);
            let (mut a, mut b) = (m.stream().unwrap(), back.stream().unwrap());
            let mut right = 0;
            for class in 0..w.classes().len() {
                let frame = w.image(class, 500 + class as u64).unwrap();
                let out = a.push(&frame).unwrap();
                assert_eq!(out, b.push(&frame).unwrap());
                let p: f64 = out.log_posterior.iter().map(|l| l.exp()).sum();
                assert!((p - 1.0).abs() < 1e-9);
                right += usize::from(out.predicted == class);
            }
            assert!(right >= w.classes().len() - 1, "{right}");
        }
    }

    /// A pyramid-CENTRIST SVM with `power`, and a combination with it in one part.
    fn svm_models(power: Option<f32>) -> Vec<Model> {
        use crate::{Descriptor, FeatureSpec};
        use placekit_learn::svm::Kernel;
        use placekit_vision::pyramid::PyramidParams;
        let w = SyntheticWorld::new(6);
        let train = w.training_set(8, 0.0).unwrap();
        let features = FeatureSpec {
            power,
            block_pca: Some(5),
            standardise_input: true,
            scale: true,
            ..FeatureSpec::default()
        };
        let pyramid = Descriptor::PyramidCentrist(PyramidParams::default());
        let single = TrainParams::svm(
            pyramid.clone(),
            features.clone(),
            Kernel::Rbf { gamma: 0.05 },
            10.0,
            None,
        );
        let gist = placekit_vision::gist::GistParams {
            size: Some(32),
            ..Default::default()
        };
        let combination = TrainParams::svm(
            Descriptor::Combination(vec![pyramid, Descriptor::Gist(gist)]),
            FeatureSpec {
                parts: vec![features, FeatureSpec::default()],
                ..FeatureSpec::default()
            },
            Kernel::Rbf { gamma: 0.01 },
            10.0,
            None,
        );
        [single, combination]
            .iter()
            .map(|p| Model::train_images(p, w.classes(), &train, &NoProgress).unwrap())
            .collect()
    }

    #[test]
    fn format_2_files_load_as_models_without_power_normalisation() {
        for m in svm_models(None).into_iter().chain([model()]) {
            let old = crate::format2::downgrade(&m).expect("no power: format 2 holds it");
            let bytes = envelope(2, &postcard::to_stdvec(&old).unwrap());
            assert_eq!(format_version(&bytes), Some(2));
            assert_eq!(from_bytes(&bytes, Path::new("v2")).unwrap(), m);
        }
        // Format 2 cannot hold power-normalised features; format 3 round-trips them.
        for m in svm_models(Some(0.5)) {
            assert!(crate::format2::downgrade(&m).is_none());
            assert_eq!(
                from_bytes(&to_bytes(&m).unwrap(), Path::new("v3")).unwrap(),
                m
            );
        }
    }

    #[test]
    fn format_4_files_load_as_models_without_a_recorded_configuration() {
        let m = model();
        assert_eq!(m.provenance().config, None);
        let payload = postcard::to_stdvec(&m).unwrap();
        // The configuration, `None`, is the payload's last byte; format 4 ended before it.
        assert_eq!(payload.last(), Some(&0));
        let v4 = envelope(4, &payload[..payload.len() - 1]);
        assert_eq!(from_bytes(&v4, Path::new("v4")).unwrap(), m);
        // A recorded configuration round-trips in format 5.
        let mut with = m.clone();
        with.record_config(&crate::config::TrainConfig::default())
            .unwrap();
        let back = from_bytes(&to_bytes(&with).unwrap(), Path::new("v5")).unwrap();
        assert_eq!(back, with);
        let text = back.provenance().config.clone().unwrap();
        assert_eq!(
            crate::config::TrainConfig::from_toml(&text).unwrap(),
            crate::config::TrainConfig::default()
        );
    }

    #[test]
    fn every_kind_of_bad_file_has_its_own_error() {
        let bytes = to_bytes(&model()).unwrap();
        let path = Path::new("robot.model");
        let msg = |b: &[u8]| from_bytes(b, path).unwrap_err().to_string();
        assert!(msg(b"GIF89a....").contains("not a placekit model"));
        assert!(msg(&bytes[..20]).contains("truncated"));
        assert!(msg(&bytes[..bytes.len() - 10]).contains("truncated"));
        let mut newer = bytes.clone();
        newer[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert!(msg(&newer).contains("newer placekit"));
        let mut older = bytes.clone();
        older[8..12].copy_from_slice(&1u32.to_le_bytes());
        assert!(msg(&older).contains("retrain"));
        let mut flipped = bytes.clone();
        let mid = HEADER + (bytes.len() - HEADER) / 2;
        flipped[mid] ^= 0x40;
        assert!(msg(&flipped).contains("checksum"));
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(msg(&longer).contains("after the payload"));
        assert!(msg(&bytes[..20]).contains("robot.model"));
        // A valid envelope around a payload that is not a model.
        let junk = vec![0xFFu8; 40];
        assert!(msg(&envelope(FORMAT_VERSION, &junk)).contains("corrupt model payload"));
        assert!(msg(&envelope(2, &junk)).contains("corrupt model payload"));
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        let bytes = to_bytes(&model()).unwrap();
        for n in (0..bytes.len()).step_by(97) {
            assert!(from_bytes(&bytes[..n], Path::new("m")).is_err());
        }
    }
}
