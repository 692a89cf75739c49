//! A model over one topic of a bag written by the library itself (`ros2::sensor_bag`): the
//! answers are the stream's own on the same images, the beliefs read back carry them, a
//! damaged frame is reported and skipped (or ends a strict run), and a topic of the other
//! sense is refused.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use placekit::bag_run::{classify_topic, BagRunOptions};
use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::ros2::sensor_bag::{write_images, write_scans, ImageEncoding};
use placekit::ros2::{BagReader, BagWriter, BeliefWriter};

fn small_model(world: &SyntheticWorld) -> placekit::Model {
    let train = world.training_set(6, 0.0).unwrap();
    let mut params = placekit::TrainParams::default();
    params.kmeans_mut().unwrap().k = 3;
    placekit::Model::train_images(&params, world.classes(), &train, &placekit::NoProgress).unwrap()
}

#[test]
fn a_bag_topic_is_classified_as_the_stream_classifies_its_images() {
    let dir = tempfile::tempdir().unwrap();
    let world = SyntheticWorld::new(7);
    let model = small_model(&world);
    let mut paths: Vec<PathBuf> = Vec::new();
    let mut expected = Vec::new();
    let mut stream = model.stream().unwrap();
    for i in 0..6 {
        let g = world.image(i % 3, 500 + i as u64).unwrap();
        let p = dir.path().join(format!("{i}.png"));
        image::GrayImage::from_raw(g.width() as u32, g.height() as u32, g.as_slice().to_vec())
            .unwrap()
            .save(&p)
            .unwrap();
        expected.push(stream.push(&g).unwrap());
        paths.push(p);
    }
    // A file that is not an image, in the middle of the run.
    let junk = dir.path().join("junk.png");
    std::fs::write(&junk, b"\x89PNG not really").unwrap();
    let mut with_junk: Vec<&std::path::Path> = paths.iter().map(|p| p.as_path()).collect();
    with_junk.insert(3, &junk);

    let bag = dir.path().join("images.mcap");
    let mut w = BagWriter::new(&bag).unwrap();
    let n = write_images(
        &mut w,
        "/camera/image_raw/compressed",
        "cam",
        with_junk.iter().copied(),
        (1_700_000_000.0, 5.0),
        ImageEncoding::Compressed,
    )
    .unwrap();
    w.finish().unwrap();
    assert_eq!(n, 7);

    let beliefs = dir.path().join("beliefs.mcap");
    let mut names = Vec::new();
    let mut errors = 0;
    let run = classify_topic::<placekit::core::Error>(
        &model,
        &bag,
        "/camera/image_raw/compressed",
        &BagRunOptions {
            keep_outputs: true,
            ..BagRunOptions::default()
        },
        Some(BeliefWriter::new(&beliefs, "/place").unwrap()),
        |a| {
            match a.output {
                Ok(_) => names.push(a.name),
                Err(_) => errors += 1,
            }
            Ok(())
        },
    )
    .unwrap();
    assert!(run.failure.is_none());
    assert_eq!(errors, 1);
    // The junk frame breaks no stream: the others are the stream's own answers, in order.
    assert_eq!(run.outputs, expected);
    assert!(
        names[0].ends_with("images.mcap#t=1700000000.000000000"),
        "{}",
        names[0]
    );
    assert!(
        names[1].ends_with("#t=1700000000.200000000"),
        "{}",
        names[1]
    );
    let written: Vec<_> = BagReader::open(&beliefs)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    assert_eq!(written.len(), 6);

    // Strict: the junk frame ends the run; what came before it is kept.
    let strict = BagRunOptions {
        strict: true,
        ..BagRunOptions::default()
    };
    let run = classify_topic::<placekit::core::Error>(
        &model,
        &bag,
        "/camera/image_raw/compressed",
        &strict,
        None,
        |_| Ok(()),
    )
    .unwrap();
    assert_eq!(run.classified, 3);
    assert!(run.outputs.is_empty());
    assert!(run.failure.is_some());

    // A scan topic for a camera model: one named error, nothing classified.
    let scans_bag = dir.path().join("scans.mcap");
    let mut w = BagWriter::new(&scans_bag).unwrap();
    let geometry = placekit::laser::ScanGeometry {
        beams: 181,
        start_angle: -std::f32::consts::FRAC_PI_2,
        angle_step: std::f32::consts::PI / 180.0,
        max_range: 30.0,
    };
    let scans: Vec<_> = (0..3)
        .map(|i| {
            placekit::laser::Scan::new(vec![2.5; 181], geometry, i as f64 * 0.1, None).unwrap()
        })
        .collect();
    write_scans(&mut w, "/scan", "laser", &scans).unwrap();
    w.finish().unwrap();
    let run = classify_topic::<placekit::core::Error>(
        &model,
        &scans_bag,
        "/scan",
        &BagRunOptions::default(),
        None,
        |_| Ok(()),
    )
    .unwrap();
    let e = run.failure.unwrap().to_string();
    assert!(
        e.contains("carries laser scans") && e.contains("the model reads images"),
        "{e}"
    );
    assert_eq!(run.classified, 0);
}
