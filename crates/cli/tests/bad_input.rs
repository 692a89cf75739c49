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

/// Runs placekit, which must succeed, and reads its stdout as JSON.
fn json_of(args: &[&str]) -> serde_json::Value {
    let out = placekit(args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("a JSON document on stdout")
}

/// Runs placekit with stdout (or stderr) a pipe that is closed before the command writes.
fn with_closed(args: &[&str], stderr: bool) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if stderr {
        drop(child.stderr.take());
    } else {
        drop(child.stdout.take());
    }
    child.wait_with_output().unwrap()
}

fn with_closed_stdout(args: &[&str]) -> Output {
    with_closed(args, false)
}

/// Stdout closed before the command writes: exit 0, and nothing on stderr.
fn quiet_with_closed_stdout(args: &[&str]) {
    let out = with_closed_stdout(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        text(&out.stderr)
    );
    assert_eq!(text(&out.stderr), "", "{args:?}");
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
        quiet_with_closed_stdout(&args);
    }
}

/// Issue 29, class 2: printing an error to a stderr that is closed (a pipe whose reader has
/// gone) must not panic (exit 101); the exit code stays the error's.
#[test]
fn a_closed_stderr_keeps_the_errors_exit_code() {
    let dir = tempfile::tempdir().unwrap();
    let bad_model = dir.path().join("bad.placekit");
    std::fs::write(&bad_model, b"not a model").unwrap();
    let bad_config = dir.path().join("bad.toml");
    std::fs::write(&bad_config, b"k = [").unwrap();
    let out_model = dir.path().join("m.placekit");
    let train = s(&demo().join("train")).to_string();
    for (args, code) in [
        (vec!["describe-model", s(&bad_model)], 1),
        (
            vec![
                "train",
                "--data",
                &train,
                "--config",
                s(&bad_config),
                "--out",
                s(&out_model),
            ],
            2,
        ),
        (
            vec![
                "eval",
                "--model",
                s(&bad_model),
                "--laser-log",
                s(&bad_model),
            ],
            1,
        ),
    ] {
        let out = with_closed(&args, true);
        assert_eq!(out.status.code(), Some(code), "{args:?}");
    }
    assert!(!out_model.exists());
}

