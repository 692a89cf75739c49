//! End-to-end checks of the discriminative pipelines on real images (`../shared/data`):
//! accuracy floors a few points under what `docs/experiments.md` section 4 reports, and the
//! VPC paper's CENTRIST-over-SIFT finding.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use placekit::eval::dataset::ImageSet;
use placekit::experiment::evaluate_images;
use placekit::learn::svm::Kernel;
use placekit::vision::crfh::CrfhParams;
use placekit::vision::sift::SiftParams;
use placekit::{CodebookSpec, Descriptor, FeatureSpec, Model, NoProgress, TrainParams};

#[test]
fn scene15_spatial_pyramid_centrist_svm_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let split = ImageSet::presplit(&data.join("scene15")).unwrap().unwrap();
    let run = |power| {
        let mut params = TrainParams::pyramid_centrist_svm();
        if let CodebookSpec::Features(f) = &mut params.codebook {
            f.power = power;
        }
        let model = Model::train_set(&params, &split.train, &NoProgress).unwrap();
        evaluate_images(&model, &split.test, &NoProgress)
            .unwrap()
            .report()
    };
    let r = run(None);
    // Measured 80.66 % (`experiments/svm.sh`); naive Bayes on spatial CENTRIST gets 62 %.
    assert!(
        r.mean_class_accuracy > 0.77,
        "15-scene SP-CENTRIST + SVM {:.4}\n{}",
        r.mean_class_accuracy,
        r.table()
    );
    // The Hellinger (square-root) map of the histograms first: measured 82.72 %.
    let root = run(Some(0.5));
    assert!(
        root.mean_class_accuracy > 0.80 && root.mean_class_accuracy > r.mean_class_accuracy + 0.01,
        "SP-CENTRIST + SVM with the Hellinger map {:.4} (without: {:.4})\n{}",
        root.mean_class_accuracy,
        r.mean_class_accuracy,
        root.table()
    );
}

#[test]
fn crfh_chi_square_svm_separates_five_scene_classes() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let five: Vec<String> = ["Coast", "Forest", "Highway", "Kitchen", "Office"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let split = ImageSet::presplit(&data.join("scene15")).unwrap().unwrap();
    let (train, test) = (
        split.train.restrict(&five).unwrap(),
        split.test.restrict(&five).unwrap(),
    );
    let params = TrainParams::svm(
        Descriptor::Crfh(CrfhParams::parse("Lxx(8,28)+Lxy(8,28)+Lyy(8,28)").unwrap()),
        FeatureSpec::default(),
        Kernel::ChiSquare { gamma: 1.0 },
        100.0,
        None,
    );
    let model = Model::train_set(&params, &train, &NoProgress).unwrap();
    let r = evaluate_images(&model, &test, &NoProgress)
        .unwrap()
        .report();
    // Measured 76.33 % (the CLI with --classes Coast,Forest,Highway,Kitchen,Office; chance 20 %).
    assert!(
        r.mean_class_accuracy > 0.72,
        "CRFH + chi2 on five 15-scene classes {:.4}\n{}",
        r.mean_class_accuracy,
        r.table()
    );
}

#[test]
fn centrist_beats_sift_in_the_vpc_pipeline_on_scene15() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let split = ImageSet::presplit(&data.join("scene15")).unwrap().unwrap();
    let run = |descriptor| {
        let params = TrainParams {
            descriptor,
            ..TrainParams::default()
        };
        let model = Model::train_set(&params, &split.train, &NoProgress).unwrap();
        evaluate_images(&model, &split.test, &NoProgress)
            .unwrap()
            .report()
            .mean_class_accuracy
    };
    let sift = run(Descriptor::SpatialSift(SiftParams::default()));
    let centrist = run(TrainParams::default().descriptor);
    // Measured 54.69 % (SIFT) and 62.06 % (CENTRIST): the VPC paper's ~7-point gap.
    assert!(sift > 0.51, "SIFT per sub-window {sift:.4}");
    assert!(
        centrist > sift + 0.04,
        "CENTRIST {centrist:.4} vs SIFT {sift:.4}"
    );
}

#[test]
fn a_combination_decodes_once_and_describes_each_part_as_the_part_alone() {
    let Some(data) = common::data_dir() else {
        return;
    };
    // A colour JPEG (rooms6), so grey and colour readings differ.
    let file = data.join("rooms6/train/kitchen/00000001.jpg");
    let loader = placekit::vision::decode::ImageLoader {
        width: Some(160),
        ..Default::default()
    };
    let parts = vec![
        Descriptor::PyramidCentrist(placekit::vision::pyramid::PyramidParams::default()),
        Descriptor::Crfh(CrfhParams::parse("Lxx(2,12)+Lyy(2,12)+C1(2,6)").unwrap()),
        Descriptor::Gist(placekit::vision::gist::GistParams::default()),
    ];
    for mirror in [false, true] {
        let combined = placekit::Describer::new(&Descriptor::Combination(parts.clone()))
            .unwrap()
            .describe_file_as(&loader, &file, mirror)
            .unwrap();
        let placekit::Description::Parts(got) = combined else {
            panic!("a combination describes into parts");
        };
        for (part, got) in parts.iter().zip(&got) {
            let alone = placekit::Describer::new(part)
                .unwrap()
                .describe_file_as(&loader, &file, mirror)
                .unwrap();
            assert_eq!(&alone, got, "{part:?}, mirror {mirror}");
        }
    }
}
