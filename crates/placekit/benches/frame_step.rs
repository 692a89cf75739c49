//! The full VPC frame step on a decoded 1280x720 grey frame: spatial CENTRIST, 16 nearest
//! codewords (K = 50), naive Bayes, Bayesian filter update — in frames/s, single thread.
//!
//! Rows: `descriptor_only` (CENTRIST alone, the same-run baseline), `frame_step` (grey frame
//! -> filtered belief), `evidence_step` (codewords already known: naive Bayes + filter).
//!
//! Run: `cargo bench -p placekit --bench frame_step`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::{Model, NoProgress, TrainParams};
use placekit_core::GrayImage;

/// The 1280x720 test frame.
fn frame() -> GrayImage {
    GrayImage::test_pattern(1280, 720, 720).unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    let world = SyntheticWorld::new(1);
    let train = world
        .training_set(20, 0.3)
        .unwrap_or_else(|e| panic!("{e}"));
    let model = Model::train_images(
        &TrainParams::default(),
        world.classes(),
        &train,
        &NoProgress,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let img = frame();
    let mut group = c.benchmark_group("vpc_frame_1280x720");
    group.throughput(Throughput::Elements(1));
    let mut ex = model.describer().unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("descriptor_only", |b| {
        b.iter(|| ex.describe_gray(black_box(&img)))
    });
    let mut stream = model.stream().unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("frame_step", |b| {
        b.iter(|| stream.push(black_box(&img)).map(|o| o.filtered))
    });
    let mut ll = vec![0.0; model.classes().len()];
    let words = model
        .encode(&ex.describe_gray(&img).unwrap_or_else(|e| panic!("{e}")))
        .unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("evidence_step", |b| {
        b.iter(|| {
            model
                .log_likelihood(black_box(&words), &mut ll)
                .map(|_| ())?;
            stream.push_log_likelihood(&ll).map(|o| o.filtered)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