/// A full stdout (`> file` on a full disk; /dev/full here) is an error that says it is stdout,
/// exit 1, for every kind of output: tables, model descriptions, per-frame lines, CSV rows.
#[test]
fn a_full_stdout_is_an_error_that_names_stdout() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI runs on Linux: /dev/full is missing"
        );
        return;
    }
    let d = demo();
    let model = s(&d.join("model.placekit")).to_string();
    let office = s(&d.join("train/office")).to_string();
    let mut images: Vec<PathBuf> = std::fs::read_dir(d.join("train/office"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    images.sort();
    let image = s(&images[0]).to_string();
    let laser_log = s(&d.join("laser-tour.txt")).to_string();
    let laser_model = s(&d.join("laser.placekit")).to_string();
    for args in [
        vec![
            "eval",
            "-q",
            "--model",
            &model,
            "--data",
            s(&d.join("train")),
        ],
        vec!["describe-model", &model],
        vec!["classify", "-q", "--model", &model, &office],
        vec!["describe", &image],
        vec!["segment-map", "--laser-log", &laser_log],
        vec![
            "map",
            "-q",
            "--model",
            &laser_model,
            "--laser-log",
            &laser_log,
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_placekit"))
            .args(&args)
            .stdout(Stdio::from(std::fs::File::create(full).unwrap()))
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(
            err.contains("stdout: No space left on device"),
            "{args:?}: {err}"
        );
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
        (vec!["--width", "1000000000"], "`width`: 1000000000 pixels"),
        (
            vec!["--max-pixels", "0"],
            "`max-pixels`: 0 pixels refuses every image",
        ),
        (
            vec!["--classifier", "boost", "--rounds", "100000000000"],
            "at most 1000000 rounds",
        ),
        // The parameter language (placekit::spec): malformed strings, each with what it
        // expected; a side that overflows its square is the memory error, not a wrapped one.
        (
            vec![
                "--descriptor",
                "gist",
                "--codebook",
                "som:18446744073709551615",
            ],
            "the most is 256x256",
        ),
        (
            vec!["--codebook", "soom:5x5"],
            "expected kmeans, none or som:SxS",
        ),
        (vec!["--codebook", "som:3x4"], "a square map"),
        (vec!["--classifier", "svm:poly"], "svm:chi2, svm:rbf"),
        (vec!["--integrate", "window:0"], "window:L (L >= 1 frames)"),
        (vec!["--gamma=-1"], "cv or a finite number > 0"),
        (vec!["--pca", "80.5"], "a variance fraction in (0, 1)"),
        (
            vec!["--descriptor", "gist", "--som-epochs", "1000000000000"],
            "at most 100000",
        ),
        // Issue 29, class 3: sizes are bounded before allocation.
        (
            vec!["--descriptor", "gist", "--gist-size", "1000000"],
            "at most 2048",
        ),
        (
            vec!["--config", "/dev/zero"],
            "byte 0 is NUL: not a text file",
        ),
        (
            vec!["--classifier", "svm:chi2", "--combine-kernels", "chi2-map"],
            "expected rbf, chi2",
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
    // Issue 29, class 5: counts of trials and splits (each trains a model) are bounded too,
    // before the data is read.
    for (protocol, count, says) in [
        ("exploratory", "--trials", "use 1..=100000"),
        ("random-splits", "--splits", "use 1..=10000"),
    ] {
        let args = ["eval", "--protocol", protocol, "--data", "/nonexistent"];
        let out = placekit(
            &[
                &args[..],
                &["--laser-log", "/nonexistent", count, "1000000000000"],
            ]
            .concat(),
        );
        expect(&out, 2, &[says]);
    }
    // A laser reading option and a map's cell size are checked before the log is read, and
    // keep their kind (a bad --resolution read as the log's invalid data, exit 1; a stride
    // of 0 meant 1, silently).
    for args in [
        vec!["train", "--scan-stride", "0", "--out", s(&out_model)],
        vec!["map", "--model", s(&out_model), "--scan-stride", "0"],
    ] {
        let out = placekit(&[&args[..], &["--laser-log", "/nonexistent.log"]].concat());
        expect(&out, 2, &["`scan-stride`"]);
    }
    for r in ["nan", "0", "-1"] {
        let range = format!("--max-range={r}");
        let args = [
            "train",
            "--laser-log",
            "/nonexistent.log",
            &range,
            "--out",
            s(&out_model),
        ];
        expect(&placekit(&args), 2, &["`max-range`"]);
    }
    for r in ["0", "nan", "-1e-3"] {
        for args in [vec!["map", "--model", s(&out_model)], vec!["segment-map"]] {
            let resolution = format!("--resolution={r}");
            let out =
                placekit(&[&args[..], &["--laser-log", "/nonexistent.log", &resolution]].concat());
            expect(&out, 2, &["`resolution`", "metres per cell"]);
        }
    }
    // Temporal numbers that were taken as given (NaN) or silently unused.
    for (flags, code, says) in [
        (vec!["--cusum-threshold", "nan"], 2, "`cusum-threshold`"),
        (vec!["--cusum-drift=inf"], 2, "`cusum-drift`"),
        (vec!["--switch-rate", "nan"], 2, "switch"),
        (
            vec!["--switch-rate", "0.5"],
            2,
            "it needs several --model or --fusion",
        ),
    ] {
        let args = [
            "eval",
            "--model",
            "/nonexistent.placekit",
            "--sequence",
            "/nonexistent.csv",
        ];
        expect(&placekit(&[&args[..], &flags[..]].concat()), code, &[says]);
    }
    // A tour's dwell of 0 frames was read as 1, silently.
    let out = placekit(&[
        "make-tour",
        "--labels",
        "/nonexistent/label.txt",
        "--images",
        "/nonexistent",
        "--dwell",
        "0",
        "--out",
        "/tmp/never.csv",
    ]);
    expect(&out, 2, &["`dwell`"]);
    // Issue 29, class 8: settings under which a simulation writes nothing useful.
    let sim_dir = tempfile::tempdir().unwrap();
    let sim = sim_dir.path().join("sim");
    for (flags, code, says) in [
        (vec!["--scans", "0"], 2, "`scans`"),
        (vec!["--door-width", "0"], 2, "`door-width`"),
        (vec!["--scans", "1000000000"], 2, "use 1..=100000"),
        (
            vec!["--categories", "garage"],
            1,
            "0 recordings from 1 world",
        ),
    ] {
        let args = ["simulate", "-q", "--generated", "1", "--out", s(&sim)];
        expect(&placekit(&[&args[..], &flags[..]].concat()), code, &[says]);
    }
    let args = [
        "simulate",
        "-q",
        "--generated",
        "1000000000",
        "--out",
        s(&sim),
    ];
    expect(&placekit(&args), 2, &["at most 100000"]);
    // Issue 29, debatable, decided: a bag topic that ROS 2 cannot name is refused before
    // anything is read or written.
    let bag = sim_dir.path().join("b.mcap");
    for topic in ["", "/scan ", "//scan", "/2d"] {
        let args = ["make-bag", "--topic", topic, "--out", s(&bag)];
        let out = placekit(&[&args[..], &["--laser-log", "/nonexistent.log"]].concat());
        expect(&out, 2, &["`topic`"]);
        assert!(!bag.exists());
    }
    // Issue 29, class 6: the same values in a configuration file meet the same checks (a NaN
    // used to become "unset", i.e. the default).
    let dir = tempfile::tempdir().unwrap();
    for (line, says) in [("p-stay = nan", "NaN"), ("p-stay = inf", "`p-stay`")] {
        let config = dir.path().join("c.toml");
        std::fs::write(&config, format!("{line}\n")).unwrap();
        let args = [
            "train",
            "--data",
            "/nonexistent/data",
            "--out",
            s(&out_model),
        ];
        let out = placekit(&[&args[..], &["--config", s(&config)]].concat());
        expect(&out, 2, &["p-stay", says]);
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
                "describe-model",
                s(&model),
                "--upgrade",
                "/nonexistent/m.placekit",
            ],
            "the folder /nonexistent does not exist",
        ),
        (
            vec!["describe-model", s(&model), "--upgrade", s(d)],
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

/// Issue 29, class 1: an output that is a FIFO or a device is written in place, never
/// replaced by a regular file (as root, `--out /dev/null` used to replace /dev/null).
#[cfg(unix)]
#[test]
fn outputs_to_fifos_and_devices_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let d = demo();
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("report.json");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.expect("mkfifo runs").success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(&fifo).unwrap())
    };
    let model = s(&d.join("model.placekit")).to_string();
    let tour = s(&d.join("tour.csv")).to_string();
    let eval_json = |json: &str| {
        placekit(&[
            "eval",
            "-q",
            "--model",
            &model,
            "--sequence",
            &tour,
            "--json",
            json,
        ])
    };
    expect(&eval_json(s(&fifo)), 0, &[]);
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "the FIFO is still a FIFO");
    let json = reader.join().unwrap();
    assert!(
        json.contains("\"overall_accuracy\""),
        "the reader got the report: {json}"
    );
    // /dev/stdout (a link to the pipe the test reads) gets the report as well.
    let out = eval_json("/dev/stdout");
    expect(&out, 0, &[]);
    assert!(text(&out.stdout).contains("\"overall_accuracy\""));
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // Nothing was left beside the FIFO.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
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
    // With --lenient the file is skipped, said on stderr and counted in the summary.
    let out = placekit(&[
        "train",
        "--data",
        s(dir.path()),
        "--k",
        "2",
        "--out",
        s(&out_model),
        "--lenient",
    ]);
    expect(&out, 0, &["skipped", "cut.jpg", "damaged JPEG"]);
    assert!(
        text(&out.stdout).contains("trained on 10 images")
            && text(&out.stdout).contains("1 unreadable image(s) skipped"),
        "{}",
        text(&out.stdout)
    );
    assert!(out_model.exists());
    std::fs::remove_file(&out_model).unwrap();
    // Classified with the good ones: the damaged frame gets its error line, the others answers.
    let model = d.join("model.placekit");
    let good = &photos[0];
    let out = placekit(&["classify", "--model", s(&model), s(good), s(&cut), s(good)]);
    expect(&out, 0, &["classified one by one"]);
    let lines: Vec<String> = text(&out.stdout).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 4);
    assert!(
        lines[1].ends_with(",ok") && lines[3].ends_with(",ok"),
        "{lines:?}"
    );
    assert!(
        lines[2].starts_with("1,")
            && lines[2].contains("cut.jpg: cannot decode image: damaged JPEG"),
        "{lines:?}"
    );
    let out = placekit(&[
        "classify",
        "--model",
        s(&model),
        s(good),
        s(&cut),
        "--strict",
    ]);
    expect(&out, 1, &["frame 1", "cut.jpg", "damaged JPEG"]);
}

