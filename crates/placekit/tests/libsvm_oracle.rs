//! placekit's SVM against the real libsvm (Debian's `libsvm-tools`, which `.ci/run` installs):
//! the same data and parameters through `svm-train` / `svm-predict` and through
//! `placekit::learn::svm`, then the same predictions, and the same bias and decision values
//! within 1e-4. The decision values of libsvm's model are recomputed from its model file
//! (`svm-predict` prints only labels). The χ² kernel goes through libsvm's precomputed-kernel
//! mode (`-t 4`), the RBF and linear kernels through its own. Data: global CENTRIST of real
//! 15-scene images, three classes.
//!
//! Both solvers stop at ε = 1e-5 here: at libsvm's default 1e-3 two correct solvers may
//! legitimately differ by about ε in their decision values.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use placekit::core::ClassSet;
use placekit::eval::dataset::ImageSet;
use placekit::learn::svm::{Kernel, SmoParams, Svm, SvmParams, Vectors};
use placekit::vision::centrist::{CentristExtractor, CentristParams};
use placekit::vision::decode::ImageLoader;

const CLASSES: [&str; 3] = ["Bedroom", "Coast", "Forest"];

/// `svm-train`, or `None` after saying why (a failure when CI is set).
fn libsvm_available() -> bool {
    if Command::new("svm-train").arg("-q").output().is_ok() {
        return true;
    }
    let msg = "svm-train not found: install Debian's libsvm-tools (.ci/run does: apt-get install libsvm-tools)";
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this test cannot be skipped");
    }
    eprintln!("SKIPPED: {msg}");
    false
}

/// Global CENTRIST of the first `per_class` images of each class of `split`.
fn features(data: &Path, split: &str, per_class: usize) -> (Vec<Vec<f32>>, Vec<usize>) {
    let classes: Vec<String> = CLASSES.iter().map(|s| s.to_string()).collect();
    let set = ImageSet::from_class_folders(&data.join("scene15").join(split))
        .unwrap()
        .restrict(&classes)
        .unwrap();
    let mut ex = CentristExtractor::new(CentristParams::default()).unwrap();
    let loader = ImageLoader::default();
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for c in 0..3 {
        for item in set.items.iter().filter(|i| i.class == c).take(per_class) {
            let img = loader.load_gray(&item.path).unwrap();
            x.push(ex.describe(&img).unwrap().global().to_vec());
            y.push(c);
        }
    }
    (x, y)
}

/// One libsvm data line per vector: sparse `index:value` (1-based), zeros left out.
fn libsvm_lines(x: &[Vec<f32>], y: &[usize]) -> String {
    let mut s = String::new();
    for (v, &l) in x.iter().zip(y) {
        write!(s, "{l}").unwrap();
        for (i, &a) in v.iter().enumerate() {
            if a != 0.0 {
                write!(s, " {}:{}", i + 1, a).unwrap();
            }
        }
        s.push('\n');
    }
    s
}

/// Precomputed-kernel lines: `label 0:serial 1:K(x, t_1) ...`.
fn kernel_lines(k: Kernel, x: &[Vec<f32>], y: &[usize], train: &[Vec<f32>]) -> String {
    let mut s = String::new();
    for (i, (v, &l)) in x.iter().zip(y).enumerate() {
        write!(s, "{l} 0:{}", i + 1).unwrap();
        for (j, t) in train.iter().enumerate() {
            write!(s, " {}:{:.17e}", j + 1, k.eval_dense(v, t)).unwrap();
        }
        s.push('\n');
    }
    s
}

/// libsvm's model: rho per pair, and per support vector its k-1 coefficients and either its
/// values (dense, from the file) or its training serial number (precomputed).
struct LibsvmModel {
    rho: Vec<f64>,
    nr_sv: Vec<usize>,
    sv_coef: Vec<Vec<f64>>,
    sv: Vec<Vec<(usize, f64)>>,
}

fn read_model(path: &Path) -> LibsvmModel {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let (mut rho, mut nr_sv, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    for line in lines.by_ref() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("rho") => rho = w.map(|v| v.parse().unwrap()).collect(),
            Some("nr_sv") => nr_sv = w.map(|v| v.parse().unwrap()).collect(),
            Some("label") => labels = w.map(|v| v.parse::<usize>().unwrap()).collect(),
            Some("SV") => break,
            _ => {}
        }
    }
    assert_eq!(labels, vec![0, 1, 2], "libsvm's class order");
    let (mut sv_coef, mut sv) = (Vec::new(), Vec::new());
    for line in lines {
        let mut w = line.split_whitespace();
        sv_coef.push((0..2).map(|_| w.next().unwrap().parse().unwrap()).collect());
        sv.push(
            w.map(|p| {
                let (i, v) = p.split_once(':').unwrap();
                (i.parse().unwrap(), v.parse().unwrap())
            })
            .collect(),
        );
    }
    LibsvmModel {
        rho,
        nr_sv,
        sv_coef,
        sv,
    }
}

