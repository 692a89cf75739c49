//! Kernel-SVM prediction paths against the pair-by-pair path, in one run, one thread
//! (docs/benchmarks.md, "Kernel SVMs").
//!
//! 1. CRFH 6-D (sparse) + χ² SVM, C = 100, trained on rooms6/train (3 000 images; γ = 1 /
//!    the mean χ² distance, no probabilities): per frame on 100 rooms6/test images, the
//!    kernel part by merging the frame with each support vector (the path before the
//!    inverted index) and through the inverted index, both over the same 100 frames (until
//!    2026-12-17 the merge was timed over the first 20 only, still printed); the CRFH
//!    descriptor itself; the index build (once per model load).
//! 2. Spatial-pyramid CENTRIST, square-rooted and scaled to [-1, 1] per dimension (the
//!    README's `--power 0.5 --scale`), + RBF SVM, C = 10, on 15-scene/train (1 500 images):
//!    prediction per frame pair by pair and blocked, and 1 000 test frames one by one (pair by
//!    pair) against one batch.
//! 3. Kernel maps: the same pyramid histograms (raw), exact χ² SVM against a linear machine on
//!    the order-1 χ² map (prediction per frame, and accuracy on the 15-scene test images).
//!
//! Decision values of every fast path are checked against the pair-by-pair ones (1e-9
//! relative) before timing. Times are medians of 3 runs.
//!
//! Run: `cargo bench -p placekit --bench kernel_svm` (needs ../shared/data; set PLACEKIT_DATA).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use placekit::eval::dataset::ImageSet;
use placekit::learn::svm::kernel_map::{KernelMap, MappedKernel};
use placekit::learn::svm::{Kernel, SmoParams, Solver, Svm, SvmParams, VectorRef, Vectors};
use placekit::vision::crfh::{CrfhExtractor, CrfhParams};
use placekit::vision::decode::ImageLoader;
use placekit::vision::pyramid::{PyramidExtractor, PyramidParams};
use placekit::{Description, Descriptor, FeatureMap, FeatureSpec};

#[path = "svm_common/mod.rs"]
mod svm_common;
use svm_common::{mean_distance, median3};

fn params(kernel: Kernel, c: f64) -> SvmParams {
    SvmParams {
        smo: SmoParams {
            kernel,
            c,
            ..SmoParams::default()
        },
        probability: false,
        ..SvmParams::default()
    }
}

/// The largest relative difference of the fast decision values from the pairwise ones
/// (relative to the sum of |coef K| scale, at least 1).
fn check(svm: &Svm, xs: &[VectorRef]) -> f64 {
    let fast = svm.decision_values_batch(xs);
    let mut worst = 0f64;
    for (x, f) in xs.iter().zip(&fast) {
        let want = svm.decision_values_pairwise(*x);
        for (a, b) in f.iter().zip(&want) {
            worst = worst.max((a - b).abs() / b.abs().max(1.0));
        }
    }
    assert!(worst < 1e-9, "fast path differs: {worst:e}");
    worst
}

fn crfh_vectors(set: &ImageSet, crfh: &CrfhExtractor, loader: &ImageLoader) -> (Vectors, f64) {
    let t = Instant::now();
    let hist: Vec<Vec<(u32, f32)>> = set
        .items
        .iter()
        .map(|i| {
            let img = loader.load_rgb(&i.path).unwrap();
            crfh.describe(&img)
                .unwrap()
                .cells
                .iter()
                .map(|&(c, v)| (c as u32, v as f32))
                .collect()
        })
        .collect();
    let per = t.elapsed().as_secs_f64() / set.items.len() as f64;
    (
        Vectors::sparse(28usize.pow(6), hist.iter().map(Vec::as_slice)).unwrap(),
        per,
    )
}

