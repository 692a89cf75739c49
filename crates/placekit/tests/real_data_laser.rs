//! The laser pipeline end to end: accuracy floors a few points under what
//! `docs/experiments.md` reports (section 5), so that a broken stage fails them, and the
//! determinism of training across thread counts. Chance is 1/3 on the Freiburg 079 classes,
//! 1/4 on the Domestic Rooms categories.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod b79;
mod common;

use placekit::eval::dataset::ScanSet;
use placekit::experiment::{self, train_scan_set};
use placekit::exploratory::{exploratory, ExploratoryParams, RoomDecision};
use placekit::laser::sensor::SensorModel;
use placekit::laser::simulate::{simulate_rooms, RoomsParams};
use placekit::laser::tour::TourParams;
use placekit::laser::world::floorplan::{self, FloorplanParams};
use placekit::learn::svm::{Kernel, SmoParams, SvmParams};
use placekit::{
    model_file, ClassifierSpec, FeatureSpec, GridSpec, NoProgress, SvmSpec, TrainParams,
};

/// The 079 log, labelled; the scans with x below the median pose, and the others.
fn b79_halves(data: &std::path::Path) -> (ScanSet, ScanSet) {
    b79::median_halves(&b79::freiburg_079(data))
}

#[test]
fn freiburg_079_single_shot_mozos_adaboost_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let (train, test) = b79_halves(&data);
    let classes = train.classes(None).unwrap();
    assert_eq!(classes.names(), ["corridor", "doorway", "room"]);
    let model = train_scan_set(
        &TrainParams::mozos_adaboost(),
        &train,
        &classes,
        1,
        &NoProgress,
    )
    .unwrap();
    let run = experiment::run(&model, &test, None, &NoProgress).unwrap();
    let single = run.unfiltered.report();
    let filtered = run.filtered.report();
    // Measured: 88.61 % of the test scans single-shot, 91.28 % with the Bayes filter (87.60 /
    // 90.11 % with shuffled validation folds before issue 25; doorways are rare and hard, as
    // in Mozos et al.).
    assert!(single.overall_accuracy > 0.84, "{}", single.table());
    assert!(single.mean_class_accuracy > 0.60, "{}", single.table());
    assert!(
        filtered.overall_accuracy > single.overall_accuracy,
        "{}",
        filtered.table()
    );
    // The model file round trip keeps every decision.
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("b79.placekit");
    model_file::save(&model, &path).unwrap();
    let again = model_file::load(&path).unwrap();
    assert_eq!(again, model);
    let again_run = experiment::run(&again, &test, None, &NoProgress).unwrap();
    assert_eq!(again_run.unfiltered, run.unfiltered);
}

/// Room tours of the first `n` R2V plans (Hokuyo, doors closed, `scans` per room).
fn r2v_rooms(data: &std::path::Path, n: usize, scans: usize) -> ScanSet {
    let mut plans = Vec::new();
    let mut stack = vec![data.join("laser/floorplans-r2v/plans")];
    while let Some(dir) = stack.pop() {
        let mut entries: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries.into_iter().rev() {
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "txt") {
                plans.push(p);
            }
        }
    }
    let mut set = ScanSet::default();
    let params = RoomsParams {
        categories: ["living_room", "corridor", "bathroom", "bedroom"]
            .map(String::from)
            .to_vec(),
        sensor: SensorModel::hokuyo_urg04lx(),
        tour: TourParams {
            scans: Some(scans),
            seed: 1,
            ..TourParams::default()
        },
        ..RoomsParams::default()
    };
    for plan in plans.iter().take(n) {
        let Ok(mut world) = floorplan::load(plan, &FloorplanParams::default()) else {
            continue;
        };
        for room in simulate_rooms(&mut world, &params).unwrap().0 {
            let g = set.groups.len();
            set.groups
                .push(format!("{}/{}", plan.display(), room.region));
            for row in room.rows {
                set.scans.push(row.scan);
                set.labels.push(Some(row.room));
                set.group.push(g);
            }
        }
    }
    set
}

#[test]
fn exploratory_rc_on_simulated_apartments_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let set = r2v_rooms(&data, 60, 60);
    let classes = set.classes(None).unwrap();
    assert_eq!(classes.len(), 4);
    let params = TrainParams {
        classifier: ClassifierSpec::Svm(Box::new(SvmSpec {
            svm: SvmParams {
                smo: SmoParams {
                    kernel: Kernel::Linear,
                    ..SmoParams::default()
                },
                ..SvmParams::default()
            },
            search: Some(GridSpec {
                cs: vec![0.1, 10.0, 1000.0],
                gammas: vec![1.0],
                relative_gamma: false,
                folds: 4,
                fold_scheme: placekit::learn::svm::cross_validation::FoldScheme::Blocks,
                cv_score: placekit::learn::svm::cross_validation::CvScore::Posteriors,
                c_rule: placekit::learn::svm::cross_validation::CRule::Best,
            }),
            part_kernels: Vec::new(),
        })),
        codebook: placekit::CodebookSpec::Features(FeatureSpec {
            scale: true,
            ..FeatureSpec::default()
        }),
        ..TrainParams::mozos_adaboost()
    };
    let ep = ExploratoryParams {
        trials: 30,
        decision: RoomDecision::Summary,
        ..ExploratoryParams::default()
    };
    let r = exploratory(&params, &set, &classes, &ep, &NoProgress).unwrap();
    // 1000 trials on the 357 rooms of 120 plans give 84 % (docs/experiments.md); 60 plans,
    // 60 scans per room and 30 trials land near it.
    assert!(r.accuracy.0 > 0.70, "{}", r.table());
    assert!(r.mean_success_rate.0 > 0.55, "{}", r.table());
    assert_eq!(r.trials.len(), 30);
}

