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
