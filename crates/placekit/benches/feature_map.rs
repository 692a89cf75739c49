//! The SVM feature map of one spatial-pyramid CENTRIST description (31 blocks x 254 bins) at
//! prediction time, with and without the Hellinger map (`FeatureSpec::power` 0.5) in front:
//! what `--power 0.5` adds to every frame, against the plain map in the same run.
//!
//! Rows: `pca40_standardised_scaled` (the default for an RBF kernel: each block standardised,
//! 40 principal components, standardised again, scaled to [-1, 1]; the baseline), and the same
//! with `power_0.5` first. Both fitted on 300 random histograms (the cost does not depend on
//! the values).
//!
//! Run: `cargo bench -p placekit --bench feature_map`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit::vision::pyramid::PyramidParams;
use placekit::{Description, Descriptor, FeatureMap, FeatureSpec};
use placekit_core::SplitMix64;

fn bench(c: &mut Criterion) {
    let params = PyramidParams::default();
    let descriptor = Descriptor::PyramidCentrist(params.clone());
    let mut g = SplitMix64::new(3);
    let descriptions: Vec<Description> = (0..300)
        .map(|_| Description::Global((0..params.len()).map(|_| g.next_f64() as f32).collect()))
        .collect();
    let plain = FeatureSpec {
        block_pca: Some(40),
        standardise_input: true,
        standardise: true,
        scale: true,
        ..FeatureSpec::default()
    };
    let root = FeatureSpec {
        power: Some(0.5),
        ..plain.clone()
    };
    let mut group = c.benchmark_group("svm_features_pyramid_centrist");
    group.throughput(Throughput::Elements(1));
    for (name, spec) in [("pca40_standardised_scaled", plain), ("power_0.5", root)] {
        let map = FeatureMap::fit(&spec, &descriptor, &descriptions).unwrap();
        let d = &descriptions[7];
        group.bench_function(name, |b| b.iter(|| map.dense(black_box(d)).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
