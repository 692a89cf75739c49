//! A long two-topic bag (10^5 messages: a camera at 5 Hz and a laser at 10 Hz) classified
//! through one fused stream at flat memory (issue 27): the heap's peak while the bag is
//! read (the live bytes seen at every answer) is the same, within a chunk's slack, for 10^4
//! and for 10^5 messages. The test counts every allocation of its own process (this file
//! holds this one test, so nothing else runs beside it), and checks that the counter sees the
//! growth of a run that keeps its answers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::System;

use cap::Cap;
use std::path::Path;
use std::sync::Arc;

use placekit::bag_run::{classify_fused, BagRunOptions};
use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::fusion::{FusedClasses, FusedStream};
use placekit::laser::{Scan, ScanGeometry};
use placekit::ros2::messages::{encode_image, encode_laser_scan};
use placekit::ros2::sensor_bag::ImageEncoding;
use placekit::ros2::{BagWriter, Header, SensorType, Stamp};
use placekit::temporal::Transitions;

/// The system allocator, counting the bytes live.
#[global_allocator]
static ALLOCATOR: Cap<System> = Cap::new(System, usize::MAX);

const SIDE: (usize, usize) = (32, 24);

fn geometry() -> ScanGeometry {
    ScanGeometry {
        beams: 181,
        start_angle: -std::f32::consts::FRAC_PI_2,
        angle_step: std::f32::consts::PI / 180.0,
        max_range: 30.0,
    }
}

/// A scan of a room of class `c` (a box whose size says the class), varied by `i`.
fn scan(c: usize, i: usize, time: f64) -> Scan {
    let g = geometry();
    let half = 1.0 + 1.5 * c as f32 + 0.05 * (i % 7) as f32;
    let ranges = (0..g.beams)
        .map(|b| {
            let a = g.start_angle + b as f32 * g.angle_step;
            (half / a.cos().abs().max(1e-3)).min(half * 1.6 / a.sin().abs().max(1e-3))
        })
        .collect();
    Scan::new(ranges, g, time, None).unwrap()
}

/// Models of both senses over the world's classes: CENTRIST + naive Bayes, Mozos + AdaBoost.
fn models(world: &SyntheticWorld) -> (placekit::Model, placekit::Model) {
    let mut params = placekit::TrainParams::default();
    params.kmeans_mut().unwrap().k = 3;
    let train = world.training_set(6, 0.0).unwrap();
    let camera =
        placekit::Model::train_images(&params, world.classes(), &train, &placekit::NoProgress)
            .unwrap();
    let k = world.classes().len();
    let scans: Vec<Scan> = (0..30 * k).map(|i| scan(i % k, i, i as f64)).collect();
    let labels: Vec<usize> = (0..30 * k).map(|i| i % k).collect();
    let refs: Vec<&Scan> = scans.iter().collect();
    let laser = placekit::Model::train_scans(
        &placekit::TrainParams::mozos_adaboost(),
        world.classes(),
        &refs,
        &labels,
        &placekit::NoProgress,
    )
    .unwrap();
    (camera, laser)
}

