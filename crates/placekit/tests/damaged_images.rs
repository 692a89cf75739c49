//! Damaged image files on real data (`../shared/data`): the strict JPEG path accepts every
//! photograph of the datasets with the pixels the lenient decoder gives, and refuses the same
//! photographs truncated, scrambled or with a header that claims more pixels than the file holds,
//! each time with an error naming the file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::{Path, PathBuf};

use placekit::core::{Error, SplitMix64};
use placekit::vision::decode::ImageLoader;
use rayon::prelude::*;

fn jpegs(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            jpegs(&p, out);
        } else if p
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("jpg") || e.eq_ignore_ascii_case("jpeg"))
        {
            out.push(p);
        }
    }
}

fn dataset_jpegs(data: &Path) -> Vec<PathBuf> {
    let mut all = Vec::new();
    for d in ["rooms6", "scene15", "vpr"] {
        jpegs(&data.join(d), &mut all);
    }
    all
}

#[test]
fn every_dataset_jpeg_decodes_strictly_to_the_lenient_decoders_pixels() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let files = dataset_jpegs(&data);
    assert!(files.len() > 8000, "{} JPEGs", files.len());
    let loader = ImageLoader::default();
    let differing: Vec<String> = files
        .par_iter()
        .filter_map(|p| {
            let strict = match loader.load_rgb(p) {
                Ok(img) => img,
                Err(e) => return Some(format!("refused: {e}")),
            };
            let lenient = image::open(p).unwrap().to_rgb8();
            (strict.as_slice() != lenient.as_raw().as_slice())
                .then(|| format!("other pixels: {}", p.display()))
        })
        .collect();
    assert!(differing.is_empty(), "{differing:?}");
}

/// The damaged variants of one JPEG file's bytes, with what was done to them.
fn damaged(bytes: &[u8], rng: &mut SplitMix64) -> Vec<(String, Vec<u8>)> {
    let n = bytes.len();
    let mut out: Vec<(String, Vec<u8>)> = [10, 50, 90, 97]
        .iter()
        .map(|p| (format!("cut to {p} %"), bytes[..n * p / 100].to_vec()))
        .collect();
    // Random bytes over the entropy-coded data after the first 64 bytes past the scan header.
    let sos = bytes.windows(2).position(|w| w == [0xFF, 0xDA]).unwrap();
    let mut s = bytes.to_vec();
    for b in &mut s[(sos + 64).min(n)..n - 2] {
        *b = rng.below(256) as u8;
    }
    out.push(("entropy-coded data scrambled".into(), s));
    // The frame header claims 9000 x 9000 over the first 10 KB of the file.
    let sof = bytes
        .windows(2)
        .position(|w| w[0] == 0xFF && (w[1] == 0xC0 || w[1] == 0xC1 || w[1] == 0xC2))
        .unwrap();
    let mut h = bytes[..n.min(10 << 10)].to_vec();
    h[sof + 5..sof + 9].copy_from_slice(&[0x23, 0x28, 0x23, 0x28]);
    out.push(("header says 9000x9000".into(), h));
    out
}

#[test]
fn truncated_scrambled_and_oversized_jpegs_are_named_decode_errors() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let files = dataset_jpegs(&data);
    let mut rng = SplitMix64::new(13);
    let dir = tempfile::tempdir().unwrap();
    let loader = ImageLoader::default();
    let mut cases = 0;
    for k in 0..24 {
        let src = &files[rng.below(files.len())];
        let bytes = std::fs::read(src).unwrap();
        for (what, b) in damaged(&bytes, &mut rng) {
            let path = dir.path().join(format!("damaged-{k}.jpg"));
            std::fs::write(&path, &b).unwrap();
            match loader.load_gray(&path) {
                Err(e @ Error::Decode { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(&format!("damaged-{k}.jpg")), "{msg}");
                }
                Err(e) => panic!("{} {what}: not a decode error: {e}", src.display()),
                Ok(_) => panic!("{} {what}: decoded", src.display()),
            }
            cases += 1;
        }
    }
    assert_eq!(cases, 24 * 6);
}
