//! A model file written by the format-5 build (commit 788dc5a, the last postcard format):
//! `placekit train --data SUB --descriptor global-centrist --classifier svm:chi2`, SUB the first
//! 12 training images per class of the demo's synthetic world (seed 2009; the project's own
//! drawings, no outside data). This build must read it unchanged and classify as that build
//! did: the posteriors below are what its `placekit classify --no-filter --format jsonl`
//! printed for these training images. Written again, it is a format-6 file holding the same
//! model.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::model_file;

#[test]
fn a_format_5_svm_reads_and_classifies_as_its_build_did() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/format5-svm-chi2.placekit");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(model_file::format_version(&bytes), Some(5));
    let model = model_file::from_bytes(&bytes, &path).unwrap();
    assert_eq!(
        model.classes().names(),
        ["bedroom", "corridor", "kitchen", "office"]
    );
    let train = SyntheticWorld::new(2009).training_set(60, 0.35).unwrap();
    let expected: [(usize, [f64; 4]); 6] = [
        (
            0,
            [
                0.615799978680,
                0.082258057245,
                0.157555710950,
                0.144386253125,
            ],
        ),
        (
            73,
            [
                0.312819969971,
                0.094072646809,
                0.283655034820,
                0.309452348399,
            ],
        ),
        (
            150,
            [
                0.101838498519,
                0.027949362676,
                0.683559145161,
                0.186652993645,
            ],
        ),
        (
            239,
            [
                0.261333964119,
                0.151785225494,
                0.324855889491,
                0.262024920896,
            ],
        ),
        (
            200,
            [
                0.059353844087,
                0.029503371192,
                0.115529995053,
                0.795612789668,
            ],
        ),
        (
            121,
            [
                0.104970259114,
                0.054360453078,
                0.661821177221,
                0.178848110586,
            ],
        ),
    ];
    let again_bytes = model_file::to_bytes(&model).unwrap();
    assert_eq!(
        model_file::format_version(&again_bytes),
        Some(model_file::FORMAT_VERSION)
    );
    let again = model_file::from_bytes(&again_bytes, &path).unwrap();
    assert_eq!(again, model);
    for m in [&model, &again] {
        let mut describer = m.describer().unwrap();
        for (i, posterior) in expected {
            let d = describer.describe_gray(&train[i].0).unwrap();
            let post = m.log_posterior(&m.description_log_likelihood(&d).unwrap());
            for (c, p) in posterior.iter().enumerate() {
                assert!(
                    (post[c].exp() - p).abs() < 1e-11,
                    "image {i} class {c}: {} vs {p}",
                    post[c].exp()
                );
            }
        }
    }
}
