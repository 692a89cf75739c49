//! A model file written by the format-3 build (commit 2233d7c, before the laser variants were
//! appended): `placekit train --data DEMO/train --k 4` on the demo's synthetic world (seed
//! 2009; the project's own drawings, no outside data). Format 4 must read it unchanged and
//! classify as that build did: the predictions and posteriors below are what its
//! `placekit classify --no-filter` printed for these training images.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::model_file;

#[test]
fn a_format_3_model_reads_and_classifies_as_its_build_did() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/format3-nb-k4.placekit");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(model_file::format_version(&bytes), Some(3));
    let model = model_file::from_bytes(&bytes, &path).unwrap();
    assert_eq!(
        model.classes().names(),
        ["bedroom", "corridor", "kitchen", "office"]
    );
    // The demo's training images, in the order it wrote them (train/<class>/<index>.pgm).
    let train = SyntheticWorld::new(2009).training_set(60, 0.35).unwrap();
    let expected: [(usize, &str, f64); 12] = [
        (0, "bedroom", 0.992204),
        (1, "bedroom", 0.999907),
        (2, "bedroom", 0.999907),
        (3, "bedroom", 1.000000),
        (60, "corridor", 1.000000),
        (61, "bedroom", 0.993927),
        (120, "kitchen", 1.000000),
        (121, "kitchen", 1.000000),
        (180, "bedroom", 0.992204),
        (181, "bedroom", 0.996672),
        (200, "office", 1.000000),
        (230, "office", 1.000000),
    ];
    let mut describer = model.describer().unwrap();
    for (i, label, p) in expected {
        let d = describer.describe_gray(&train[i].0).unwrap();
        let post = model.log_posterior(&model.description_log_likelihood(&d).unwrap());
        let best = placekit::core::logspace::arg_max(&post);
        assert_eq!(model.classes().name(best), label, "image {i}");
        assert!(
            (post[best].exp() - p).abs() < 1e-6,
            "image {i}: {} vs {p}",
            post[best].exp()
        );
    }
    // Written again, it is a file of the current format holding the same model.
    let again = model_file::from_bytes(&model_file::to_bytes(&model).unwrap(), &path).unwrap();
    assert_eq!(again, model);
}