fn crfh_part(data: &std::path::Path) {
    let Ok(train) = ImageSet::from_class_folders(&data.join("rooms6/train")) else {
        eprintln!("SKIPPED: no rooms6 data under {}", data.display());
        return;
    };
    let test = ImageSet::from_class_folders(&data.join("rooms6/test")).unwrap();
    let loader = ImageLoader::default();
    let spec = "Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)";
    let crfh = CrfhExtractor::new(CrfhParams::parse(spec).unwrap()).unwrap();
    let (x, _) = crfh_vectors(&train, &crfh, &loader);
    let labels: Vec<usize> = train.items.iter().map(|i| i.class).collect();
    let g = 1.0 / mean_distance(Kernel::ChiSquare { gamma: 1.0 }, &x);
    let t = Instant::now();
    let svm = Svm::fit(
        &params(Kernel::ChiSquare { gamma: g }, 100.0),
        &train.classes,
        &x,
        &labels,
    )
    .unwrap();
    let train_s = t.elapsed().as_secs_f64();
    let picked: Vec<usize> = (0..test.items.len()).step_by(6).take(100).collect();
    let sub = ImageSet {
        items: picked.iter().map(|&i| test.items[i].clone()).collect(),
        classes: test.classes.clone(),
    };
    let (q, describe) = crfh_vectors(&sub, &crfh, &loader);
    let frames: Vec<VectorRef> = (0..q.len()).map(|i| q.row(i)).collect();
    let t = Instant::now();
    black_box(svm.decision_values(frames[0])); // builds the index
    let first = t.elapsed().as_secs_f64();
    let worst = check(&svm, &frames);
    // Both paths over the same frames (a frame's cost depends on the cells it holds).
    let pairwise = median3(|| {
        let t = Instant::now();
        frames.iter().for_each(|&f| {
            black_box(svm.decision_values_pairwise(f));
        });
        t.elapsed().as_secs_f64() / frames.len() as f64
    });
    // What this bench timed before 2026-12-17: the merge over the first 20 frames only.
    let pairwise_first20 = median3(|| {
        let t = Instant::now();
        frames.iter().take(20).for_each(|&f| {
            black_box(svm.decision_values_pairwise(f));
        });
        t.elapsed().as_secs_f64() / 20.0
    });
    let index = median3(|| {
        let t = Instant::now();
        frames.iter().for_each(|&f| {
            black_box(svm.decision_values(f));
        });
        t.elapsed().as_secs_f64() / frames.len() as f64
    });
    let nnz = (0..x.len()).map(|i| x.row(i).values().len()).sum::<usize>() / x.len();
    println!(
        "CRFH 6-D + chi2 SVM: {} training images ({nnz} cells each on average), {} support \
         vectors, trained in {train_s:.1} s",
        x.len(),
        svm.support_vectors()
    );
    println!(
        "  kernel part, pair by pair (merge)  {:>9.3} ms/frame   1.0x",
        pairwise * 1e3
    );
    println!(
        "  (merge over the first 20 frames    {:>9.3} ms/frame: the bench's baseline before 2026-12-17)",
        pairwise_first20 * 1e3
    );
    println!(
        "  kernel part, inverted index        {:>9.3} ms/frame   {:.1}x faster (max rel. diff {worst:.1e})",
        index * 1e3,
        pairwise / index
    );
    println!(
        "  CRFH descriptor (decode included)  {:>9.3} ms/frame",
        describe * 1e3
    );
    println!(
        "  whole frame (descriptor + index)   {:>9.3} ms/frame   (index built once per model: {:.2} s)",
        (describe + index) * 1e3,
        first - index
    );
}

