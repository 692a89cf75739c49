//! The model file: the whole trained pipeline in one versioned, checksummed file.
//!
//! **Format 6**, written today, is a plain safetensors file ([`safetensors_file`]): the
//! model's parameters and small tables as a JSON document in its metadata, every large array
//! (codebooks, support vectors, PCA components, naive Bayes tables) as a named tensor of its
//! own type, so that any safetensors reader (Python's `safetensors.numpy`, say) reads a model
//! without placekit; `docs/model-format.md` shows how. The document is read by field name:
//! a field added to a model type takes its `#[serde(default)]` when an older file lacks it,
//! and no converter is needed; a build refuses files of a newer version than its own, so a
//! field it does not know never reaches it (within a version it reads, an unknown field is
//! reported as damage). Bump [`FORMAT_VERSION`] with every field added.
//!
//! **Formats 2 to 5** (postcard inside placekit's own envelope, [`legacy`]) are still read.
//! Version 1 (naive Bayes models only) is refused with a message to retrain.
//!
//! Both carry a magic (the envelope's `PLACEKIT`; format 6's header start), a version and a
//! checksum. Saving writes a temporary file and renames it. Loading refuses, each with its
//! own message naming the file: a file too short for its header or its data (truncated), a
//! wrong magic (not a placekit model), a newer format version, a checksum mismatch (corrupt),
//! a document or payload that does not decode or whose parts do not fit together.

use std::path::Path;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};

use crate::pipeline::Model;

pub mod document_reader;
pub mod document_writer;
pub mod legacy;
pub mod safetensors_file;

pub use legacy::MAGIC;

/// The format version this build writes and the newest it reads.
pub const FORMAT_VERSION: u32 = safetensors_file::VERSION;

/// FNV-1a, 64 bits: cheap, and enough to catch truncation and bit rot (not an adversary).
struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// [`Fnv1a64`] of one buffer.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a64::default();
    h.update(bytes);
    h.finish()
}

/// Encodes a model as the file's bytes (format [`FORMAT_VERSION`]).
pub fn to_bytes(model: &Model) -> Result<Vec<u8>> {
    safetensors_file::to_bytes(model).map_err(Error::InvalidData)
}

/// The format version of a model file's bytes (`None` if the bytes are not one).
pub fn format_version(bytes: &[u8]) -> Option<u32> {
    legacy::version(bytes).or_else(|| safetensors_file::version(bytes))
}

/// Decodes the file's bytes; `path` is only used in error messages.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Model> {
    decode(bytes, path, Load::Verified)
}

/// [`from_bytes`] without the format-6 checksum check, so that a fuzzer's mutations reach the
/// document decoder instead of being caught by the checksum. Not for loading models.
#[doc(hidden)]
pub fn from_bytes_unverified(bytes: &[u8], path: &Path) -> Result<Model> {
    decode(bytes, path, Load::Unverified)
}

/// How a file's bytes are decoded.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Load {
    /// Checksum checked.
    Verified,
    /// Checksum checked, and the model prepared for prediction ([`Model::prepare`]) while it
    /// is.
    Prepared,
    /// No checksum check (fuzzing the decoder).
    Unverified,
}

fn decode(bytes: &[u8], path: &Path, load: Load) -> Result<Model> {
    let err = |message: String| Error::Model {
        path: path.to_path_buf(),
        message,
    };
    if bytes.starts_with(MAGIC) {
        let model = legacy::from_bytes(bytes).map_err(err)?;
        if load == Load::Prepared {
            model.prepare();
        }
        return Ok(model);
    }
    if safetensors_file::looks_like(bytes) {
        return safetensors_file::from_bytes(bytes, load).map_err(|r| err(r.0));
    }
    if bytes.len() <= 8 {
        return Err(err(format!(
            "truncated model file, or not one: {} bytes, shorter than any model header",
            bytes.len()
        )));
    }
    Err(err(
        "not a placekit model file (neither the PLACEKIT header of formats 2 to 5 nor the safetensors header of format 6)"
            .into(),
    ))
}

/// Saves `model` to `path` (atomically).
pub fn save(model: &Model, path: &Path) -> Result<()> {
    write_atomic(path, &to_bytes(model)?)
}

/// Loads a model from `path`.
pub fn load(path: &Path) -> Result<Model> {
    from_bytes(&read_bytes(path)?, path)
}

/// Loads a model from `path` to predict with: [`load`], and [`Model::prepare`] on the
/// decoding thread while a second one checks the file's checksum, so that the first frame
/// does not wait for the SVM's inverted index.
pub fn load_for_inference(path: &Path) -> Result<Model> {
    decode(&read_bytes(path)?, path, Load::Prepared)
}