/// Writes `content` to `name` in `dir` and returns the path as a string.
fn file(dir: &Path, name: &str, content: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    s(&p).to_string()
}

#[test]
fn damaged_label_and_sequence_files_are_named_errors() {
    let d = demo();
    let t = tempfile::tempdir().unwrap();
    let dir = t.path();
    let model = s(&d.join("model.placekit")).to_string();
    let train = s(&d.join("train")).to_string();
    let tour_out = s(&dir.join("t.csv")).to_string();
    let frame = s(&d.join("tour/00000.pgm")).to_string();
    let make_tour = |labels: &str| {
        placekit(&[
            "make-tour",
            "--labels",
            labels,
            "--images",
            &train,
            "--out",
            &tour_out,
        ])
    };
    std::fs::create_dir(dir.join("huge")).unwrap();
    let huge = file(
        &dir.join("huge"),
        "label.txt",
        b"1/\n4000000000\n1 2 kitchen\n-1 -1 end\n-1 -1 end\n",
    );
    expect(
        &make_tour(&huge),
        1,
        &["label.txt:2", "4000000000 frames", "limit"],
    );
    std::fs::create_dir(dir.join("overlap")).unwrap();
    let overlap = file(
        &dir.join("overlap"),
        "label.txt",
        b"1/\n9\n1 5 kitchen\n4 9 bedroom\n-1 -1 end\n-1 -1 end\n",
    );
    expect(&make_tour(&overlap), 1, &["label.txt:4", "overlaps"]);
    let time = file(dir, "time.lst", b"tabc_x0_y0_a0.jpeg CR-A\n");
    expect(&make_tour(&time), 1, &["time.lst:1", "is not a number"]);
    let back = file(
        dir,
        "back.lst",
        b"t5.0_x0_y0_a0.jpeg CR-A\nt4.0_x0_y0_a0.jpeg CR-A\n",
    );
    expect(&make_tour(&back), 1, &["back.lst:2", "time goes backwards"]);
    let empty = file(dir, "empty.lst", b"\n");
    expect(&make_tour(&empty), 1, &["empty.lst", "no images"]);
    assert!(!dir.join("t.csv").exists());

    let eval = |seq: &str| placekit(&["eval", "--model", &model, "--sequence", seq]);
    let nocomma = file(dir, "nocomma.csv", format!("{frame}\n").as_bytes());
    expect(
        &eval(&nocomma),
        1,
        &["nocomma.csv:1", "expected `path,label[,segment[,time]]`"],
    );
    let five = file(
        dir,
        "five.csv",
        format!("{frame},bedroom,0,1.5,x\n").as_bytes(),
    );
    expect(&eval(&five), 1, &["five.csv:1", "found 5 fields"]);
    let four = file(dir, "four.csv", format!("{frame},bedroom,0,x\n").as_bytes());
    expect(
        &eval(&four),
        1,
        &["four.csv:1", "time `x` is not a finite number"],
    );
    let unscored = file(dir, "unscored.csv", format!("{frame},garden\n").as_bytes());
    expect(
        &eval(&unscored),
        1,
        &["unscored.csv", "no frame to score", "garden", "bedroom"],
    );
    // Scans take the same road: a log none of whose labels the model knows scores nothing.
    let tour = std::fs::read_to_string(demo().join("laser-tour.txt")).unwrap();
    let garden: String = tour
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(' ').collect();
            if !l.starts_with('#') && f.len() > 1 {
                f[1] = "garden";
            }
            f.join(" ") + "\n"
        })
        .collect();
    let scans = file(dir, "garden.txt", garden.as_bytes());
    let laser = s(&demo().join("laser.placekit")).to_string();
    let out = placekit(&["eval", "--model", &laser, "--laser-log", &scans]);
    expect(
        &out,
        1,
        &["garden.txt", "no frame to score", "garden", "corridor"],
    );
    // A protocol of images with scans is a usage error, not ignored.
    let out = placekit(&[
        "eval",
        "--laser-log",
        &scans,
        "--protocol",
        "leave-one-group-out",
    ]);
    expect(&out, 2, &["--laser-log", "single-shot / exploratory"]);
}

