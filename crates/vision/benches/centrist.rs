//! CENTRIST speed on a 1280x720 grey frame (the VPC dataset's resolution), in frames/s.
//!
//! Rows: `baseline_sum` (one pass summing the pixels: the memory-bandwidth floor, measured in
//! the same run so results can be read as ratios), `census_histogram` (census of the intensity
//! image + 4x4 sub-window histograms), `sobel_census_histogram` (the VPC descriptor: Sobel,
//! census, histograms, normalisation), and `reference` (whole-image Sobel then census then
//! per-pixel window lookup: the scalar oracle the fast path is tested against).
//!
//! Run: `cargo bench -p placekit-vision --bench centrist`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit_core::GrayImage;
use placekit_vision::census::census_transform;
use placekit_vision::centrist::{describe_reference, CentristExtractor, CentristParams};
use placekit_vision::sobel::sobel_magnitude_sq;

/// The 1280x720 test frame.
fn frame() -> GrayImage {
    GrayImage::test_pattern(1280, 720, 720).unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    let img = frame();
    let mut group = c.benchmark_group("centrist_1280x720");
    group.throughput(Throughput::Elements(1));
    group.bench_function("baseline_sum", |b| {
        b.iter(|| {
            black_box(img.as_slice())
                .iter()
                .map(|&v| v as u64)
                .sum::<u64>()
        })
    });
    let intensity = CentristParams {
        sobel: false,
        ..CentristParams::default()
    };
    let mut ex = CentristExtractor::new(intensity).unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("census_histogram", |b| {
        b.iter(|| ex.count(black_box(&img)).map(|c| c[0]))
    });
    let mut ex =
        CentristExtractor::new(CentristParams::default()).unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("sobel_census_histogram", |b| {
        b.iter(|| ex.describe(black_box(&img)))
    });
    group.bench_function("sobel_only", |b| {
        b.iter(|| sobel_magnitude_sq(black_box(&img)).2.len())
    });
    let (gw, gh, grad) = sobel_magnitude_sq(&img);
    group.bench_function("census_of_gradient_only", |b| {
        b.iter(|| census_transform(gw, gh, black_box(&grad)).2.len())
    });
    group.sample_size(10);
    group.bench_function("reference", |b| {
        b.iter(|| describe_reference(&CentristParams::default(), black_box(&img)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
