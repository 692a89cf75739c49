//! Running the `placekit` binary from the CLI tests.

#![allow(dead_code, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `placekit` with `args` and collects its output.
pub fn placekit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(args)
        .output()
        .expect("the placekit binary runs")
}

/// Runs `placekit` with `args` in the folder `dir` and collects its output.
pub fn placekit_in<'a>(dir: &Path, args: impl IntoIterator<Item = &'a str>) -> Output {
    Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the placekit binary runs")
}

/// Bytes of an output stream as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Asserts that a run exited with `code` and said `needle` on stderr.
pub fn assert_fails(out: &Output, code: i32, needle: &str) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

/// The image files of each class folder of `train`, classes and files in name order.
fn classes_and_files(train: &Path) -> Vec<(String, Vec<PathBuf>)> {
    let sorted = |dir: &Path| {
        let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
            .expect("a readable folder")
            .map(|e| e.expect("a folder entry").path())
            .collect();
        v.sort();
        v
    };
    sorted(train)
        .into_iter()
        .map(|class| {
            let label = class
                .file_name()
                .expect("a class folder")
                .to_string_lossy()
                .into_owned();
            (label, sorted(&class))
        })
        .collect()
}

/// Deals each class's images of `train` round-robin into `groups` folders
/// `out/home1 .. out/homeN/<class>/` (synthetic homes for leave-one-group-out).
pub fn deal_round_robin(train: &Path, out: &Path, groups: usize) {
    for (label, files) in classes_and_files(train) {
        for (i, f) in files.iter().enumerate() {
            let dst = out.join(format!("home{}", i % groups + 1)).join(&label);
            std::fs::create_dir_all(&dst).expect("a writable folder");
            std::fs::copy(f, dst.join(f.file_name().expect("a file")))
                .expect("the image is copied");
        }
    }
}

/// A `path,label` sequence CSV of every `of`-th image of `train` from the `which`-th on,
/// counting over all classes in order (the images dealt alternately into `of` recordings).
pub fn sequence_csv(train: &Path, of: usize, which: usize) -> String {
    let mut csv = String::from("path,label\n");
    let mut n = 0;
    for (label, files) in classes_and_files(train) {
        for f in files {
            if n % of == which {
                csv.push_str(&format!("{},{label}\n", f.display()));
            }
            n += 1;
        }
    }
    csv
}