#[test]
fn training_and_evaluation_flags_that_would_mislead() {
    let d = demo();
    let t = tempfile::tempdir().unwrap();
    let model = s(&d.join("model.placekit")).to_string();
    let tour = s(&d.join("tour.csv")).to_string();
    // One class: a model that would answer it everywhere with posterior 1.
    let one = t.path().join("one/bedroom");
    std::fs::create_dir_all(&one).unwrap();
    for e in std::fs::read_dir(d.join("train/bedroom")).unwrap().take(10) {
        let p = e.unwrap().path();
        std::fs::copy(&p, one.join(p.file_name().unwrap())).unwrap();
    }
    let m = s(&t.path().join("m.placekit")).to_string();
    let out = placekit(&[
        "train",
        "--data",
        s(&t.path().join("one")),
        "--k",
        "2",
        "--out",
        &m,
    ]);
    expect(&out, 1, &["two classes or more", "only `bedroom`"]);
    // Training flags on a trained model.
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        &tour,
        "--descriptor",
        "crfh",
        "--k",
        "7",
        "--mirror-training",
    ]);
    expect(
        &out,
        2,
        &["--descriptor, --k, --mirror-training", "already trained"],
    );
    // The temporal flags stay: they override the model's filter.
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        &tour,
        "--no-filter",
    ]);
    expect(&out, 0, &[]);
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        &tour,
        "--save-model",
        &m,
    ]);
    expect(&out, 2, &["--save-model", "train-test"]);
    let out = placekit(&[
        "eval",
        "--protocol",
        "train-test",
        "--data",
        s(&d.join("train")),
        "--k",
        "4",
        "--save-model",
        &m,
        "--quiet",
    ]);
    expect(&out, 0, &[]);
    assert!(text(&out.stdout).contains("wrote"));
    let out = placekit(&["describe-model", &m]);
    expect(&out, 0, &[]);
    // A pixel limit below the images' size.
    let out = placekit(&[
        "train",
        "--data",
        s(&d.join("train")),
        "--max-pixels",
        "100",
        "--out",
        &m,
    ]);
    expect(&out, 1, &["pixels, over the limit of 100 pixels"]);
}