/// A bag of `messages` messages: two scans (10 Hz) for every image (5 Hz), the room class
/// changing every 30 s.
fn write_bag(path: &Path, world: &SyntheticWorld, messages: usize) {
    let k = world.classes().len();
    let images: Vec<Vec<u8>> = (0..k)
        .map(|c| {
            let g = world.image(c, 900 + c as u64).unwrap();
            let (w, h) = (g.width(), g.height());
            let (sw, sh) = SIDE;
            (0..sh)
                .flat_map(|y| (0..sw).map(move |x| (x * w / sw, y * h / sh)))
                .map(|(x, y)| g.as_slice()[y * w + x])
                .collect()
        })
        .collect();
    let mut bag = BagWriter::new(path).unwrap();
    let laser_kind = SensorType::LaserScan;
    let laser = bag
        .add_topic("/scan", laser_kind.name(), &laser_kind.definition())
        .unwrap();
    let image_kind = ImageEncoding::Mono8.sensor_type();
    let camera = bag
        .add_topic("/camera", image_kind.name(), &image_kind.definition())
        .unwrap();
    for i in 0..messages {
        let time = 1_700_000_000.0 + (i / 3) as f64 * 0.2 + (i % 3) as f64 * 0.1;
        let class = ((i / 3) / 150) % k;
        let header = Header {
            stamp: Stamp::from_seconds(time).unwrap(),
            frame_id: "robot".into(),
        };
        let ns = header.stamp.nanoseconds();
        if i % 3 == 0 {
            let (w, h) = (SIDE.0 as u32, SIDE.1 as u32);
            let m = encode_image(&header, "mono8", (w, h, w), &images[class]);
            bag.write(camera, ns, &m).unwrap();
        } else {
            bag.write(
                laser,
                ns,
                &encode_laser_scan(&header, &scan(class, i, time)),
            )
            .unwrap();
        }
    }
    bag.finish().unwrap();
}

/// The heap's peak above what was live before, over one fused run of `bag`, and the number
/// of messages classified.
fn peak_of_run(
    camera: &Arc<placekit::Model>,
    laser: &Arc<placekit::Model>,
    bag: &Path,
    keep_outputs: bool,
) -> (usize, usize) {
    let refs = [camera.as_ref(), laser.as_ref()];
    let fused = FusedClasses::new(&refs, &[]).unwrap();
    let k = camera.classes().len();
    let transitions = Transitions::sticky(0.01, k).unwrap();
    let mut stream = FusedStream::new(
        vec![camera.clone(), laser.clone()],
        fused,
        &[1.0, 1.0],
        transitions,
    )
    .unwrap();
    let options = BagRunOptions {
        keep_outputs,
        ..BagRunOptions::default()
    };
    let before = ALLOCATOR.allocated();
    let mut peak = 0;
    let mut decided = vec![0usize; k];
    let run = classify_fused::<placekit::core::Error>(
        &mut stream,
        bag,
        &["/camera", "/scan"],
        &options,
        None,
        |a| {
            decided[a.output.unwrap().filtered] += 1;
            peak = peak.max(ALLOCATOR.allocated().saturating_sub(before));
            Ok(())
        },
    )
    .unwrap();
    assert!(run.failure.is_none());
    // Every class is decided somewhere: the run classified, not skipped.
    assert!(decided.iter().all(|&n| n > 0), "{decided:?}");
    (peak, run.classified)
}

#[test]
fn a_long_two_topic_bag_is_classified_at_flat_memory() {
    let dir = tempfile::tempdir().unwrap();
    let world = SyntheticWorld::new(11);
    let (camera, laser) = models(&world);
    let (camera, laser) = (Arc::new(camera), Arc::new(laser));
    let (short, long) = (dir.path().join("short.mcap"), dir.path().join("long.mcap"));
    write_bag(&short, &world, 10_000);
    write_bag(&long, &world, 100_000);

    let (peak_short, n) = peak_of_run(&camera, &laser, &short, false);
    assert_eq!(n, 10_000);
    let (peak_long, n) = peak_of_run(&camera, &laser, &long, false);
    assert_eq!(n, 100_000);
    eprintln!("live heap's peak: {peak_short} B over 10^4 messages, {peak_long} B over 10^5");
    // Flat: the 90 000 more messages add less than 1 MiB to the peak (a chunk's buffer and
    // the bag's index of chunks, not the answers: kept, they take ~15 MB, see below).
    assert!(
        peak_long < peak_short + (1 << 20),
        "peak {peak_long} B over 10^5 messages against {peak_short} B over 10^4"
    );

    // The counter sees growth: a run that keeps its answers is not flat.
    let (peak_kept, _) = peak_of_run(&camera, &laser, &long, true);
    eprintln!("keeping the answers: {peak_kept} B over 10^5 messages");
    assert!(
        peak_kept > peak_long + (4 << 20),
        "keeping 10^5 answers: peak {peak_kept} B against {peak_long} B"
    );
}
