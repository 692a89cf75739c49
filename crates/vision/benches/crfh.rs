//! CRFH of a 320x240 frame (the IROS 2006 robots' resolution), single thread: the 1-D
//! `Lxx(8,28)` and the paper's 6-D descriptor, on the synthetic test pattern and on a real
//! photograph (its top 320x240 at width 320, when ../shared/data is there). The paper's system took 350 ms
//! per frame.
//!
//! Run: `cargo bench -p placekit-vision --bench crfh`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit_core::{GrayImage, RgbImage};
use placekit_vision::crfh::{CrfhExtractor, CrfhParams};

fn bench(c: &mut Criterion) {
    let img = RgbImage::from_gray(
        &GrayImage::test_pattern(320, 240, 4).unwrap_or_else(|e| panic!("{e}")),
    );
    let photo = std::env::var_os("PLACEKIT_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
        })
        .join("reference-vectors/crfh/Coffee_nb.ppm");
    let photo = placekit_vision::decode::ImageLoader {
        width: Some(320),
        ..Default::default()
    }
    .load_rgb(&photo)
    .ok()
    // The top 320x240 of it: a robot-sized frame.
    .and_then(|p| RgbImage::new(320, 240, p.as_slice()[..320 * 240 * 3].to_vec()).ok());
    let mut group = c.benchmark_group("crfh_320x240");
    group.throughput(Throughput::Elements(1));
    for (name, spec) in [
        ("Lxx_8_28", "Lxx(8,28)"),
        (
            "paper_6d",
            "Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)",
        ),
    ] {
        let e = CrfhExtractor::new(CrfhParams::parse(spec).unwrap_or_else(|e| panic!("{e}")))
            .unwrap_or_else(|e| panic!("{e}"));
        group.bench_function(name, |b| {
            b.iter(|| e.describe(black_box(&img)).map(|h| h.cells.len()))
        });
        // A real photograph (libCRFH's Coffee_nb.ppm at width 320, its top 240 rows), when
        // ../shared is there.
        if let Some(photo) = &photo {
            group.bench_function(format!("{name}_photo"), |b| {
                b.iter(|| e.describe(black_box(photo)).map(|h| h.cells.len()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