#[test]
fn a_stream_goes_on_past_bad_frames_unless_strict() {
    let d = demo();
    let model = s(&d.join("model.placekit")).to_string();
    let f0 = s(&d.join("tour/00000.pgm")).to_string();
    let f1 = s(&d.join("tour/00001.pgm")).to_string();
    let mut input = format!("{f0}\n\n   \n/nonexistent/frame.pgm\n").into_bytes();
    input.extend_from_slice(b"\xff\xfe.pgm\n");
    input.extend_from_slice(format!("{f1}\n").as_bytes());
    let run = |extra: &[&str]| {
        let mut args = vec!["classify", "--model", &model, "--list", "-"];
        args.extend_from_slice(extra);
        let mut child = Command::new(env!("CARGO_BIN_EXE_placekit"))
            .args(&args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        {
            use std::io::Write;
            child.stdin.take().unwrap().write_all(&input).unwrap();
        }
        child.wait_with_output().unwrap()
    };
    let out = run(&[]);
    expect(&out, 0, &[]);
    let lines: Vec<String> = text(&out.stdout).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 5, "{lines:?}");
    assert!(lines[0].ends_with(",status"));
    // Blank lines use no frame number; the bad frames have their own lines.
    assert!(lines[1].starts_with("0,") && lines[1].ends_with(",ok"));
    assert!(lines[2].starts_with("1,/nonexistent/frame.pgm,") && lines[2].contains("error: "));
    assert!(lines[3].starts_with("2,") && lines[3].contains("not UTF-8"));
    assert!(lines[4].starts_with("3,") && lines[4].ends_with(",ok"));
    let out = run(&["--format", "jsonl"]);
    let rows: Vec<serde_json::Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows[0]["status"], "ok");
    assert_eq!(
        rows[0]["classes"],
        serde_json::json!(["bedroom", "corridor", "kitchen", "office"])
    );
    assert_eq!(rows[1]["status"], "error");
    assert!(rows[1]["error"].as_str().unwrap().contains("frame.pgm"));
    let out = run(&["--strict"]);
    expect(&out, 1, &["frame 1", "/nonexistent/frame.pgm"]);
    assert_eq!(text(&out.stdout).lines().count(), 2);
}

#[test]
fn outputs_a_user_can_read_without_decoding() {
    let d = demo();
    let model = s(&d.join("model.placekit")).to_string();
    // The confusion table names its columns.
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        s(&d.join("tour.csv")),
        "--confusion",
    ]);
    expect(&out, 0, &[]);
    assert!(text(&out.stdout).contains("truth \\ predicted  bedroom corridor kitchen office"));
    // describe --format csv has a header and keeps the codewords.
    let out = placekit(&[
        "describe",
        s(&d.join("tour/00000.pgm")),
        "--model",
        &model,
        "--format",
        "csv",
    ]);
    expect(&out, 0, &[]);
    let lines: Vec<String> = text(&out.stdout).lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header.len(), 1 + 16 * 256 + 16);
    assert_eq!(header[16 * 256 + 1], "codeword_0");
    assert_eq!(lines[1].split(',').count(), header.len());
    // make-tour writes paths relative to the tour file: the two move together.
    let t = tempfile::tempdir().unwrap();
    let data = t.path().join("data");
    std::fs::create_dir_all(data.join("tours")).unwrap();
    for class in ["bedroom", "kitchen"] {
        let to = data.join("images").join(class);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(d.join("train").join(class))
            .unwrap()
            .take(3)
        {
            let p = e.unwrap().path();
            std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
        }
    }
    let labels = file(t.path(), "labels.csv", b"a.jpg,bedroom\nb.jpg,kitchen\n");
    let out = placekit(&[
        "make-tour",
        "--labels",
        &labels,
        "--images",
        s(&data.join("images")),
        "--out",
        s(&data.join("tours/t.csv")),
    ]);
    expect(&out, 0, &[]);
    let csv = std::fs::read_to_string(data.join("tours/t.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("../images/"),
        "{csv}"
    );
    let moved = t.path().join("moved");
    std::fs::rename(&data, &moved).unwrap();
    let out = placekit(&[
        "classify",
        "--model",
        &model,
        "--sequence",
        s(&moved.join("tours/t.csv")),
        "--strict",
    ]);
    expect(&out, 0, &[]);
    assert_eq!(text(&out.stdout).lines().count(), 3);
}

