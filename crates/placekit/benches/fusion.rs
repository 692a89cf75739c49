//! Fusion's cost per message, single thread (issue 27: "a fused step costs no more than the
//! sum of its two single-sensor steps + 5 %"): a 640x480 grey frame through the VPC camera
//! model's stream, a 683-beam scan through the Mozos + AdaBoost model's stream, and the same
//! two messages through one fused stream of both models (each described by its model, then
//! the fusion filter). The fusion filter alone (two messages of evidence) is the overhead.
//!
//! Run: `cargo bench -p placekit --bench fusion`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod laser_models;

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::fusion::{FusedClasses, FusedStream};
use placekit::temporal::{FusionFilter, Transitions};
use placekit::{Frame, Model, NoProgress, TrainParams};
use placekit_core::GrayImage;

fn bench(c: &mut Criterion) {
    let world = SyntheticWorld::new(1);
    let train = world.training_set(20, 0.3).unwrap();
    let camera = Model::train_images(
        &TrainParams::default(),
        world.classes(),
        &train,
        &NoProgress,
    )
    .unwrap();
    let (laser, scans) = laser_models::model();
    let image = GrayImage::test_pattern(640, 480, 480).unwrap();
    let scan = &scans[0];
    let mut group = c.benchmark_group("fusion_step");
    group.throughput(Throughput::Elements(1));
    let mut cam = camera.stream().unwrap();
    group.bench_function("camera_step", |b| {
        b.iter(|| cam.push(black_box(&image)).map(|o| o.filtered))
    });
    let mut las = laser.stream().unwrap();
    group.bench_function("laser_step", |b| {
        b.iter(|| las.push_scan(black_box(scan)).map(|o| o.filtered))
    });
    let models = vec![Arc::new(camera), Arc::new(laser)];
    let refs: Vec<&Model> = models.iter().map(|m| m.as_ref()).collect();
    let fused = FusedClasses::new(&refs, &[]).unwrap();
    let k = fused.classes.len();
    let transitions = Transitions::sticky(0.1, k).unwrap();
    let mut stream = FusedStream::new(models, fused, &[1.0, 1.0], transitions.clone()).unwrap();
    let mut t = 0.0;
    group.bench_function("fused_camera_then_laser", |b| {
        b.iter(|| {
            t += 0.1;
            stream
                .push_frame(0, t, Frame::Image(black_box(&image)))
                .unwrap();
            stream
                .push_frame(1, t + 0.05, Frame::Scan(black_box(scan)))
                .map(|o| o.filtered)
        })
    });
    let mut filter = FusionFilter::with_transitions(vec![0.5, 0.2], transitions).unwrap();
    let ll: Vec<f64> = (0..k).map(|i| -(i as f64)).collect();
    let mut t = 0.0;
    group.bench_function("fusion_filter_two_messages", |b| {
        b.iter(|| {
            t += 0.1;
            filter.push(0, t, black_box(&ll)).unwrap();
            filter.push(1, t + 0.05, black_box(&ll)).map(|s| s.filtered)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
