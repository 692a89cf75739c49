//! End-to-end checks of the VPC pipeline on real images (`../shared/data`): accuracy floors a
//! few points under what `docs/experiments.md` reports, so that a broken stage fails them.
//! Chance is 1/15 = 6.7 % on 15-scene, 1/6 = 16.7 % on rooms6, 1/5 = 20 % on the tour.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use placekit::eval::dataset::tour::{build_tour, TourParams};
use placekit::eval::dataset::{ImageSet, Sequence};
use placekit::experiment::{self, evaluate_images};
use placekit::{model_file, Model, NoProgress, TrainParams};

const VPC_CLASSES: [&str; 5] = [
    "bedroom",
    "bathroom",
    "kitchen",
    "living_room",
    "dining_room",
];

fn vpc_classes() -> Vec<String> {
    VPC_CLASSES.iter().map(|s| s.to_string()).collect()
}

/// `rooms6/<split>` restricted to the five VPC categories.
fn rooms5(data: &std::path::Path, split: &str) -> ImageSet {
    ImageSet::from_class_folders(&data.join("rooms6").join(split))
        .unwrap()
        .restrict(&vpc_classes())
        .unwrap()
}

/// The Home1 virtual tour: its real timeline filled with `rooms6/test` photographs (seed 1).
fn home1_tour(data: &std::path::Path) -> Sequence {
    let timeline = Sequence::read(&data.join("sequences/vpc-labels/Home1/label.txt")).unwrap();
    assert_eq!(timeline.len(), 5925 + 1677 + 2391);
    let images = ImageSet::from_class_folders(&data.join("rooms6/test")).unwrap();
    build_tour(
        &timeline,
        &images,
        &TourParams {
            seed: 1,
            ..TourParams::default()
        },
    )
    .unwrap()
}

#[test]
fn scene15_spatial_centrist_naive_bayes_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let split = ImageSet::presplit(&data.join("scene15")).unwrap().unwrap();
    assert_eq!(split.train.items.len(), 1500);
    assert_eq!(split.test.items.len(), 2985);
    let model = Model::train_set(&TrainParams::default(), &split.train, &NoProgress).unwrap();
    let c = evaluate_images(&model, &split.test, &NoProgress).unwrap();
    let r = c.report();
    // Measured 62.06 % (seed 0; 61.5-62.1 % over seeds 0-2).
    assert!(
        r.mean_class_accuracy > 0.58,
        "15-scene mean class accuracy {:.4}\n{}",
        r.mean_class_accuracy,
        r.table()
    );
    // Every class is learnt, none collapses to chance.
    for (name, s) in &r.per_class {
        assert!(
            s.accuracy.unwrap_or(0.0) > 0.15,
            "class {name} at {:?}",
            s.accuracy
        );
    }
}

#[test]
fn rooms6_spatial_centrist_naive_bayes_beats_floor() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let split = ImageSet::presplit(&data.join("rooms6")).unwrap().unwrap();
    let model = Model::train_set(&TrainParams::default(), &split.train, &NoProgress).unwrap();
    let r = evaluate_images(&model, &split.test, &NoProgress)
        .unwrap()
        .report();
    // Measured 37.67 % on 6 classes.
    assert!(
        r.mean_class_accuracy > 0.33,
        "rooms6 mean class accuracy {:.4}\n{}",
        r.mean_class_accuracy,
        r.table()
    );
}

#[test]
fn bayesian_filter_improves_the_home1_virtual_tour() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let model = Model::train_set(
        &TrainParams::default(),
        &rooms5(&data, "train"),
        &NoProgress,
    )
    .unwrap();
    let tour = home1_tour(&data);
    let run = experiment::run(&model, &tour, None, &NoProgress).unwrap();
    let (u, f) = (run.unfiltered.report(), run.filtered.report());
    // Scored frames: the five VPC categories of Home1's timeline.
    assert_eq!(u.frames, 3859);
    // Measured 40.64 % without and 66.43 % with the filter.
    assert!(
        u.mean_class_accuracy > 0.35,
        "unfiltered {:.4}",
        u.mean_class_accuracy
    );
    assert!(
        f.mean_class_accuracy > u.mean_class_accuracy + 0.15,
        "the filter must improve the tour: {:.4} -> {:.4}",
        u.mean_class_accuracy,
        f.mean_class_accuracy
    );
}

#[test]
fn training_is_bit_identical_whatever_the_thread_count() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let set = ImageSet::from_class_folders(&data.join("rooms6/train")).unwrap();
    // 40 images per class keep this quick; K = 20 codewords.
    let small = set.split(0.0, Some(40), 3).unwrap().train;
    let mut p = TrainParams::default();
    p.kmeans_mut().unwrap().k = 20;
    p.kmeans_mut().unwrap().seed = 42;
    let train_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            model_file::to_bytes(&Model::train_set(&p, &small, &NoProgress).unwrap()).unwrap()
        })
    };
    let one = train_with(1);
    assert_eq!(one, train_with(2));
    assert_eq!(one, train_with(3));
    // A different seed gives a different model.
    p.kmeans_mut().unwrap().seed = 43;
    let other = model_file::to_bytes(&Model::train_set(&p, &small, &NoProgress).unwrap()).unwrap();
    assert_ne!(one, other);
}

