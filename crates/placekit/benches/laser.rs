//! The laser pipeline per scan, single thread: simulating a 683-beam Hokuyo URG-04LX scan by
//! raycasting (in the Freiburg 101 labelled map when ../shared/data is there, and in a
//! generated apartment), Mozos et al.'s features, the boosted classifier's probabilities, and
//! the whole frame step (features + boosting + Bayesian filter); the Histogram of
//! Compositions (scan image + layer 1, inference to layer 3 with 200 parts, the whole HoC);
//! then the real Freiburg 079
//! log (4 791 SICK scans) classified with the filter, in one call, and its text read (the
//! inflate and the parse, per byte, against the standard library's split-and-parse and a
//! count of its lines). The baseline row is one pass summing a scan's ranges (the memory
//! floor of anything that reads a scan).
//!
//! Run: `cargo bench -p placekit --bench laser`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod laser_models;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use laser_models::{model, room_tours};
use placekit::eval::dataset::ScanSet;
use placekit::experiment::{self, train_scan_set};
use placekit::laser::io::carmen::{self, CarmenOptions};
use placekit::laser::sensor::SensorModel;
use placekit::laser::world::{floorplan, generated, labelled_map, World};
use placekit::laser::{Pose, Scan};
use placekit::{NoProgress, TrainParams};
use placekit_core::SplitMix64;

fn data() -> std::path::PathBuf {
    std::env::var_os("PLACEKIT_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
        })
}

/// 64 seeded poses where a 0.2 m robot fits.
fn poses(world: &World) -> Vec<Pose> {
    let mut cells = Vec::new();
    for j in 0..world.height() {
        for i in 0..world.width() {
            if world.fits(world.cell_centre(i, j).0, world.cell_centre(i, j).1, 0.2) {
                cells.push(world.cell_centre(i, j));
            }
        }
    }
    let mut g = SplitMix64::new(1);
    (0..64)
        .map(|_| {
            let (x, y) = cells[g.below(cells.len())];
            Pose::new(x, y, g.uniform(-3.1, 3.1))
        })
        .collect()
}

fn apartment() -> World {
    let p = floorplan::FloorplanParams {
        scale: Some(1.0),
        ..Default::default()
    };
    let mut w = floorplan::build(&generated::apartment(7), "a", &p).unwrap();
    w.set_doors_open(true);
    w
}

