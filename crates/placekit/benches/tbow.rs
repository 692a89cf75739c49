//! Temporal Bag-of-Words speed, single thread: GIST per image (128x128 and 256x256, grey and
//! colour, LEAR's default 8,8,4 orientations and the paper's 6,6,6,6), SOM training (20x20 on
//! 10 000 vectors of 80 dimensions, 1 epoch online and batch), and the per-frame TBoW step
//! (GIST -> PCA -> SOM -> naive Bayes -> window) on a 128x128 frame.
//!
//! Run: `cargo bench -p placekit --bench tbow`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit::eval::dataset::synthetic::SyntheticWorld;
use placekit::learn::som::{Som, SomParams, SomTraining};
use placekit::vision::gist::{GistExtractor, GistParams};
use placekit::{Model, NoProgress, TrainParams};
use placekit_core::{GrayImage, SplitMix64};

fn bench_gist(c: &mut Criterion) {
    let mut group = c.benchmark_group("gist");
    group.throughput(Throughput::Elements(1));
    group.sample_size(20);
    for size in [128usize, 256] {
        let img = GrayImage::test_pattern(size, size, 5).unwrap();
        for (name, orientations) in [("884", vec![8, 8, 4]), ("6666", vec![6, 6, 6, 6])] {
            for color in [false, true] {
                let mut g = GistExtractor::new(GistParams {
                    orientations: orientations.clone(),
                    color,
                    size: None,
                    ..GistParams::default()
                })
                .unwrap();
                let id = format!(
                    "{size}x{size}_{}_{name}",
                    if color { "colour" } else { "grey" }
                );
                group.bench_function(id, |b| {
                    b.iter(|| g.describe_gray(black_box(&img)).unwrap().len())
                });
            }
        }
    }
    group.finish();
}

/// GIST of the two real grey test images of the LEAR reference vectors (128x128 and 256x256,
/// `../shared/data/reference-vectors/gist`), grey and as colour (R = G = B), 8,8,4: the same
/// images and settings `experiments/gist_vs_lear.sh` times LEAR's C code on.
fn bench_gist_photo(c: &mut Criterion) {
    let dir = std::env::var_os("PLACEKIT_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
        })
        .join("reference-vectors/gist");
    let mut group = c.benchmark_group("gist_photo");
    group.sample_size(20);
    for name in ["box_crop128", "coffee_crop256"] {
        let Ok(img) = placekit::vision::decode::ImageLoader::default()
            .load_gray(&dir.join(format!("{name}.pgm")))
        else {
            eprintln!(
                "SKIPPED gist_photo/{name}: no reference image in {}",
                dir.display()
            );
            continue;
        };
        let rgb = placekit_core::RgbImage::from_gray(&img);
        for color in [false, true] {
            let mut g = GistExtractor::new(GistParams {
                orientations: vec![8, 8, 4],
                color,
                size: None,
                ..GistParams::default()
            })
            .unwrap();
            let id = format!("{name}_{}_884", if color { "colour" } else { "grey" });
            group.bench_function(id, |b| {
                b.iter(|| {
                    if color {
                        g.describe_rgb(black_box(&rgb)).unwrap().len()
                    } else {
                        g.describe_gray(black_box(&img)).unwrap().len()
                    }
                })
            });
        }
    }
    group.finish();
}

/// The 2-D transforms GIST is made of: the Gabor stage's size and the padded prefilter size.
fn bench_fft(c: &mut Criterion) {
    use placekit::vision::fft2::Fft2;
    use rustfft::num_complex::Complex32;
    let mut group = c.benchmark_group("fft2");
    for n in [128usize, 138] {
        let mut f = Fft2::new(n, n);
        let mut data: Vec<Complex32> = (0..n * n)
            .map(|i| Complex32::new((i % 7) as f32, 0.0))
            .collect();
        group.bench_function(format!("inverse_{n}x{n}"), |b| {
            b.iter(|| f.inverse(black_box(&mut data)))
        });
    }
    group.finish();
    // The 1-D unit of work: 100 consecutive 128-point transforms in one call, as the Gabor
    // inverses' passes run them (experiments/fft128_timing.c times FFTW on the same batch).
    let plan = rustfft::FftPlanner::<f32>::new().plan_fft_inverse(128);
    let mut lines = vec![Complex32::new(0.3, 0.1); 128 * 100];
    let mut scratch = vec![Complex32::new(0.0, 0.0); plan.get_inplace_scratch_len()];
    let mut group = c.benchmark_group("fft1");
    group.throughput(Throughput::Elements(100));
    group.bench_function("rustfft_128_x100", |b| {
        b.iter(|| plan.process_with_scratch(black_box(&mut lines), &mut scratch))
    });
    group.finish();
}

fn bench_som(c: &mut Criterion) {
    let mut g = SplitMix64::new(3);
    let data: Vec<f32> = (0..10_000 * 80).map(|_| g.next_f64() as f32).collect();
    let mut group = c.benchmark_group("som_20x20_10000x80_one_epoch");
    group.sample_size(10);
    for training in [SomTraining::Online, SomTraining::Batch] {
        let p = SomParams {
            side: 20,
            epochs: 1,
            training,
            ..SomParams::default()
        };
        group.bench_function(format!("{training:?}"), |b| {
            b.iter(|| Som::fit(&p, black_box(&data), 80).unwrap().units())
        });
    }
    group.finish();
}

fn bench_step(c: &mut Criterion) {
    let world = SyntheticWorld::new(2);
    let train = world.training_set(40, 0.3).unwrap();
    let model = Model::train_images(
        &TrainParams::temporal_bag_of_words(10, Some(50)),
        world.classes(),
        &train,
        &NoProgress,
    )
    .unwrap();
    let frame = GrayImage::test_pattern(128, 128, 9).unwrap();
    let mut stream = model.stream().unwrap();
    let mut group = c.benchmark_group("tbow_frame_128x128");
    group.throughput(Throughput::Elements(1));
    group.bench_function("frame_step", |b| {
        b.iter(|| stream.push(black_box(&frame)).unwrap().filtered)
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_fft,
    bench_gist,
    bench_gist_photo,
    bench_som,
    bench_step
);
criterion_main!(benches);