#[test]
fn damaged_model_files_are_named_errors_and_nothing_runs() {
    let d = demo();
    let t = tempfile::tempdir().unwrap();
    let good = std::fs::read(d.join("model.placekit")).unwrap();
    // Format 6: the version is the document's (the safetensors metadata holds it as JSON in a
    // JSON string, its quotes escaped).
    let needle = format!(r#"\"version\":{}"#, placekit::model_file::FORMAT_VERSION);
    let at = good
        .windows(needle.len())
        .position(|w| w == needle.as_bytes())
        .expect("the format version in the document");
    // The header (its length first, 8 bytes little-endian) rewritten with the next version,
    // padded with spaces to its old length's multiple of 8 as safetensors pads it.
    let n = u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
    let mut header = String::from_utf8(good[8..8 + n].to_vec())
        .unwrap()
        .replacen(
            &needle,
            &format!(
                r#"\"version\":{}"#,
                placekit::model_file::FORMAT_VERSION + 1
            ),
            1,
        );
    while header.len() % 8 != 0 {
        header.push(' ');
    }
    let mut newer = (header.len() as u64).to_le_bytes().to_vec();
    newer.extend_from_slice(header.as_bytes());
    newer.extend_from_slice(&good[8 + n..]);
    assert!(at > 8);
    let mut flipped = good.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0x55;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "half.placekit",
            good[..good.len() / 2].to_vec(),
            "truncated",
        ),
        (
            "header.placekit",
            good[..20].to_vec(),
            "truncated model file: 20 bytes, shorter than its header says",
        ),
        ("newer.placekit", newer, "written by a newer placekit"),
        ("flipped.placekit", flipped, "checksum mismatch"),
        (
            "photo.placekit",
            b"\xff\xd8\xff\xe0 a JPEG".to_vec(),
            "not a placekit model file",
        ),
    ];
    let tour = d.join("tour.csv");
    for (name, bytes, says) in cases {
        let m = file(t.path(), name, &bytes);
        expect(&placekit(&["describe-model", &m]), 1, &[name, says]);
        let out = placekit(&["eval", "--model", &m, "--sequence", s(&tour)]);
        expect(&out, 1, &[name, says]);
        assert_eq!(text(&out.stdout), "");
    }
}