fn bench(c: &mut Criterion) {
    let sensor = SensorModel::hokuyo_urg04lx();
    let mut group = c.benchmark_group("laser_per_scan");
    group.throughput(Throughput::Elements(1));
    let apt = apartment();
    let apt_poses = poses(&apt);
    let scans: Vec<Scan> = {
        let mut g = SplitMix64::new(2);
        apt_poses
            .iter()
            .map(|&p| apt.scan(p, &sensor, 0.0, &mut g).unwrap())
            .collect()
    };
    let mut k = 0;
    group.bench_function("baseline_sum_of_ranges", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            black_box(&scans[k])
                .ranges()
                .iter()
                .filter(|r| r.is_finite())
                .sum::<f32>()
        })
    });
    let mut g = SplitMix64::new(3);
    group.bench_function("raycast_hokuyo_generated_apartment", |b| {
        b.iter(|| {
            k = (k + 1) % apt_poses.len();
            apt.scan(black_box(apt_poses[k]), &sensor, 0.0, &mut g)
                .unwrap()
        })
    });
    let map = data().join("laser/labelled-maps-ipa/place-labelled/training_Fr101.png");
    if let Ok(mut fr101) = labelled_map::load(&map, labelled_map::IPA_RESOLUTION) {
        fr101.set_doors_open(true);
        let fr_poses = poses(&fr101);
        group.bench_function("raycast_hokuyo_fr101_map", |b| {
            b.iter(|| {
                k = (k + 1) % fr_poses.len();
                fr101
                    .scan(black_box(fr_poses[k]), &sensor, 0.0, &mut g)
                    .unwrap()
            })
        });
    }
    let features = placekit::laser::features::MozosParams::default();
    group.bench_function("mozos_features_683", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            features.describe(black_box(&scans[k])).unwrap()
        })
    });
    // The first implementation, kept as the tests' oracle: the same scans, in the same run.
    group.bench_function("mozos_features_683_reference", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            placekit::laser::features::reference::describe_reference(
                &features,
                black_box(&scans[k]),
            )
            .unwrap()
        })
    });
    // The Histogram of Compositions on a layer-3 library of 200 parts learned from room tours
    // of generated apartments.
    let lib = {
        let tours = room_tours(20..32);
        let refs: Vec<&Scan> = tours.scans.iter().step_by(4).collect();
        placekit::laser::shop::PartLibrary::learn(
            &refs,
            &placekit::laser::shop::LibraryParams::up_to(3, 200),
        )
        .unwrap()
    };
    let bank = placekit::laser::shop::layer1::GaborBank::new(&lib.layer1);
    group.bench_function("image_and_layer1", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            let img =
                placekit::laser::shop::image::ScanImage::draw(black_box(&scans[k]), &lib.image)
                    .unwrap();
            bank.parts(&img).len()
        })
    });
    group.bench_function("infer_layer3_200_parts", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            lib.infer(black_box(&scans[k]), 3).unwrap().len()
        })
    });
    let hoc3 = placekit::laser::hoc::HocParams {
        layer: 3,
        long_range: false,
        ..placekit::laser::hoc::HocParams::default()
    };
    group.bench_function("hoc_layer3", |b| {
        b.iter(|| {
            k = (k + 1) % scans.len();
            placekit::laser::hoc::describe(&lib, &hoc3, black_box(&scans[k])).unwrap()
        })
    });
    let (m, test) = model();
    let placekit::Classifier::Boost(boost) = m.classifier() else {
        panic!("a boosted model")
    };
    let vectors: Vec<Vec<f32>> = test.iter().map(|s| features.describe(s).unwrap()).collect();
    group.bench_function("boost_probabilities", |b| {
        b.iter(|| {
            k = (k + 1) % vectors.len();
            boost.probabilities(black_box(&vectors[k])).unwrap()
        })
    });
    let mut stream = m.stream().unwrap();
    group.bench_function("frame_step", |b| {
        b.iter(|| {
            k = (k + 1) % test.len();
            stream.push_scan(black_box(&test[k])).unwrap().filtered
        })
    });
    group.finish();

    // The real 079 log through a model of its own geometry, with the Bayes filter.
    let dir = data().join("laser/carmen");
    if let Ok(log) = ScanSet::from_carmen(
        &dir.join("freiburg-079-corrected.log.gz"),
        Some(&dir.join("freiburg-079-place-labels.csv")),
        CarmenOptions::default(),
    ) {
        let classes = log.classes(None).unwrap();
        let half: Vec<usize> = (0..log.len()).step_by(2).collect();
        let m = train_scan_set(
            &TrainParams::mozos_adaboost(),
            &log.select(&half),
            &classes,
            1,
            &NoProgress,
        )
        .unwrap();
        let mut group = c.benchmark_group("freiburg_079_log");
        group.sample_size(10);
        group.throughput(Throughput::Elements(log.len() as u64));
        group.bench_function("classify_4791_scans_with_filter", |b| {
            b.iter(|| {
                experiment::run(&m, black_box(&log), None, &NoProgress)
                    .unwrap()
                    .filtered
                    .total()
            })
        });
        group.finish();
        text_of_the_log(c, &dir, &m);
    }
}

/// Reading the 079 log (issue 30, item 2), per byte of its text: the gzip inflate, the
/// parse, the standard library's split-and-parse of every field as the baseline, the memory
/// floor (counting its lines); the features of all its scans, and the whole log read, parsed
/// and classified with the filter, whose ratio is what reading costs on top.
fn text_of_the_log(c: &mut Criterion, dir: &std::path::Path, m: &placekit::Model) {
    let gz = dir.join("freiburg-079-corrected.log.gz");
    if let Ok(text) = placekit::laser::io::read_text(&gz) {
        let log = carmen::parse(&text, &gz, CarmenOptions::default()).unwrap();
        let mut group = c.benchmark_group("freiburg_079_text");
        group.sample_size(10);
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_function("baseline_count_lines", |b| {
            b.iter(|| black_box(&text).lines().count())
        });
        group.bench_function("split_whitespace_and_parse_every_field", |b| {
            b.iter(|| {
                let mut sum = 0f32;
                for line in black_box(&text).lines() {
                    for f in line.split_whitespace() {
                        sum += f.parse::<f32>().unwrap_or(0.0);
                    }
                }
                sum
            })
        });
        group.bench_function("carmen_parse", |b| {
            b.iter(|| {
                carmen::parse(black_box(&text), &gz, CarmenOptions::default())
                    .unwrap()
                    .scans
                    .len()
            })
        });
        group.bench_function("read_gz_text", |b| {
            b.iter(|| {
                placekit::laser::io::read_text(black_box(&gz))
                    .unwrap()
                    .len()
            })
        });
        let mozos = placekit::laser::features::MozosParams::default();
        group.bench_function("mozos_features_of_every_scan", |b| {
            b.iter(|| {
                log.scans
                    .iter()
                    .map(|s| mozos.describe(black_box(s)).unwrap()[0])
                    .sum::<f32>()
            })
        });
        // On one thread, as the features' row above (the features are computed in parallel
        // otherwise).
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        group.bench_function("read_parse_classify_with_filter", |b| {
            b.iter(|| {
                one.install(|| {
                    let log = ScanSet::from_carmen(black_box(&gz), None, CarmenOptions::default())
                        .unwrap();
                    experiment::run(m, &log, None, &NoProgress)
                        .unwrap()
                        .filtered
                        .total()
                })
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