/// The bytes of the model file at `path`, within [`placekit_core::bounded_read::MODEL`]; a
/// file that does not start as a model of any format is refused from its first bytes, before
/// the rest is read (a device of zeros, another program's data). What they say is
/// [`from_bytes`]'s own message.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    placekit_core::bounded_read::read_binary(path, placekit_core::bounded_read::MODEL, &|head| {
        if head.len() <= 8 || head.starts_with(MAGIC) || safetensors_file::looks_like(head) {
            Ok(())
        } else {
            match decode(head, path, Load::Unverified) {
                Err(Error::Model { message, .. }) => Err(message),
                _ => Ok(()),
            }
        }
    })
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
    fn calibrated_training_fits_a_temperature_that_tempers_the_evidence_and_round_trips() {
        let w = SyntheticWorld::new(3);
        let set = w.training_set(12, 0.0).unwrap();
        let mut p = TrainParams {
            codebook: crate::CodebookSpec::PerWindowKMeans(placekit_learn::kmeans::KMeansParams {
                k: 5,
                ..Default::default()
            }),
            ..TrainParams::default()
        };
        let plain = Model::train_images(&p, w.classes(), &set, &NoProgress).unwrap();
        assert_eq!(plain.temperature(), 1.0);
        p.calibration = Some(crate::EvidenceCalibration {
            folds: 3,
            fold_scheme: placekit_learn::svm::cross_validation::FoldScheme::Shuffled,
            seed: 1,
        });
        let cal = Model::train_images(&p, w.classes(), &set, &NoProgress).unwrap();
        let t = cal.temperature();
        assert!(t.is_finite() && t > 0.0 && t != 1.0, "T = {t}");
        // The same classifier, its evidence divided by T.
        let frame = w.image(2, 991).unwrap();
        let d = cal.describer().unwrap().describe_gray(&frame).unwrap();
        let (a, b) = (
            plain.description_log_likelihood(&d).unwrap(),
            cal.description_log_likelihood(&d).unwrap(),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x / t - y).abs() < 1e-12);
        }
        let batch = cal
            .descriptions_log_likelihoods(std::slice::from_ref(&d))
            .unwrap();
        assert_eq!(batch[0], b);
        // Training again gives the same model; the file keeps T; format 5 cannot (T = 1).
        assert_eq!(
            Model::train_images(&p, w.classes(), &set, &NoProgress).unwrap(),
            cal
        );
        let back = from_bytes(&to_bytes(&cal).unwrap(), Path::new("cal")).unwrap();
        assert_eq!(back, cal);
        let v5 = from_bytes(&legacy::to_bytes_v5(&cal).unwrap(), Path::new("v5")).unwrap();
        assert_eq!(v5.temperature(), 1.0);
        // An uncalibrated model's file is the one written before the temperature existed.
        let doc = String::from_utf8_lossy(&to_bytes(&plain).unwrap()).into_owned();
        assert!(!doc.contains("temperature"));
        // A file whose temperature is not positive and finite is refused, naming it.
        let mut bad = cal.clone();
        bad.temperature = f64::NAN;
        let e = from_bytes(&to_bytes(&bad).unwrap(), Path::new("bad.placekit")).unwrap_err();
        assert!(e.to_string().contains("temperature"), "{e}");
        assert!(bad.set_temperature(0.0).is_err() && bad.set_temperature(f64::INFINITY).is_err());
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
            let bytes = to_bytes(&m).unwrap();
            let back = from_bytes(&bytes, Path::new("svm")).unwrap();
            assert_eq!(back, m);
            // Prepared while the checksum is checked: the same model, the same answers; and a
            // damaged byte is still the checksum's error on that path.
            let prepared = decode(&bytes, Path::new("svm"), Load::Prepared).unwrap();
            assert_eq!(prepared, m);
            let mut damaged = bytes.clone();
            let last = damaged.len() - 1;
            damaged[last] ^= 1;
            let e = decode(&damaged, Path::new("svm"), Load::Prepared).unwrap_err();
            assert!(e.to_string().contains("checksum mismatch"), "{e}");
            let (mut a, mut b) = (m.stream().unwrap(), back.stream().unwrap());
            let mut c = prepared.stream().unwrap();
            let mut right = 0;
            for class in 0..w.classes().len() {
                let frame = w.image(class, 500 + class as u64).unwrap();
                let out = a.push(&frame).unwrap();
                assert_eq!(out, b.push(&frame).unwrap());
                assert_eq!(out, c.push(&frame).unwrap());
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
            let bytes = legacy::envelope(2, &postcard::to_stdvec(&old).unwrap());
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
        let v4 = legacy::envelope(4, &payload[..payload.len() - 1]);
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
        assert!(msg(b"GIF").contains("shorter than any model header"));
        assert!(msg(&bytes[..20]).contains("truncated"));
        assert!(msg(&bytes[..bytes.len() - 10]).contains("truncated"));
        assert!(msg(&bytes[..20]).contains("robot.model"));
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(msg(&longer).contains("truncated or corrupt"));
        // A bit flipped in the tensor data, and a digit changed in the document.
        let mut flipped = bytes.clone();
        let last = flipped.len() - 3;
        flipped[last] ^= 0x40;
        assert!(msg(&flipped).contains("checksum"), "{}", msg(&flipped));
        let text = String::from_utf8_lossy(&bytes).to_string();
        let at = text
            .find("\\\"k\\\":")
            .expect("the k-means k in the document");
        let mut digit = bytes.clone();
        digit[at + 6] = if digit[at + 6] == b'5' { b'6' } else { b'5' };
        assert!(msg(&digit).contains("checksum"), "{}", msg(&digit));
        // Another safetensors file.
        let other =
            safetensors::serialize(std::iter::empty::<(&str, &document_writer::Tensor)>(), None)
                .unwrap();
        assert!(
            msg(&other).contains("not a placekit model"),
            "{}",
            msg(&other)
        );
        // A newer version, with a valid checksum.
        let (doc, tensors) = document_writer::to_document(&model()).unwrap();
        let newer = safetensors_file::assemble(doc.clone(), &tensors, FORMAT_VERSION + 1).unwrap();
        assert_eq!(format_version(&newer), Some(FORMAT_VERSION + 1));
        assert!(msg(&newer).contains("newer placekit"), "{}", msg(&newer));
        // A document that is not a model, with a valid checksum.
        let junk =
            safetensors_file::assemble(serde_json::json!({"classes": 3}), &[], FORMAT_VERSION)
                .unwrap();
        assert!(
            msg(&junk).contains("corrupt model document"),
            "{}",
            msg(&junk)
        );
        // The old envelope's errors.
        let v5 = legacy::to_bytes_v5(&model()).unwrap();
        assert!(msg(&v5[..20]).contains("truncated"));
        let mut older = v5.clone();
        older[8..12].copy_from_slice(&1u32.to_le_bytes());
        assert!(msg(&older).contains("retrain"));
        let mut flipped = v5.clone();
        let mid = 28 + (v5.len() - 28) / 2;
        flipped[mid] ^= 0x40;
        assert!(msg(&flipped).contains("checksum"));
        let mut longer = v5.clone();
        longer.push(0);
        assert!(msg(&longer).contains("after the payload"));
        let junk = vec![0xFFu8; 40];
        assert!(msg(&legacy::envelope(5, &junk)).contains("corrupt model payload"));
        assert!(msg(&legacy::envelope(2, &junk)).contains("corrupt model payload"));
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        for bytes in [
            to_bytes(&model()).unwrap(),
            legacy::to_bytes_v5(&model()).unwrap(),
        ] {
            for n in (0..bytes.len()).step_by(97) {
                assert!(from_bytes(&bytes[..n], Path::new("m")).is_err());
            }
        }
    }

    #[test]
    fn format_5_files_load_as_the_same_model() {
        for m in svm_models(Some(0.5)).into_iter().chain([model()]) {
            let v5 = legacy::to_bytes_v5(&m).unwrap();
            assert_eq!(format_version(&v5), Some(5));
            assert_eq!(from_bytes(&v5, Path::new("v5")).unwrap(), m);
        }
    }

    #[test]
    fn large_arrays_are_named_tensors_of_their_own_type() {
        let m = model();
        let bytes = to_bytes(&m).unwrap();
        assert_eq!(format_version(&bytes), Some(FORMAT_VERSION));
        let (_, meta) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
        let tensors = meta.tensors();
        // 16 k-means codebooks of 5 x 256 f32 centroids, the naive Bayes table in f64.
        let centroids: Vec<_> = tensors
            .iter()
            .filter(|(name, _)| name.ends_with("centroids"))
            .collect();
        assert_eq!(centroids.len(), 16, "{:?}", tensors.keys());
        for (_, info) in &centroids {
            assert_eq!(info.dtype, safetensors::Dtype::F32);
            assert_eq!(info.shape, [5 * 256]);
        }
        assert!(tensors
            .iter()
            .any(|(n, i)| n.ends_with("log_prob") && i.dtype == safetensors::Dtype::F64));
        // The document names the classes and refers to the tensors.
        let doc: serde_json::Value =
            serde_json::from_str(&meta.metadata().as_ref().unwrap()["placekit"]).unwrap();
        assert_eq!(doc["format"], "placekit-model");
        assert_eq!(doc["version"], FORMAT_VERSION);
        let names: Vec<&str> = doc["model"]["classes"]["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(names, m.classes().names());
    }
}