#[test]
fn boosted_training_is_the_same_whatever_the_thread_count() {
    // Generated apartments: no data needed.
    let mut scans = Vec::new();
    let mut labels = Vec::new();
    let classes = placekit::core::ClassSet::new(
        placekit::laser::world::generated::CATEGORIES
            .map(String::from)
            .to_vec(),
    )
    .unwrap();
    for a in 0..3u64 {
        let p = FloorplanParams {
            scale: Some(1.0),
            ..FloorplanParams::default()
        };
        let mut w =
            floorplan::build(&placekit::laser::world::generated::apartment(a), "a", &p).unwrap();
        let rp = RoomsParams {
            tour: TourParams {
                scans: Some(100),
                seed: a,
                ..TourParams::default()
            },
            ..RoomsParams::default()
        };
        for room in simulate_rooms(&mut w, &rp).unwrap().0 {
            for row in room.rows {
                labels.push(classes.index_of(&row.room).unwrap());
                scans.push(row.scan);
            }
        }
    }
    let refs: Vec<&placekit::laser::Scan> = scans.iter().collect();
    let train = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let m = placekit::Model::train_scans(
                &TrainParams::mozos_adaboost(),
                classes.clone(),
                &refs,
                &labels,
                &NoProgress,
            )
            .unwrap();
            model_file::to_bytes(&m).unwrap()
        })
    };
    assert_eq!(train(1), train(2));
    // The part library too (its histograms are summed over chunks of images in parallel).
    let learn = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            placekit::laser::shop::PartLibrary::learn(
                &refs,
                &placekit::laser::shop::LibraryParams::up_to(3, 50),
            )
            .unwrap()
        })
    };
    assert_eq!(learn(1), learn(2));
}

#[test]
fn freiburg_079_single_shot_long_range_hoc_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let (train, test) = b79_halves(&data);
    let classes = train.classes(None).unwrap();
    // The part library learned from every 4th training scan, long-range images (30 m).
    let mut lp = placekit::laser::shop::LibraryParams::up_to(3, 200);
    lp.image = placekit::laser::shop::image::ImageParams::for_range(true);
    let lib_scans: Vec<&placekit::laser::Scan> = train.scans.iter().step_by(4).collect();
    let lib = placekit::laser::shop::PartLibrary::learn(&lib_scans, &lp).unwrap();
    assert_eq!(lib.sizes(), [18, 12, 200]);
    let params = TrainParams::hoc_linear_svm(lib, 3, true);
    let model = train_scan_set(&params, &train, &classes, 2, &NoProgress).unwrap();
    let run = experiment::run(&model, &test, None, &NoProgress).unwrap();
    let single = run.unfiltered.report();
    // docs/experiments.md quotes this table (run with --nocapture).
    eprintln!(
        "long-range HoC, layer 3, library from the training half:\n{}",
        single.table()
    );
    // Measured 2026-12-22: 76.71 % of the test scans (72.41 % with 10.5 m images and no
    // square root, 75.13 % before issue 25's fixes; Mozos + AdaBoost: 88.61 %; Uršič et al.
    // report 98.32 % on their split of this building: docs/experiments.md says what does
    // not reproduce).
    assert!(single.overall_accuracy > 0.74, "{}", single.table());
    // Layer 1 (edges, no library): measured 90.40 %, above the point counts (90.03 % by the
    // CLI) and Mozos + AdaBoost; 79.51 % before issue 25's fixes.
    let l1 = TrainParams::hoc_linear_svm(
        placekit::laser::shop::PartLibrary::layer1_only(lp.image.clone(), Default::default()),
        1,
        true,
    );
    let model = train_scan_set(&l1, &train, &classes, 2, &NoProgress).unwrap();
    let single = experiment::run(&model, &test, None, &NoProgress)
        .unwrap()
        .unfiltered
        .report();
    eprintln!("long-range HoC, layer 1:\n{}", single.table());
    assert!(single.overall_accuracy > 0.87, "{}", single.table());
    // Mozos features and the layer-1 HoC together (concatenated, the HoC part square-rooted,
    // one linear SVM: the laser defaults of `--descriptor combination --combine mozos,hoc`):
    // measured 91.15 %, above either alone.
    let config = placekit::config::TrainConfig {
        describe: placekit::config::DescriptorConfig {
            descriptor: Some(placekit::spec::DescriptorChoice::Combination),
            combine: vec![
                placekit::spec::DescriptorChoice::Mozos,
                placekit::spec::DescriptorChoice::Hoc,
            ],
            hoc_layer: 1,
            hoc_long_range: true,
            ..Default::default()
        },
        ..Default::default()
    };
    let frames = experiment::TrainingFrames::Scans {
        set: &train,
        classes: &classes,
        stride: 2,
    };
    let (model, _) = experiment::train_configured(&config, frames, &NoProgress).unwrap();
    let both = experiment::run(&model, &test, None, &NoProgress)
        .unwrap()
        .unfiltered
        .report();
    eprintln!("Mozos + HoC layer 1:\n{}", both.table());
    assert!(
        both.overall_accuracy > single.overall_accuracy - 0.01,
        "{}",
        both.table()
    );
    assert!(both.overall_accuracy > 0.89, "{}", both.table());
}
