//! The bad-input suite of `docs/reliability.md`, through the `placekit` binary: each case gets
//! the exit code and the message the table promises, and nothing is lost or left behind.
//! Exit codes: 2 for an invalid argument or parameter value (output paths included, checked
//! before any work), 1 for a failure while working, 0 when stdout is closed early.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod run;

#[path = "../../placekit/tests/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use run::{placekit, text};
use std::sync::OnceLock;

/// The demo's files, made once for all the tests of this file.
fn demo() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let out = placekit(&["demo", "--quiet", "--out", dir.to_str().unwrap()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        dir
    })
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts the exit code and that stderr contains every one of `says`.
fn expect(out: &Output, code: i32, says: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    for w in says {
        assert!(err.contains(w), "expected `{w}` in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

/// Runs placekit with stdout a pipe that is closed before the command writes.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let d = demo();
    let model = d.join("model.placekit");
    let tour = d.join("tour.csv");
    let list = d.join("list.txt");
    let frames: Vec<String> = (0..40)
        .map(|i| s(&d.join(format!("tour/{i:05}.pgm"))).to_string())
        .collect();
    std::fs::write(&list, frames.join("\n")).unwrap();
    let frame = d.join("tour/00000.pgm");
    for args in [
        vec!["eval", "--model", s(&model), "--sequence", s(&tour)],
        vec![
            "eval",
            "--model",
            s(&model),
            "--sequence",
            s(&tour),
            "--sweep-window",
            "1,5,inf",
        ],
        vec!["describe-model", s(&model)],
        vec!["classify", "--model", s(&model), "--list", s(&list)],
        vec![
            "classify",
            "--model",
            s(&model),
            "--list",
            s(&list),
            "--format",
            "jsonl",
        ],
        vec!["describe", s(&frame)],
        vec!["describe", s(&frame), "--format", "csv"],
    ] {
        let out = with_closed_stdout(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert_eq!(text(&out.stderr), "", "{args:?}");
    }
}

#[test]
fn invalid_parameters_exit_2_before_reading_the_data() {
    let d = demo();
    let out_model = d.join("never.placekit");
    for (flags, says) in [
        (vec!["--k", "0"], "`k`"),
        (vec!["--grid", "0"], "`grid`"),
        (
            vec!["--descriptor", "gist", "--codebook", "som:3000x3000"],
            "the most is 256x256",
        ),
        (
            vec!["--descriptor", "gist", "--som-epochs", "0"],
            "`som-epochs`",
        ),
        (
            vec!["--codebook", "som:10x10"],
            "a SOM quantizes one global",
        ),
    ] {
        // A data folder that does not exist: the parameter error must come first.
        let mut args = vec![
            "train",
            "--data",
            "/nonexistent/data",
            "--out",
            s(&out_model),
        ];
        args.extend(flags);
        expect(&placekit(&args), 2, &[says]);
    }
    assert!(!out_model.exists());
}

#[test]
fn output_paths_are_checked_before_the_work() {
    let d = demo();
    let model = d.join("model.placekit");
    let before = std::fs::read(&model).unwrap();
    let tour = d.join("tour.csv");
    let train = d.join("train");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "train",
                "--data",
                s(&train),
                "--out",
                "/nonexistent/m.placekit",
            ],
            "the folder /nonexistent does not exist",
        ),
        (
            vec!["train", "--data", s(&train), "--out", s(d)],
            "it is a folder",
        ),
        (
            vec![
                "eval",
                "--model",
                s(&model),
                "--sequence",
                s(&tour),
                "--json",
                s(&model),
            ],
            "which the output would replace",
        ),
        (
            vec![
                "eval",
                "--model",
                s(&model),
                "--sequence",
                s(&tour),
                "--plot",
                "t.pdf",
            ],
            "unknown plot format `.pdf`",
        ),
        (
            vec![
                "classify",
                "--model",
                s(&model),
                s(&tour),
                "--plot",
                "/nonexistent/t.png",
            ],
            "does not exist",
        ),
    ];
    for (args, says) in cases {
        let out = placekit(&args);
        expect(&out, 2, &[says]);
        assert_eq!(text(&out.stdout), "", "{args:?}: no work was done");
    }
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "the model is intact"
    );
}

#[cfg(unix)]
#[test]
fn model_writes_go_through_symlinks_and_clear_stale_temporaries() {
    let d = demo();
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("v1.placekit");
    std::fs::write(&real, b"old").unwrap();
    let link = dir.path().join("current.placekit");
    std::os::unix::fs::symlink("v1.placekit", &link).unwrap();
    // A writer killed during its write left this (no process has that pid).
    let stale = dir.path().join(format!("v1.placekit.{}.tmp", u32::MAX - 1));
    std::fs::write(&stale, b"half a model").unwrap();
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        s(&d.join("train")),
        "--k",
        "4",
        "--out",
        s(&link),
    ]);
    expect(&out, 0, &[]);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let out = placekit(&["describe-model", s(&real)]);
    expect(&out, 0, &[]);
    assert!(!stale.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn damaged_jpegs_fail_training_and_classification_naming_the_file() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let d = demo();
    let src = data.join("rooms6/test/kitchen");
    let mut photos: Vec<PathBuf> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    photos.sort();
    let dir = tempfile::tempdir().unwrap();
    for class in ["kitchen", "bedroom"] {
        std::fs::create_dir(dir.path().join(class)).unwrap();
        for p in &photos[..5] {
            std::fs::copy(p, dir.path().join(class).join(p.file_name().unwrap())).unwrap();
        }
    }
    let bytes = std::fs::read(&photos[5]).unwrap();
    let cut = dir.path().join("bedroom/cut.jpg");
    std::fs::write(&cut, &bytes[..bytes.len() * 97 / 100]).unwrap();
    let out_model = dir.path().join("m.placekit");
    let out = placekit(&[
        "train",
        "--data",
        s(dir.path()),
        "--k",
        "2",
        "--out",
        s(&out_model),
    ]);
    expect(&out, 1, &["cut.jpg", "damaged JPEG"]);
    assert!(!out_model.exists());
    let out = placekit(&["classify", "--model", s(&d.join("model.placekit")), s(&cut)]);
    expect(&out, 1, &["cut.jpg", "damaged JPEG"]);
}