/// A grey PGM of `w` x `h` pixels all `value` (a header alone when `pixels` is false).
fn pgm(path: &Path, (w, h): (usize, usize), value: u8, pixels: bool) {
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    if pixels {
        bytes.extend(std::iter::repeat_n(value, w * h));
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn bad_maps_get_named_errors() {
    let dir = tempfile::tempdir().unwrap();
    let free = dir.path().join("free.pgm");
    pgm(&free, (80, 60), 255, true);
    let walls = dir.path().join("walls.pgm");
    pgm(&walls, (80, 60), 0, true);
    let one = dir.path().join("one.pgm");
    pgm(&one, (1, 1), 255, true);
    let huge = dir.path().join("huge.pgm");
    pgm(&huge, (20_000, 20_000), 0, false);
    let yaml = dir.path().join("gone.yaml");
    std::fs::write(
        &yaml,
        "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n",
    )
    .unwrap();
    let cases: [(&Path, i32, &[&str]); 5] = [
        (&free, 1, &["free.pgm", "every cell free"]),
        (&walls, 1, &["walls.pgm", "no free cell"]),
        (&one, 1, &["one.pgm", "1 x 1", "every cell free"]),
        (&huge, 1, &["huge.pgm", "20000 x 20000", "over the budget"]),
        (&yaml, 1, &["gone.yaml", "gone.pgm", "does not exist"]),
    ];
    for (map, code, says) in cases {
        let out = placekit(&["segment-map", s(map)]);
        expect(&out, code, says);
    }
    // A bad parameter is exit 2, before the map is read.
    let out = placekit(&["segment-map", s(&walls), "--merge-islands", "2"]);
    expect(&out, 2, &["merge-islands"]);
    let out = placekit(&["segment-map", s(&walls), "--method", "watershed"]);
    expect(&out, 2, &["method", "morphological, distance, voronoi"]);
}

/// The good path beside the bad ones: a real test map cut into rooms, scored, its room-id
/// image and picture written, the rooms printed as JSON.
#[test]
fn a_test_map_is_segmented_scored_and_written() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let maps = data.join("laser/labelled-maps-ipa/test-maps");
    let dir = tempfile::tempdir().unwrap();
    let (labels, picture) = (dir.path().join("rooms.png"), dir.path().join("picture.png"));
    let doc = json_of(&[
        "segment-map",
        s(&maps.join("office_a_furnitures.png")),
        "--ground-truth",
        s(&maps.join("office_a_gt_segmentation.png")),
        "--labels",
        s(&labels),
        "--picture",
        s(&picture),
        "--json",
    ]);
    let rooms = doc["rooms"].as_array().unwrap();
    assert!(rooms.len() >= 20, "{} rooms", rooms.len());
    let area: f64 = rooms.iter().map(|r| r["area_m2"].as_f64().unwrap()).sum();
    assert!(area > 200.0, "{area} m²");
    let doors = doc["doorways"].as_array().unwrap();
    assert!(doors.len() + 1 >= rooms.len(), "{} doorways", doors.len());
    assert!(doors
        .iter()
        .all(|d| d["rooms"][0].as_u64() < d["rooms"][1].as_u64()));
    assert!(doc["recall"].as_f64().unwrap() > 0.8, "{doc}");
    assert!(doc["precision"].as_f64().unwrap() > 0.8, "{doc}");
    assert!(labels.is_file() && picture.is_file() && labels.with_extension("yaml").is_file());
    // Nothing else left behind (no temporary files).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    // A map built from a corrected log (Freiburg 079), saved as a ROS map and segmented again
    // from it: the same rooms.
    let log = data.join("laser/carmen/freiburg-079-corrected.log.gz");
    let yaml = dir.path().join("fr79.yaml");
    let out = placekit(&[
        "segment-map",
        "--laser-log",
        s(&log),
        "--save-map",
        s(&yaml),
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let built: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rooms = built["rooms"].as_array().unwrap().len();
    assert!((10..60).contains(&rooms), "{rooms} rooms in Freiburg 079");
    let out = placekit(&["segment-map", s(&yaml), "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let again: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(again["rooms"], built["rooms"]);
    // Stdout closed early (`| head`): exit 0, no panic.
    let map = maps.join("office_a.png");
    for args in [
        vec!["segment-map", s(&map)],
        vec!["segment-map", s(&map), "--json"],
    ] {
        quiet_with_closed_stdout(&args);
    }
}

#[test]
fn a_log_labels_its_map_rooms_and_writes_them_out() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let log = data.join("laser/carmen/freiburg-079-corrected.log.gz");
    let labels = data.join("laser/carmen/freiburg-079-place-labels.csv");
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("left.placekit");
    let half = |part: &'static str| {
        vec![
            "--laser-log",
            s(&log),
            "--labels",
            s(&labels),
            "--split",
            "x:median",
            "--part",
            part,
        ]
    };
    let mut train = vec!["-q", "train", "--out", s(&model)];
    train.extend(half("below"));
    let out = placekit(&train);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (ids, picture, geojson) = (
        dir.path().join("ids.png"),
        dir.path().join("labelled.png"),
        dir.path().join("rooms.geojson"),
    );
    let mut map = vec!["-q", "map", "--model", s(&model), "--json"];
    map.extend(half("above"));
    map.extend([
        "--room-ids",
        s(&ids),
        "--picture",
        s(&picture),
        "--geojson",
        s(&geojson),
    ]);
    let doc = json_of(&map);
    let score = &doc["score"];
    assert!(score["area_share"].as_f64().unwrap() >= 0.95, "{doc}");
    let rooms = doc["rooms"].as_array().unwrap();
    let seen: Vec<_> = rooms
        .iter()
        .filter(|r| r.get("category").is_some())
        .collect();
    assert_eq!(seen.len() as u64, score["rooms"].as_u64().unwrap());
    assert!(seen
        .iter()
        .all(|r| ["room", "corridor"].contains(&r["category"].as_str().unwrap())));
    // The three outputs, and nothing else (the model and them).
    let yaml = std::fs::read_to_string(ids.with_extension("yaml")).unwrap();
    assert!(
        yaml.contains("categories:") && yaml.contains("category: corridor"),
        "{yaml}"
    );
    assert!(picture.is_file());
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    assert_eq!(gj["features"].as_array().unwrap().len(), rooms.len());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 5);
    // Online: the same scans classified with the room-id image, one room per line, and every
    // room change between two rooms that share a doorway (the scans are 10 Hz apart; the half's
    // gaps in time may jump).
    let mut classify = vec!["-q", "classify", "--model", s(&model)];
    classify.extend(half("above"));
    let ids_yaml = ids.with_extension("yaml");
    classify.extend(["--rooms", s(&ids_yaml)]);
    let out = placekit(&classify);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = text(&out.stdout);
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .ends_with(",status,room,room_category,room_confidence,event"));
    let doors: Vec<(u64, u64)> = doc["doorways"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["rooms"][0].as_u64().unwrap(),
                d["rooms"][1].as_u64().unwrap(),
            )
        })
        .collect();
    let (mut changes, mut through_doors, mut n) = (0, 0, 0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 12, "{line}");
        assert!(
            !f[8].is_empty() && ["room", "corridor"].contains(&f[9]),
            "{line}"
        );
        n += 1;
        if let Some(rest) = f[11].strip_prefix("entered room ") {
            if let Some((b, a)) = rest.split_once(" from room ") {
                let (a, b): (u64, u64) = (a.parse().unwrap(), b.parse().unwrap());
                changes += 1;
                through_doors += doors.contains(&(a.min(b), a.max(b))) as usize;
            }
        }
    }
    assert_eq!(n, doc["scans"].as_u64().unwrap());
    assert!(changes >= 10, "{changes} room changes");
    assert!(
        through_doors * 10 >= changes * 9,
        "{through_doors} of {changes} through doorways"
    );
    // Named errors: a room class the model lacks, a rule that does not exist (exit 2), no
    // scans.
    let mut bad = map.clone();
    bad.extend(["--room-classes", "kitchen"]);
    expect(
        &placekit(&bad),
        2,
        &["room-classes", "kitchen", "corridor, doorway, room"],
    );
    let mut bad = map.clone();
    bad.extend(["--room-decision", "median"]);
    expect(&placekit(&bad), 2, &["room-decision", "median"]);
    expect(
        &placekit(&["map", "--model", s(&model)]),
        2,
        &["--laser-log"],
    );
    expect(
        &placekit(&["classify", "--model", s(&model), "--rooms", s(&ids)]),
        2,
        &["--rooms", "--laser-log"],
    );
}

