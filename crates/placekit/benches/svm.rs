//! SVM speed on real features (15-scene, `../shared/data/scene15/train`, 1 500 images):
//! spatial-pyramid CENTRIST histograms (31 blocks x 254 bins, raw, so that every kernel
//! applies). For each kernel, the time to train the 15-class one-vs-one SVM (C = 10, γ = 1 /
//! the mean distance, no probability fit), the number of support vectors, and the prediction
//! time per frame (decision values of all 105 machines, the kernel evaluated once per support
//! vector); then the CRFH + χ² machine on sparse 6-D histograms of 300 images.
//!
//! Times are medians of 3 runs, single thread, and are reported as ratios to the linear
//! kernel's, measured in the same run (wall-clock numbers depend on the machine).
//!
//! Run: `cargo bench -p placekit --bench svm` (needs ../shared/data; set PLACEKIT_DATA).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::time::Instant;

use placekit::eval::dataset::ImageSet;
use placekit::learn::svm::{Kernel, SmoParams, Svm, SvmParams, Vectors};
use placekit::vision::crfh::{CrfhExtractor, CrfhParams};
use placekit::vision::decode::ImageLoader;
use placekit::vision::pyramid::{PyramidExtractor, PyramidParams};

#[path = "svm_common/mod.rs"]
mod svm_common;
use svm_common::{mean_distance, median3};

fn report(
    name: &str,
    x: &Vectors,
    labels: &[usize],
    classes: &placekit::core::ClassSet,
    kernel: Kernel,
    c: f64,
    baseline: Option<(f64, f64)>,
) -> (f64, f64) {
    let params = SvmParams {
        smo: SmoParams {
            kernel,
            c,
            ..SmoParams::default()
        },
        probability: false,
        ..SvmParams::default()
    };
    let mut svm = None;
    let train = median3(|| {
        let t = Instant::now();
        svm = Some(Svm::fit(&params, classes, x, labels).unwrap());
        t.elapsed().as_secs_f64()
    });
    let svm = svm.unwrap();
    let frames = 100.min(x.len());
    let predict = median3(|| {
        let t = Instant::now();
        for i in 0..frames {
            std::hint::black_box(svm.decision_values(x.row(i * x.len() / frames)));
        }
        t.elapsed().as_secs_f64() / frames as f64
    });
    let (bt, bp) = baseline.unwrap_or((train, predict));
    println!(
        "{name:<28} train {train:>8.3} s ({:>5.2}x)   {:>5} SVs   predict {:>8.3} ms/frame ({:>5.2}x)",
        train / bt,
        svm.support_vectors(),
        predict * 1e3,
        predict / bp
    );
    (train, predict)
}

fn main() {
    let data = std::env::var_os("PLACEKIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    let Ok(set) = ImageSet::from_class_folders(&data.join("scene15/train")) else {
        eprintln!("SKIPPED: no 15-scene data at {}", data.display());
        return;
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .unwrap();
    let loader = ImageLoader::default();
    let mut ex = PyramidExtractor::new(PyramidParams::default()).unwrap();
    let rows: Vec<Vec<f32>> = set
        .items
        .iter()
        .map(|i| ex.describe(&loader.load_gray(&i.path).unwrap()).unwrap())
        .collect();
    let labels: Vec<usize> = set.items.iter().map(|i| i.class).collect();
    let x = Vectors::dense(rows[0].len(), rows.concat()).unwrap();
    println!(
        "15-scene train: {} images, spatial-pyramid CENTRIST, {} dims, 15 classes, single thread",
        x.len(),
        x.dim()
    );
    let base = report(
        "linear",
        &x,
        &labels,
        &set.classes,
        Kernel::Linear,
        10.0,
        None,
    );
    let g = 1.0 / mean_distance(Kernel::Rbf { gamma: 1.0 }, &x);
    report(
        "RBF",
        &x,
        &labels,
        &set.classes,
        Kernel::Rbf { gamma: g },
        10.0,
        Some(base),
    );
    let g = 1.0 / mean_distance(Kernel::ChiSquare { gamma: 1.0 }, &x);
    report(
        "chi-square",
        &x,
        &labels,
        &set.classes,
        Kernel::ChiSquare { gamma: g },
        10.0,
        Some(base),
    );
    report(
        "intersection",
        &x,
        &labels,
        &set.classes,
        Kernel::Intersection,
        10.0,
        Some(base),
    );

    // CRFH, sparse: 20 images per class.
    let crfh = CrfhExtractor::new(
        CrfhParams::parse("Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)").unwrap(),
    )
    .unwrap();
    let picked: Vec<usize> = (0..set.items.len()).filter(|&i| i % 5 == 0).collect();
    let hist: Vec<Vec<(u32, f32)>> = picked
        .iter()
        .map(|&i| {
            let img = loader.load_rgb(&set.items[i].path).unwrap();
            crfh.describe(&img)
                .unwrap()
                .cells
                .iter()
                .map(|&(c, v)| (c as u32, v as f32))
                .collect()
        })
        .collect();
    let nnz = hist.iter().map(Vec::len).sum::<usize>() / hist.len();
    let xs = Vectors::sparse(28usize.pow(6), hist.iter().map(Vec::as_slice)).unwrap();
    let ls: Vec<usize> = picked.iter().map(|&i| labels[i]).collect();
    println!(
        "CRFH 6-D: {} images, {nnz} occupied cells on average",
        xs.len()
    );
    let g = 1.0 / mean_distance(Kernel::ChiSquare { gamma: 1.0 }, &xs);
    report(
        "CRFH chi-square (sparse)",
        &xs,
        &ls,
        &set.classes,
        Kernel::ChiSquare { gamma: g },
        100.0,
        Some(base),
    );
}
