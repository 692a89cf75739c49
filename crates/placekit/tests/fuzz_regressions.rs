//! Inputs the fuzzers (`fuzz/`) found to crash placekit, kept as regression tests named after
//! the artifact: each must now give a named error, not a panic.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

fn fixture(name: &str) -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    std::fs::read(&p).unwrap()
}

/// The `model_file` target's input: with the first byte odd, the envelope's payload length and
/// FNV-1a checksum are recomputed over the rest (as the target does).
fn model_bytes(input: &[u8]) -> Vec<u8> {
    let mut b = input[1..].to_vec();
    if input[0] & 1 == 1 && b.len() >= 28 {
        let len = (b.len() - 28) as u64;
        b[12..20].copy_from_slice(&len.to_le_bytes());
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &x in &b[28..] {
            h ^= x as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01B3);
        }
        b[20..28].copy_from_slice(&h.to_le_bytes());
    }
    b
}

#[test]
fn fuzz_crash_9cf49c86_model_with_a_huge_scan_image_is_an_error() {
    // A HoC model whose scan-image extent / resolution overflowed the side computation. The
    // overflow panics only with overflow checks (`cargo test`, debug); in a release build the
    // wrapped side of this input was refused anyway, and the unit test
    // `fuzz_crash_9cf49c86_huge_extent_is_refused_not_overflowed` (laser) holds the input that
    // wrapped to an accepted side.
    let bytes = model_bytes(&fixture("fuzz-crash-9cf49c86.bin"));
    let e = placekit::model_file::from_bytes(&bytes, Path::new("crash.placekit")).unwrap_err();
    assert!(e.to_string().contains("crash.placekit"), "{e}");
}

#[test]
fn fuzz_crash_c9fa11cc_format2_svm_with_dimensionless_vectors_is_an_error() {
    // A format-2 SVM model whose support vectors had dimension 0 (a division by zero counting
    // them) reached `Svm::from_parts` unchecked.
    let bytes = model_bytes(&fixture("fuzz-crash-c9fa11cc.bin"));
    let e = placekit::model_file::from_bytes(&bytes, Path::new("crash.placekit")).unwrap_err();
    assert!(e.to_string().contains("crash.placekit"), "{e}");
}

/// A small naive Bayes model of the synthetic world (trained here, not stored).
fn small_model() -> placekit::Model {
    use placekit::eval::dataset::synthetic::SyntheticWorld;
    let world = SyntheticWorld::new(7);
    let train = world.training_set(6, 0.0).unwrap();
    let mut params = placekit::TrainParams::default();
    params.kmeans_mut().unwrap().k = 3;
    placekit::Model::train_images(&params, world.classes(), &train, &placekit::NoProgress).unwrap()
}

/// `payload` in the envelope of format `version` (magic, version, length, FNV-1a).
fn enveloped(version: u32, payload: &[u8]) -> Vec<u8> {
    let mut input = vec![1u8];
    input.extend_from_slice(placekit::model_file::MAGIC);
    input.extend_from_slice(&version.to_le_bytes());
    input.extend_from_slice(&[0u8; 16]);
    input.extend_from_slice(payload);
    model_bytes(&input)
}

#[test]
fn descriptor_nested_a_million_times_is_an_error_not_a_stack_overflow() {
    // Found in review of the decoder (the fuzzers' inputs stayed too short to reach it): a room
    // summary costs one byte in postcard (its variant tag), so a 1 MB file could nest one in
    // itself a million times and overflow the decoder's stack, aborting the process.
    let model = small_model();
    let bytes = placekit::model_file::legacy::to_bytes_v5(&model).unwrap();
    let descriptor = postcard::to_allocvec(model.descriptor()).unwrap();
    let payload = &bytes[28..];
    let at = payload
        .windows(descriptor.len())
        .position(|w| w == descriptor.as_slice())
        .unwrap();
    let summary_tag = {
        let one = placekit::Descriptor::RoomSummary(Box::new(model.descriptor().clone()));
        postcard::to_allocvec(&one).unwrap()[0]
    };
    for levels in [1usize, 1_000_000] {
        let mut hostile = payload[..at].to_vec();
        hostile.extend(std::iter::repeat_n(summary_tag, levels));
        hostile.extend_from_slice(&payload[at..]);
        let file = enveloped(placekit::model_file::legacy::LAST_VERSION, &hostile);
        let e = placekit::model_file::from_bytes(&file, Path::new("deep.placekit")).unwrap_err();
        assert!(e.to_string().contains("deep.placekit"), "{e}");
    }
}

#[test]
fn fuzz_crash_38f04f30_svm_with_a_huge_class_count_is_an_error() {
    // An SVM whose stored class count k made k (k - 1) / 2, the number of machines it needs,
    // overflow (a panic with overflow checks, a wrong count without).
    let bytes = model_bytes(&fixture("fuzz-crash-38f04f30.bin"));
    let e = placekit::model_file::from_bytes(&bytes, Path::new("crash.placekit")).unwrap_err();
    assert!(e.to_string().contains("crash.placekit"), "{e}");
}

#[test]
fn fuzz_crash_054f51f7_crfh_whose_cell_count_overflows_is_an_error() {
    // A CRFH model whose stored bin counts multiplied past 2^64 counting the cells (a panic
    // with overflow checks; without, a wrapped count that passed the 2^32 limit).
    let bytes = model_bytes(&fixture("fuzz-crash-054f51f7.bin"));
    let e = placekit::model_file::from_bytes(&bytes, Path::new("crash.placekit")).unwrap_err();
    assert!(e.to_string().contains("crash.placekit"), "{e}");
}

#[test]
fn fuzz_crash_012e750a_gist_whose_length_overflows_is_an_error() {
    // A format-3 GIST + SOM model whose stored orientation counts made the descriptor length
    // (channels x filters x blocks²) overflow in `Model::validate`; `GistParams::check` now
    // bounds scales, orientations and blocks.
    let bytes = model_bytes(&fixture("fuzz-crash-012e750a.bin"));
    let e = placekit::model_file::from_bytes(&bytes, Path::new("crash.placekit")).unwrap_err();
    assert!(e.to_string().contains("crash.placekit"), "{e}");
}