#[test]
fn a_whole_room_model_labels_the_room_its_scans_are_in() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let rooms = dir.path().join("rooms");
    let plans = data.join("laser/floorplans-r2v/plans");
    let out = placekit(&[
        "-q",
        "simulate",
        "--plans",
        s(&plans),
        "--limit",
        "8",
        "--out",
        s(&rooms),
        "--seed",
        "1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let model = dir.path().join("rooms.placekit");
    let classes = "living_room,corridor,bathroom,bedroom";
    let out = placekit(&[
        "-q",
        "train",
        "--laser-log",
        s(&rooms),
        "--classes",
        classes,
        "--per-room",
        "--classifier",
        "svm:linear",
        "--out",
        s(&model),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("room summary"),
        "{}",
        text(&out.stdout)
    );
    // One recorded room: its map is one room, decided once from the summary of all its scans.
    let bedrooms = rooms.join("bedroom");
    let room = std::fs::read_dir(&bedrooms)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let doc = json_of(&[
        "-q",
        "map",
        "--model",
        s(&model),
        "--laser-log",
        s(&room),
        "--json",
    ]);
    let seen: Vec<_> = doc["rooms"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r.get("category").is_some())
        .collect();
    assert!(!seen.is_empty(), "{doc}");
    let scans: u64 = seen.iter().map(|r| r["scans"].as_u64().unwrap()).sum();
    // Every scan of the file is in the room or counted out of it.
    let rows = std::fs::read_to_string(&room)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .count() as u64;
    assert_eq!(scans + doc["unplaced_scans"].as_u64().unwrap(), rows);
    assert!(seen
        .iter()
        .all(|r| classes.contains(r["category"].as_str().unwrap())));
    assert_eq!(seen[0]["true_category"], "bedroom");
    // A log of one recording with mixed labels has no room to learn from, unless its rooms are
    // cut from its map (here the whole of building 079: a smoke test, tested on itself).
    let log = data.join("laser/carmen/freiburg-079-corrected.log.gz");
    let labels = data.join("laser/carmen/freiburg-079-place-labels.csv");
    let b79 = dir.path().join("b79-rooms.placekit");
    let input = ["--laser-log", s(&log), "--labels", s(&labels)];
    let with_input = |head: &[&'static str], tail: &[&str]| -> Vec<String> {
        head.iter()
            .chain(&input)
            .chain(tail)
            .map(|a| a.to_string())
            .collect()
    };
    let args = with_input(
        &["-q", "train", "--per-room", "--rooms-from-map"],
        &["--classifier", "svm:linear", "--out", s(&b79)],
    );
    let out = placekit(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let said = text(&out.stdout);
    assert!(
        said.contains("rooms cut from the maps of 1 recording(s) (corridor"),
        "{said}"
    );
    assert!(!said.contains("doorway"), "{said}");
    let args = with_input(&["-q", "map", "--json"], &["--model", s(&b79)]);
    let doc = json_of(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(doc["score"]["area_share"].as_f64().unwrap() > 0.8, "{doc}");
    let x = dir.path().join("x.placekit");
    let args = with_input(&["train", "--per-room"], &["--out", s(&x)]);
    let out = placekit(&args.iter().map(String::as_str).collect::<Vec<_>>());
    expect(&out, 1, &["no room to train on"]);
}
