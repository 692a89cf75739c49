//! Model file speed: encoding and decoding a CRFH + χ² SVM (sparse support vectors, the
//! largest kind of model) in format 6 (safetensors + document) against format 5 (postcard in
//! the PLACEKIT envelope), the baseline, measured in the same run. The model is trained here
//! on 40 rooms6 training images per class (`../shared/data/rooms6`; set PLACEKIT_DATA), or
//! read from `PLACEKIT_BENCH_MODEL` (any model file, e.g. the README's rooms6 CRFH model).
//!
//! Times are medians of 5 runs, single thread; reported as ratios to format 5's.
//!
//! Run: `cargo bench -p placekit --bench model_file`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use placekit::eval::dataset::ImageSet;
use placekit::learn::svm::Kernel;
use placekit::vision::crfh::CrfhParams;
use placekit::{model_file, Descriptor, FeatureSpec, Model, NoProgress, TrainParams};

fn median5(mut f: impl FnMut() -> f64) -> f64 {
    let mut t: Vec<f64> = (0..5).map(|_| f()).collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn model() -> Model {
    if let Ok(p) = std::env::var("PLACEKIT_BENCH_MODEL") {
        return model_file::load(Path::new(&p)).unwrap();
    }
    let data = std::env::var("PLACEKIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        });
    let all = ImageSet::training_folder(&data.join("rooms6")).unwrap();
    let mut per_class = vec![0usize; all.classes.len()];
    let items = all
        .items
        .iter()
        .filter(|i| {
            per_class[i.class] += 1;
            per_class[i.class] <= 40
        })
        .cloned()
        .collect();
    let set = ImageSet {
        classes: all.classes.clone(),
        items,
    };
    let params = TrainParams::svm(
        Descriptor::Crfh(
            CrfhParams::parse("Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)")
                .unwrap(),
        ),
        FeatureSpec::default(),
        Kernel::ChiSquare { gamma: 1.0 },
        100.0,
        None,
    );
    Model::train_set(&params, &set, &NoProgress).unwrap()
}

fn main() {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .ok();
    let m = model();
    let path = Path::new("bench.placekit");
    let v5 = model_file::legacy::to_bytes_v5(&m).unwrap();
    let v6 = model_file::to_bytes(&m).unwrap();
    assert_eq!(model_file::from_bytes(&v6, path).unwrap(), m);
    assert_eq!(model_file::from_bytes(&v5, path).unwrap(), m);
    let time = |f: &mut dyn FnMut()| {
        median5(|| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
    };
    let enc5 = time(&mut || {
        std::hint::black_box(model_file::legacy::to_bytes_v5(&m).unwrap());
    });
    let enc6 = time(&mut || {
        std::hint::black_box(model_file::to_bytes(&m).unwrap());
    });
    let dec5 = time(&mut || {
        std::hint::black_box(model_file::from_bytes(&v5, path).unwrap());
    });
    let dec6 = time(&mut || {
        std::hint::black_box(model_file::from_bytes(&v6, path).unwrap());
    });
    // Ready to predict from a file: the load, then the SVM's index built at the first frame
    // (baseline), against load_for_inference (the index built during the checksum).
    let dir = std::env::temp_dir().join(format!("placekit-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bench.placekit");
    std::fs::write(&file, &v6).unwrap();
    let ready_then_index = time(&mut || {
        let m = model_file::load(&file).unwrap();
        m.prepare();
        std::hint::black_box(m);
    });
    let ready_prepared = time(&mut || {
        std::hint::black_box(model_file::load_for_inference(&file).unwrap());
    });
    std::fs::remove_dir_all(&dir).ok();
    let mb = |n: usize| n as f64 / 1e6;
    println!(
        "model: {}, {} classes",
        m.descriptor().summary(),
        m.classes().len()
    );
    println!("| format | bytes | encode | decode | decode ratio |");
    println!("| --- | ---: | ---: | ---: | ---: |");
    println!(
        "| 5 (postcard, baseline) | {:.2} MB | {:.1} ms | {:.1} ms | 1.00x |",
        mb(v5.len()),
        enc5 * 1e3,
        dec5 * 1e3
    );
    println!(
        "| 6 (safetensors) | {:.2} MB | {:.1} ms ({:.2}x) | {:.1} ms | {:.2}x |",
        mb(v6.len()),
        enc6 * 1e3,
        enc6 / enc5,
        dec6 * 1e3,
        dec6 / dec5
    );
    println!(
        "format 6 decode: {:.2} GB/s; from the file to ready to predict: load + index {:.1} ms \
         (baseline), load_for_inference {:.1} ms ({:.2}x)",
        v6.len() as f64 / dec6 / 1e9,
        ready_then_index * 1e3,
        ready_prepared * 1e3,
        ready_prepared / ready_then_index
    );
}
