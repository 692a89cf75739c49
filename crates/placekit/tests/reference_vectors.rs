//! Reference vectors computed by the original authors' code (`../shared/data/reference-vectors`,
//! README there): placekit must reproduce them to the printed precision.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::Path;

use placekit::vision::decode::ImageLoader;
use placekit::vision::gist::{GistExtractor, GistParams};

fn read_vector(path: &Path) -> Vec<f32> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

/// GIST of `image` at its own size, compared with LEAR's printed output (4 decimals: the
/// difference must be at most half a unit of the last printed digit, plus float slack).
fn check_gist(
    dir: &Path,
    image: &str,
    reference: &str,
    orientations: &[usize],
    blocks: usize,
    color: bool,
) {
    let expected = read_vector(&dir.join(reference));
    let loader = ImageLoader::default();
    let rgb = loader.load_rgb(&dir.join(image)).unwrap();
    let (w, h) = (rgb.width(), rgb.height());
    let planes: Vec<Vec<f32>> = if color {
        (0..3)
            .map(|c| rgb.channel(c).iter().map(|&v| v as f32).collect())
            .collect()
    } else {
        vec![rgb.channel(0).iter().map(|&v| v as f32).collect()]
    };
    let mut g = GistExtractor::new(GistParams {
        orientations: orientations.to_vec(),
        blocks,
        color,
        size: None,
    })
    .unwrap();
    let got = g.describe_float(&planes, w, h).unwrap();
    assert_eq!(got.len(), expected.len(), "{reference}: length");
    let mut worst = (0usize, 0f32);
    for (i, (a, b)) in got.iter().zip(&expected).enumerate() {
        let d = (a - b).abs();
        if d > worst.1 {
            worst = (i, d);
        }
    }
    assert!(
        worst.1 <= 0.5e-4 + 2e-6,
        "{reference}: value {} is {} (LEAR {}), off by {}",
        worst.0,
        got[worst.0],
        expected[worst.0],
        worst.1
    );
}

#[test]
fn gist_matches_lear_on_colour_images() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let dir = data.join("reference-vectors/gist");
    check_gist(
        &dir,
        "ar.ppm",
        "ar.default_nb4_884.txt",
        &[8, 8, 4],
        4,
        true,
    );
    check_gist(
        &dir,
        "scene.ppm",
        "scene.no_arg.result",
        &[8, 8, 4],
        4,
        true,
    );
    check_gist(
        &dir,
        "scene.ppm",
        "scene.nblocks4.result",
        &[8, 8, 4],
        4,
        true,
    );
    check_gist(
        &dir,
        "scene.ppm",
        "scene.nblocks2.result",
        &[8, 8, 4],
        2,
        true,
    );
    check_gist(
        &dir,
        "scene.ppm",
        "scene.ops_4_4_4.result",
        &[4, 4, 4],
        4,
        true,
    );
    check_gist(
        &dir,
        "scene.ppm",
        "scene.ops_8_8_8.result",
        &[8, 8, 8],
        4,
        true,
    );
}

#[test]
fn gist_matches_lear_on_grey_images() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let dir = data.join("reference-vectors/gist");
    check_gist(
        &dir,
        "box_crop128.pgm",
        "box_crop128.bw_nb4_884.txt",
        &[8, 8, 4],
        4,
        false,
    );
    check_gist(
        &dir,
        "box_crop128.pgm",
        "box_crop128.bw_nb4_8888.txt",
        &[8, 8, 8, 8],
        4,
        false,
    );
    check_gist(
        &dir,
        "coffee_crop256.pgm",
        "coffee_crop256.bw_nb4_8888.txt",
        &[8, 8, 8, 8],
        4,
        false,
    );
}

/// `index:value` pairs as libCRFH prints them.
fn read_crfh(path: &Path) -> Vec<(u64, f64)> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .split_whitespace()
        .map(|t| {
            let (i, v) = t.split_once(':').unwrap();
            (i.parse().unwrap(), v.parse().unwrap())
        })
        .collect()
}

/// Same cells, values equal to the 6 significant digits libCRFH prints.
fn check_crfh(dir: &Path, image: &str, reference: &str) {
    use placekit::vision::crfh::{CrfhExtractor, CrfhParams};
    let expected = read_crfh(&dir.join(reference));
    let rgb = ImageLoader::default().load_rgb(&dir.join(image)).unwrap();
    let got = CrfhExtractor::new(CrfhParams::parse("Lxx(8,28)").unwrap())
        .unwrap()
        .describe(&rgb)
        .unwrap();
    let got_idx: Vec<u64> = got.cells.iter().map(|c| c.0).collect();
    let exp_idx: Vec<u64> = expected.iter().map(|c| c.0).collect();
    assert_eq!(got_idx, exp_idx, "{reference}: occupied cells");
    for (&(i, a), &(_, b)) in got.cells.iter().zip(&expected) {
        let unit = 10f64.powf(b.abs().log10().floor() - 5.0);
        assert!(
            (a - b).abs() <= 0.5 * unit * (1.0 + 1e-9),
            "{reference}: cell {i} is {a}, libCRFH {b}"
        );
    }
}

#[test]
fn crfh_matches_libcrfh() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let dir = data.join("reference-vectors/crfh");
    check_crfh(&dir, "Coffee_nb.ppm", "Coffee_nb_Lxx(8,28).crfh");
    check_crfh(&dir, "box.ppm", "box_Lxx(8,28).crfh");
}