#[test]
fn all_real_label_files_parse() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let mut homes = 0;
    for h in 1..=6 {
        let p = data.join(format!("sequences/vpc-labels/Home{h}/label.txt"));
        let s = Sequence::read(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.len() > 1000, "{}", p.display());
        let scored = s
            .frames
            .iter()
            .filter(|f| f.label.as_deref().is_some_and(|l| VPC_CLASSES.contains(&l)))
            .count();
        assert!(
            scored > 500,
            "{}: {scored} frames of the 5 categories",
            p.display()
        );
        homes += 1;
    }
    assert_eq!(homes, 6);
    let cold = data.join("sequences/cold-labels");
    let mut sequences = 0;
    for lab in std::fs::read_dir(&cold).unwrap() {
        for seq in std::fs::read_dir(lab.unwrap().path()).unwrap() {
            let p = seq.unwrap().path().join("localization/places.lst");
            let s = Sequence::read(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                (858..=2815).contains(&s.len()),
                "{}: {} frames",
                p.display(),
                s.len()
            );
            assert!(s
                .frames
                .iter()
                .all(|f| f.label.is_some() && f.time.is_some()));
            // Time stamps increase.
            assert!(s.frames.windows(2).all(|w| w[0].time <= w[1].time));
            sequences += 1;
        }
    }
    assert_eq!(sequences, 9);
}

#[test]
fn real_jpegs_decode_to_the_documented_sizes() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let loader = placekit::vision::decode::ImageLoader::default();
    let set = ImageSet::from_class_folders(&data.join("rooms6/test")).unwrap();
    let img = loader.load_gray(&set.items[0].path).unwrap();
    assert_eq!((img.width(), img.height()), (256, 256));
    // Colour photographs have varied grey levels after BT.601 conversion.
    let distinct = {
        let mut seen = [false; 256];
        img.as_slice().iter().for_each(|&v| seen[v as usize] = true);
        seen.iter().filter(|&&s| s).count()
    };
    assert!(distinct > 50);
}

/// Temporal Bag-of-Words on real photographs: colour GIST (4 scales x 6 orientations) ->
/// PCA 80 -> 10x10 toroidal SOM -> naive Bayes, then the window on the Home1 tour.
///
/// The tour figures depend much on the map's seed (on this tour, in a one-off sweep of SOM
/// seeds 0..7 on 2026-12-15: oracle reset at L = ∞ from 76 to 93 %, L = 50 from 72 to 83 %;
/// docs/experiments.md has the six homes, with its command), and as much on any change in
/// the descriptors' last bits, which sends the online training elsewhere: the tour floors
/// hold for the means over seeds 0, 1, 2.
#[test]
fn temporal_bag_of_words_on_rooms_and_the_home1_tour() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let (train, test) = (rooms5(&data, "train"), rooms5(&data, "test"));
    let tour = home1_tour(&data);
    use placekit::temporal::{ResetMode, WindowParams};
    let window = |length, reset| placekit::TemporalModel::Window(WindowParams { length, reset });
    let settings = [
        window(Some(1), ResetMode::None),
        window(Some(50), ResetMode::None),
        window(None, ResetMode::None),
        window(None, ResetMode::Oracle),
        window(None, ResetMode::Automatic(Default::default())),
    ];
    let seeds = [0u64, 1, 2];
    let mut mean = [0f64; 5];
    for seed in seeds {
        let mut params = TrainParams::temporal_bag_of_words(10, None);
        if let placekit::CodebookSpec::Som { som, .. } = &mut params.codebook {
            som.seed = seed;
        }
        let model = Model::train_set(&params, &train, &NoProgress).unwrap();
        if seed == 0 {
            let single = evaluate_images(&model, &test, &NoProgress)
                .unwrap()
                .report();
            // Measured 37.60 % on these 5 classes (chance 20 %; 36.2 to 40.6 % over seeds 0..7).
            assert!(
                single.mean_class_accuracy > 0.30,
                "single frames {:.4}\n{}",
                single.mean_class_accuracy,
                single.table()
            );
            // Round trip with PCA and SOM inside.
            let bytes = model_file::to_bytes(&model).unwrap();
            assert_eq!(
                model_file::from_bytes(&bytes, std::path::Path::new("m")).unwrap(),
                model
            );
        }
        let lls = placekit::frames::LabelledFrames::Images(&tour)
            .log_likelihoods(&model, &NoProgress)
            .unwrap();
        let scores: Vec<f64> = settings
            .iter()
            .map(|t| {
                let mut m = model.clone();
                m.set_temporal(t.clone()).unwrap();
                placekit::experiment::integrate_sequence(&m, &tour, &lls, None)
                    .unwrap()
                    .filtered
                    .mean_class_accuracy()
            })
            .collect();
        eprintln!(
            "TBoW Home1 tour, SOM seed {seed}: L=1 {:.4}, L=50 {:.4}, L=inf none {:.4}, oracle {:.4}, auto {:.4}",
            scores[0], scores[1], scores[2], scores[3], scores[4]
        );
        for (m, s) in mean.iter_mut().zip(&scores) {
            *m += s / seeds.len() as f64;
        }
    }
    let [l1, l50, inf_none, inf_oracle, inf_auto] = mean;
    // Measured means over seeds 0, 1, 2: L=1 38.14 %, L=50 81.37 %, L=inf 30.81 % without
    // reset, 90.74 % with the oracle reset, 78.09 % with the automatic one. The floors hold
    // for the means of the three worst seeds of 0..7 too, figure by figure (L=50 over L=1 by 0.35, automatic
    // over no reset by 0.33, oracle 79.4 %); a window that does not integrate, or a reset
    // that never fires, fails them by far.
    assert!(l50 > l1 + 0.25, "L=50 {l50:.4} vs L=1 {l1:.4}");
    assert!(inf_oracle > 0.75, "oracle reset {inf_oracle:.4}");
    assert!(
        inf_auto > inf_none + 0.25,
        "automatic reset {inf_auto:.4} vs none {inf_none:.4}"
    );
}