/// libsvm's decision value of pair (a, b) (its `svm_predict_values`), given K(sv_s, x).
fn libsvm_decisions(m: &LibsvmModel, kvalue: &[f64]) -> Vec<f64> {
    let start: Vec<usize> = (0..3).map(|c| m.nr_sv[..c].iter().sum()).collect();
    let mut out = Vec::new();
    let mut p = 0;
    for a in 0..3 {
        for b in a + 1..3 {
            let side = |c: usize, column: usize| -> f64 {
                (start[c]..start[c] + m.nr_sv[c])
                    .map(|s| m.sv_coef[s][column] * kvalue[s])
                    .sum()
            };
            let sum = side(a, b - 1) + side(b, a);
            out.push(sum - m.rho[p]);
            p += 1;
        }
    }
    out
}

fn run(cmd: &str, args: &[&str]) {
    let out = Command::new(cmd).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{cmd} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn placekit_svm_matches_libsvm() {
    let Some(data) = common::data_dir() else {
        return;
    };
    if !libsvm_available() {
        return;
    }
    let (train_x, train_y) = features(&data, "train", 20);
    let (test_x, test_y) = features(&data, "test", 15);
    let dir = tempfile::tempdir().unwrap();
    let file = |n: &str| dir.path().join(n).to_string_lossy().into_owned();
    let classes = ClassSet::new(CLASSES.iter().map(|s| s.to_string()).collect()).unwrap();
    let dense = Vectors::dense(256, train_x.concat()).unwrap();
    let cases = [
        (Kernel::ChiSquare { gamma: 1.0 }, 100.0, "-t 4"),
        (Kernel::Rbf { gamma: 20.0 }, 10.0, "-t 2 -g 20"),
        (Kernel::Linear, 1000.0, "-t 0"),
    ];
    for (kernel, c, flags) in cases {
        let precomputed = flags == "-t 4";
        let (train_txt, test_txt) = if precomputed {
            (
                kernel_lines(kernel, &train_x, &train_y, &train_x),
                kernel_lines(kernel, &test_x, &test_y, &train_x),
            )
        } else {
            (
                libsvm_lines(&train_x, &train_y),
                libsvm_lines(&test_x, &test_y),
            )
        };
        std::fs::write(file("train"), train_txt).unwrap();
        std::fs::write(file("test"), test_txt).unwrap();
        let mut args: Vec<String> = flags.split(' ').map(String::from).collect();
        args.extend([
            "-c".into(),
            c.to_string(),
            "-e".into(),
            "1e-5".into(),
            "-q".into(),
        ]);
        args.extend([file("train"), file("model")]);
        run(
            "svm-train",
            &args.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        run(
            "svm-predict",
            &[&file("test"), &file("model"), &file("out")],
        );
        let predicted: Vec<usize> = std::fs::read_to_string(file("out"))
            .unwrap()
            .lines()
            .map(|l| l.trim().parse::<f64>().unwrap() as usize)
            .collect();
        let libsvm = read_model(Path::new(&file("model")));

        let params = SvmParams {
            smo: SmoParams {
                kernel,
                c,
                eps: 1e-5,
                ..SmoParams::default()
            },
            probability: false,
            ..SvmParams::default()
        };
        let ours = Svm::fit(&params, &classes, &dense, &train_y).unwrap();
        for (m, &rho) in ours.machines().iter().zip(&libsvm.rho) {
            assert!(
                (m.rho - rho).abs() < 1e-4,
                "{kernel:?} pair ({}, {}): rho {} vs libsvm {rho}",
                m.a,
                m.b,
                m.rho
            );
        }
        let total: usize = libsvm.nr_sv.iter().sum();
        assert!(
            ours.support_vectors().abs_diff(total) <= total / 50 + 1,
            "{kernel:?}: {} support vectors vs libsvm's {total}",
            ours.support_vectors()
        );
        for (t, x) in test_x.iter().enumerate() {
            let kvalue: Vec<f64> = libsvm
                .sv
                .iter()
                .map(|s| {
                    if precomputed {
                        kernel.eval_dense(&train_x[s[0].1 as usize - 1], x)
                    } else {
                        let mut v = vec![0f32; 256];
                        s.iter().for_each(|&(i, a)| v[i - 1] = a as f32);
                        kernel.eval_dense(&v, x)
                    }
                })
                .collect();
            let want = libsvm_decisions(&libsvm, &kvalue);
            let got = ours.decision_values(placekit::learn::svm::VectorRef::Dense(x));
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() < 1e-4,
                    "{kernel:?} test vector {t}: decision {g} vs libsvm {w}"
                );
            }
            assert_eq!(
                ours.predict(placekit::learn::svm::VectorRef::Dense(x)),
                predicted[t],
                "{kernel:?} test vector {t}"
            );
        }
    }
}