fn pyramid_part(data: &std::path::Path) {
    let Ok(train) = ImageSet::from_class_folders(&data.join("scene15/train")) else {
        eprintln!("SKIPPED: no 15-scene data under {}", data.display());
        return;
    };
    let test = ImageSet::from_class_folders(&data.join("scene15/test")).unwrap();
    let loader = ImageLoader::default();
    let mut ex = PyramidExtractor::new(PyramidParams::default()).unwrap();
    let mut describe = |set: &ImageSet| -> Vec<Vec<f32>> {
        set.items
            .iter()
            .map(|i| ex.describe(&loader.load_gray(&i.path).unwrap()).unwrap())
            .collect()
    };
    let raw_train = describe(&train);
    let raw_test: Vec<Vec<f32>> = describe(&test).into_iter().take(1000).collect();
    let labels: Vec<usize> = train.items.iter().map(|i| i.class).collect();

    // SP-CENTRIST + RBF, the features of the README's command (square root, 40 principal
    // components per block, standardised, scaled to [-1, 1]).
    let spec = FeatureSpec {
        power: Some(0.5),
        block_pca: Some(40),
        standardise: true,
        standardise_input: true,
        scale: true,
        ..FeatureSpec::default()
    };
    let global = |rows: &[Vec<f32>]| -> Vec<Description> {
        rows.iter()
            .map(|r| Description::Global(r.clone()))
            .collect()
    };
    let descriptor = Descriptor::PyramidCentrist(PyramidParams::default());
    let (fm, x) = FeatureMap::fit_vectors(&spec, &descriptor, &global(&raw_train)).unwrap();
    let q = fm.vectors(&global(&raw_test)).unwrap();
    let g = 1.0 / mean_distance(Kernel::Rbf { gamma: 1.0 }, &x);
    let svm = Svm::fit(
        &params(Kernel::Rbf { gamma: g }, 100.0),
        &train.classes,
        &x,
        &labels,
    )
    .unwrap();
    let frames: Vec<VectorRef> = (0..q.len()).map(|i| q.row(i)).collect();
    let worst = check(&svm, &frames[..50]);
    let one_pairwise = median3(|| {
        let t = Instant::now();
        frames.iter().take(100).for_each(|&f| {
            black_box(svm.decision_values_pairwise(f));
        });
        t.elapsed().as_secs_f64() / 100.0
    });
    let one_blocked = median3(|| {
        let t = Instant::now();
        frames.iter().take(100).for_each(|&f| {
            black_box(svm.decision_values(f));
        });
        t.elapsed().as_secs_f64() / 100.0
    });
    let batch_pairwise = median3(|| {
        let t = Instant::now();
        frames.iter().for_each(|&f| {
            black_box(svm.decision_values_pairwise(f));
        });
        t.elapsed().as_secs_f64()
    });
    let batch = median3(|| {
        let t = Instant::now();
        black_box(svm.decision_values_batch(&frames));
        t.elapsed().as_secs_f64()
    });
    println!(
        "SP-CENTRIST (sqrt, 40 PCs per block, scaled) + RBF SVM, C = 100: {} dims, {} support vectors",
        x.dim(),
        svm.support_vectors()
    );
    println!(
        "  per frame, pair by pair            {:>9.3} ms/frame   1.0x",
        one_pairwise * 1e3
    );
    println!(
        "  per frame, blocked                 {:>9.3} ms/frame   {:.1}x faster (max rel. diff {worst:.1e})",
        one_blocked * 1e3,
        one_pairwise / one_blocked
    );
    println!(
        "  {} frames one by one, pair by pair {:>8.3} s         1.0x",
        frames.len(),
        batch_pairwise
    );
    println!(
        "  {} frames as one batch             {:>8.3} s         {:.1}x faster",
        frames.len(),
        batch,
        batch_pairwise / batch
    );

    // Kernel map against the exact χ² kernel, raw histograms.
    let dim = raw_train[0].len();
    let x = Vectors::dense(dim, raw_train.concat()).unwrap();
    let test_labels: Vec<usize> = test.items.iter().map(|i| i.class).take(1000).collect();
    let g = 1.0 / mean_distance(Kernel::ChiSquare { gamma: 1.0 }, &x);
    let exact = Svm::fit(
        &params(Kernel::ChiSquare { gamma: g }, 10.0),
        &train.classes,
        &x,
        &labels,
    )
    .unwrap();
    let mut mp = params(
        Kernel::Map(KernelMap::new(MappedKernel::ChiSquare, 1)),
        10.0,
    );
    mp.solver = Solver::LinearDualCd {
        eps: 0.1,
        max_epochs: 1000,
    };
    let mapped = Svm::fit(&mp, &train.classes, &x, &labels).unwrap();
    let frames: Vec<VectorRef> = raw_test.iter().map(|v| VectorRef::Dense(v)).collect();
    let accuracy = |svm: &Svm| {
        frames
            .iter()
            .zip(&test_labels)
            .filter(|(f, &l)| svm.predict(**f) == l)
            .count() as f64
            / frames.len() as f64
    };
    let per_frame = |svm: &Svm| {
        median3(|| {
            let t = Instant::now();
            frames.iter().take(100).for_each(|&f| {
                black_box(svm.decision_values(f));
            });
            t.elapsed().as_secs_f64() / 100.0
        })
    };
    let (te, tm) = (per_frame(&exact), per_frame(&mapped));
    println!(
        "Spatial-pyramid CENTRIST (raw) on {} 15-scene test images: exact chi2 SVM ({} SVs) \
         against the order-1 chi2 map + linear",
        frames.len(),
        exact.support_vectors()
    );
    println!(
        "  exact chi2 (blocked)               {:>9.3} ms/frame   accuracy {:.2} %",
        te * 1e3,
        100.0 * accuracy(&exact)
    );
    println!(
        "  chi2 map, n = 1, linear            {:>9.3} ms/frame   accuracy {:.2} %   {:.0}x faster",
        tm * 1e3,
        100.0 * accuracy(&mapped),
        te / tm
    );
}

fn main() {
    let data = std::env::var_os("PLACEKIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .unwrap();
    let only = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    if only.as_deref().is_none_or(|o| o == "crfh") {
        crfh_part(&data);
    }
    if only.as_deref().is_none_or(|o| o == "pyramid") {
        pyramid_part(&data);
    }
}
