//! The `placekit` binary as a user runs it: exit codes, error messages naming the file,
//! outputs that parse, the demo's files feeding the other commands.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod run;

use std::path::Path;
use std::process::{Command, Output};

use run::{placekit, text};

/// Runs the demo into `dir` once and returns the model path.
fn demo_into(dir: &Path) -> String {
    let out = placekit(&["demo", "--quiet", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("SYNTHETIC"),
        "the demo says it is synthetic: {stdout}"
    );
    assert!(stdout.contains("with the Bayesian filter"));
    dir.join("model.placekit").to_string_lossy().into_owned()
}

#[test]
fn every_command_has_help() {
    for cmd in [
        "train",
        "eval",
        "classify",
        "describe",
        "describe-model",
        "make-tour",
        "demo",
        "simulate",
        "compare",
        "learn-parts",
        "report",
        "make-bag",
    ] {
        let out = placekit(&[cmd, "--help"]);
        assert!(out.status.success(), "{cmd} --help");
        assert!(text(&out.stdout).contains("Usage"), "{cmd}");
    }
}

#[test]
fn bad_usage_exits_2_and_failures_exit_1_naming_the_file() {
    assert_eq!(placekit(&["train"]).status.code(), Some(2));
    assert_eq!(placekit(&["no-such-command"]).status.code(), Some(2));
    assert_eq!(placekit(&["eval", "--data", "x"]).status.code(), Some(2));
    let out = placekit(&["describe-model", "/nonexistent/model.placekit"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("/nonexistent/model.placekit"),
        "{}",
        text(&out.stderr)
    );
    let d = tempfile::tempdir().unwrap();
    let junk = d.path().join("junk.placekit");
    std::fs::write(&junk, b"not a model at all").unwrap();
    let out = placekit(&["describe-model", junk.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("junk.placekit") && err.contains("not a placekit model"),
        "{err}"
    );
}

#[test]
fn demo_files_train_classify_describe_and_evaluate() {
    let d = tempfile::tempdir().unwrap();
    let model = demo_into(d.path());
    let dir = d.path().to_str().unwrap();

    // describe-model
    let out = placekit(&["describe-model", &model]);
    assert!(out.status.success());
    assert!(text(&out.stdout).contains("bedroom, corridor, kitchen, office"));

    // classify a folder as CSV: one header and one line per frame.
    let tour_dir = d.path().join("tour");
    let frames = std::fs::read_dir(&tour_dir).unwrap().count();
    let out = placekit(&["classify", "--model", &model, tour_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let lines: Vec<String> = text(&out.stdout).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), frames + 1);
    assert_eq!(
        lines[0],
        "frame,path,label,predicted,posterior,filtered,filtered_posterior,status"
    );
    let fields: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(fields.len(), 8);
    assert_eq!(fields[7], "ok");
    // A folder is not a sequence: without --integrate, each frame is classified alone.
    assert!(lines[1..].iter().all(|l| {
        let f: Vec<&str> = l.split(',').collect();
        f[3] == f[5]
    }));
    assert!(text(&out.stderr).contains("classified one by one"));
    let p: f64 = fields[4].parse().unwrap();
    assert!((0.0..=1.0).contains(&p));

    // A pose map of images is refused before any work, not silently skipped.
    let map = d.path().join("m.png");
    let tour_csv = format!("{dir}/tour.csv");
    for args in [
        vec!["classify", "--model", &model, "--sequence", &tour_csv],
        vec!["eval", "--model", &model, "--sequence", &tour_csv],
    ] {
        let out = placekit(&[args, vec!["--map", map.to_str().unwrap()]].concat());
        run::assert_fails(&out, 2, "--map draws");
        assert!(!map.exists());
    }

    // classify the labelled tour as JSON lines, with a plot; posteriors sum to one.
    let plot = d.path().join("t.svg");
    let out = placekit(&[
        "classify",
        "--model",
        &model,
        "--sequence",
        &format!("{dir}/tour.csv"),
        "--format",
        "jsonl",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let first: serde_json::Value =
        serde_json::from_str(text(&out.stdout).lines().next().unwrap()).unwrap();
    let s: f64 = first["filtered_posteriors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .sum();
    assert!((s - 1.0).abs() < 1e-9);
    assert!(first["label"].is_string());
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));

    // classify from stdin, frame by frame.
    let mut child = Command::new(env!("CARGO_BIN_EXE_placekit"))
        .args(["classify", "--model", &model, "--list", "-", "--no-filter"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        writeln!(stdin, "{dir}/tour/00000.pgm\n{dir}/tour/00001.pgm").unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let lines: Vec<String> = text(&out.stdout).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 3);
    // Without the filter, the filtered column equals the predicted one.
    let f: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(f[3], f[5]);

    // eval the tour with JSON: the documented keys, fractions in 0..1.
    let json = d.path().join("r.json");
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        &format!("{dir}/tour.csv"),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "overall_accuracy",
        "mean_class_accuracy",
        "per_class",
        "confusion",
        "unfiltered",
    ] {
        assert!(!r[key].is_null(), "missing {key}");
    }
    let acc = r["mean_class_accuracy"].as_f64().unwrap();
    assert!(acc > r["unfiltered"]["mean_class_accuracy"].as_f64().unwrap());
    assert!((0.0..=1.0).contains(&acc));
    assert_eq!(r["confusion"].as_array().unwrap().len(), 4);
    assert!(
        r["smoothed"].is_null(),
        "smoothing is asked for, not done by default"
    );

    // --smooth: the same evidence decided offline, forward-backward and Viterbi, on the same
    // scored frames; knowing the frames after each one, they beat the frame-by-frame answer.
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--sequence",
        &format!("{dir}/tour.csv"),
        "--smooth",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let printed = text(&out.stdout);
    assert!(
        printed.contains("smoothed offline (forward-backward, p_stay 0.99):"),
        "{printed}"
    );
    assert!(
        printed.contains("Viterbi path (offline, p_stay 0.99):"),
        "{printed}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        s["mean_class_accuracy"], r["mean_class_accuracy"],
        "filtering unchanged"
    );
    for key in ["smoothed", "viterbi"] {
        assert_eq!(s[key]["frames"], s["frames"], "{key}");
        let a = s[key]["mean_class_accuracy"].as_f64().unwrap();
        assert!(
            a > s["unfiltered"]["mean_class_accuracy"].as_f64().unwrap(),
            "{key}: {a}"
        );
    }

    // `train --data DEMO/train --out OUT ARGS...`, which must succeed; its stdout.
    let train_demo = |out: &Path, args: &[&str]| -> String {
        let train = format!("{dir}/train");
        let run = placekit(
            &[
                &["train", "--data", &train, "--out", out.to_str().unwrap()][..],
                args,
            ]
            .concat(),
        );
        assert!(run.status.success(), "{}", text(&run.stderr));
        text(&run.stdout)
    };

    // retrain on the demo's folder and evaluate on held-out images.
    let again = d.path().join("again.placekit");
    let printed = train_demo(&again, &["--k", "16", "--holdout", "0.25"]);
    assert!(printed.contains("held-out images"));

    // --calibrate: a temperature fitted on the training folds, shown and recorded, so that
    // the recorded configuration trains the same model again.
    let calibrated = d.path().join("cal.placekit");
    train_demo(&calibrated, &["--k", "16", "--calibrate", "--folds", "3"]);
    let cal = calibrated.to_str().unwrap();
    let summary = text(&placekit(&["describe-model", cal]).stdout);
    assert!(
        summary.contains("divided by the temperature T = "),
        "{summary}"
    );
    let config = text(&placekit(&["describe-model", cal, "--config"]).stdout);
    assert!(config.contains("calibrate = true"), "{config}");
    let toml = d.path().join("cal.toml");
    std::fs::write(&toml, &config).unwrap();
    let again = d.path().join("cal-again.placekit");
    train_demo(&again, &["--config", toml.to_str().unwrap()]);
    assert_eq!(
        std::fs::read(&again).unwrap(),
        std::fs::read(&calibrated).unwrap()
    );

    // describe: 16 x 256 values and 16 codewords with --model.
    let out = placekit(&[
        "describe",
        "--model",
        &model,
        &format!("{dir}/tour/00003.pgm"),
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_str(text(&out.stdout).trim()).unwrap();
    assert_eq!(v["values"].as_array().unwrap().len(), 16 * 256);
    assert_eq!(v["codewords"].as_array().unwrap().len(), 16);
}

#[test]
fn corrupt_image_and_empty_class_are_clear_errors() {
    let d = tempfile::tempdir().unwrap();
    let model = demo_into(d.path());
    let bad = d.path().join("broken.jpg");
    std::fs::write(&bad, [0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3, 4]).unwrap();
    let out = placekit(&[
        "classify",
        "--model",
        &model,
        bad.to_str().unwrap(),
        "--strict",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("broken.jpg"),
        "{}",
        text(&out.stderr)
    );

    let data = d.path().join("data");
    std::fs::create_dir_all(data.join("empty_class")).unwrap();
    std::fs::create_dir_all(data.join("full")).unwrap();
    std::fs::copy(d.path().join("tour/00000.pgm"), data.join("full/a.pgm")).unwrap();
    let out = placekit(&[
        "train",
        "--data",
        data.to_str().unwrap(),
        "--out",
        d.path().join("m").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("empty_class") && err.contains("no images"),
        "{err}"
    );
    // Nothing was written under the model's name.
    assert!(!d.path().join("m").exists());
}

#[test]
fn leave_one_group_out_protocol_on_synthetic_homes() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    // Three "homes": the demo's training images dealt round-robin.
    let homes = d.path().join("homes");
    run::deal_round_robin(&d.path().join("train"), &homes, 3);
    let json = d.path().join("logo.json");
    let out = placekit(&[
        "eval",
        "--protocol",
        "leave-one-group-out",
        "--data",
        homes.to_str().unwrap(),
        "--k",
        "8",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("home3"));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = r["groups"].as_object().unwrap();
    assert_eq!(groups.len(), 3);
    // The protocol's figure is the mean of the homes' mean class accuracies.
    let mean: f64 = groups
        .values()
        .map(|g| g["mean_class_accuracy"].as_f64().unwrap())
        .sum::<f64>()
        / 3.0;
    assert!((mean - r["mean_class_accuracy"].as_f64().unwrap()).abs() < 1e-12);
    // Four synthetic rooms, chance 25 %: the held-out homes are recognised far above it.
    assert!(mean > 0.5, "leave-one-home-out mean class accuracy {mean}");
}

/// Of `classify`'s CSV rows, how many have the label equal to column `column` (3: the frame's
/// decision, 5: the filtered one), and how many rows there are.
fn agreeing_frames(out: &Output, column: usize) -> (usize, usize) {
    let stdout = text(&out.stdout);
    let rows: Vec<Vec<&str>> = stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let right = rows.iter().filter(|f| f[2] == f[column]).count();
    (right, rows.len())
}

#[test]
fn svm_models_train_classify_and_run_the_random_split_protocol() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    let train = d.path().join("train");
    let model = d.path().join("svm.placekit");
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:rbf",
        "--C",
        "10",
        "--block-pca",
        "8",
        "--folds",
        "3",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("one-vs-one SVM"),
        "{}",
        text(&out.stdout)
    );
    let out = placekit(&["describe-model", model.to_str().unwrap()]);
    assert!(out.status.success());
    let s = text(&out.stdout);
    // Scaling to [-1, 1] is the default for pyramid-centrist with an RBF kernel.
    assert!(
        s.contains("spatial-pyramid CENTRIST")
            && s.contains("cross-validated")
            && s.contains("scaled to [-1, 1]"),
        "{s}"
    );
    let unscaled = d.path().join("unscaled.placekit");
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        unscaled.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:rbf",
        "--gamma",
        "1",
        "--block-pca",
        "8",
        "--scale",
        "false",
        "--power",
        "0.5",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = placekit(&["describe-model", unscaled.to_str().unwrap()]);
    let s = text(&out.stdout);
    assert!(
        s.contains("PCA to 8")
            && !s.contains("scaled to [-1, 1]")
            && s.contains("values to the power 0.5"),
        "{s}"
    );
    // One power per part is for combinations only.
    let bad = placekit(&[
        "train",
        "--data",
        train.to_str().unwrap(),
        "--out",
        unscaled.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:rbf",
        "--power",
        "0.5,1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        text(&bad.stderr).contains("`power`"),
        "{}",
        text(&bad.stderr)
    );
    // Feature-vector flags without an SVM would be silently unused: a usage error instead.
    let bad = placekit(&[
        "train",
        "--data",
        train.to_str().unwrap(),
        "--out",
        unscaled.to_str().unwrap(),
        "--power",
        "0.5",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        text(&bad.stderr).contains("--classifier svm"),
        "{}",
        text(&bad.stderr)
    );
    // A histogram kernel on pyramid-centrist reads the raw histograms by default (no block
    // PCA, standardisation or scaling, which would make values negative).
    let histograms = d.path().join("hik.placekit");
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        histograms.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:intersection",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = placekit(&["describe-model", histograms.to_str().unwrap()]);
    let s = text(&out.stdout);
    assert!(
        !s.contains("PCA to") && !s.contains("standardised") && !s.contains("scaled to"),
        "{s}"
    );
    // The χ² kernel map + linear machine (the cd solver by default): raw histograms too,
    // described with its map, and it classifies the tour better than chance.
    let mapped = d.path().join("map.placekit");
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        mapped.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:chi2-map",
        "--map-order",
        "2",
        "--C",
        "10",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = placekit(&["describe-model", mapped.to_str().unwrap()]);
    let s = text(&out.stdout);
    assert!(s.contains("Map") && !s.contains("PCA to"), "{s}");
    let out = placekit(&[
        "classify",
        "--model",
        mapped.to_str().unwrap(),
        "--sequence",
        d.path().join("tour.csv").to_str().unwrap(),
        "--no-filter",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (right, frames) = agreeing_frames(&out, 3);
    assert!(right * 3 > frames, "{right} of {frames}");
    let bad = placekit(&[
        "train",
        "--data",
        train.to_str().unwrap(),
        "--out",
        mapped.to_str().unwrap(),
        "--descriptor",
        "pyramid-centrist",
        "--classifier",
        "svm:chi2-map",
        "--map-order",
        "11",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
    assert!(
        text(&bad.stderr).contains("`map-order`"),
        "{}",
        text(&bad.stderr)
    );
    // The SVM's probabilities feed the Bayesian filter.
    let out = placekit(&[
        "classify",
        "--model",
        model.to_str().unwrap(),
        "--sequence",
        d.path().join("tour.csv").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (right, frames) = agreeing_frames(&out, 5);
    assert!(right * 2 > frames, "{right} of {frames}");
    // A CRFH with the χ² kernel, and the random-split protocol with its mean ± sd line.
    let json = d.path().join("splits.json");
    let out = placekit(&[
        "eval",
        "--quiet",
        "--protocol",
        "random-splits",
        "--data",
        train.to_str().unwrap(),
        "--splits",
        "2",
        "--train-per-class",
        "10",
        "--descriptor",
        "crfh",
        "--crfh",
        "Lxx(2,12)+Lyy(2,12)",
        "--crfh-border",
        "4",
        "--classifier",
        "svm:chi2",
        "--gamma",
        "1",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("mean ± sd"),
        "{}",
        text(&out.stdout)
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["splits"].as_array().unwrap().len(), 2);
    assert!(r["mean_class_accuracy"]["mean"].as_f64().unwrap() > 40.0);
    // A sum of kernels over two descriptors: RBF on the pyramid, χ² on a CRFH.
    let combo = d.path().join("combo.placekit");
    let out = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        combo.to_str().unwrap(),
        "--descriptor",
        "combination",
        "--combine",
        "pyramid-centrist,crfh",
        "--crfh",
        "Lxx(2,12)+Lyy(2,12)",
        "--crfh-border",
        "4",
        "--classifier",
        "svm:rbf",
        "--combine-kernels",
        "rbf,chi2",
        "--combine-weights",
        "1,0.5",
        "--folds",
        "3",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&placekit(&["describe-model", combo.to_str().unwrap()]).stdout);
    assert!(s.contains("combination of") && s.contains("Sum"), "{s}");
    let out = placekit(&[
        "classify",
        "--model",
        combo.to_str().unwrap(),
        "--no-filter",
        "--sequence",
        d.path().join("tour.csv").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (right, frames) = agreeing_frames(&out, 3);
    assert!(right * 2 > frames, "combination: {right} of {frames}");
    // A budget too small for the kernel matrices is said, and training still works.
    let small = placekit(&[
        "train",
        "--quiet",
        "--data",
        train.to_str().unwrap(),
        "--out",
        d.path().join("small.placekit").to_str().unwrap(),
        "--descriptor",
        "global-centrist",
        "--classifier",
        "svm:chi2",
        "--gamma",
        "1",
        "--svm-cache-mb",
        "0.001",
    ]);
    assert!(small.status.success(), "{}", text(&small.stderr));
    assert!(text(&small.stderr).contains("will be evaluated on the fly"));
    // Nonsense classifier names and a PCA on a sparse histogram are usage errors.
    let bad = placekit(&[
        "train",
        "--data",
        train.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
        "--classifier",
        "svm:poly",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad.stderr).contains("svm:chi2"));
}

#[test]
fn sequence_pair_protocol_trains_on_each_and_tests_on_the_others() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    // Two "recordings": the demo's training images dealt alternately, as path,label CSVs.
    let train = d.path().join("train");
    let (a, b) = (d.path().join("a.csv"), d.path().join("b.csv"));
    std::fs::write(&a, run::sequence_csv(&train, 2, 0)).unwrap();
    std::fs::write(&b, run::sequence_csv(&train, 2, 1)).unwrap();
    let json = d.path().join("pairs.json");
    let out = placekit(&[
        "eval",
        "--quiet",
        "--protocol",
        "sequence-pairs",
        "--sequence",
        a.to_str().unwrap(),
        "--sequence",
        b.to_str().unwrap(),
        "--k",
        "8",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("mean over 2 ordered pairs"));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let pairs = r["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 2);
    assert_ne!(pairs[0]["train"], pairs[0]["test"]);
    // Four synthetic rooms (chance 25 %): each half recognises the other's images.
    for p in pairs {
        assert!(
            p["unfiltered"]["mean_class_accuracy"].as_f64().unwrap() > 0.5,
            "{p}"
        );
    }
    // One sequence is a usage error.
    let one = placekit(&[
        "eval",
        "--protocol",
        "sequence-pairs",
        "--sequence",
        a.to_str().unwrap(),
    ]);
    assert_eq!(one.status.code(), Some(2));
}

#[test]
fn laser_simulate_train_classify_eval_exploratory_and_compare() {
    let d = tempfile::tempdir().unwrap();
    let at = |p: &str| d.path().join(p).to_string_lossy().into_owned();
    // Twelve generated apartments toured room by room, four others for testing.
    let out = placekit(&[
        "simulate",
        "--generated",
        "12",
        "--out",
        &at("train"),
        "--scans",
        "120",
        "-q",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("60 file(s)"),
        "{}",
        text(&out.stdout)
    );
    let out = placekit(&[
        "simulate",
        "--generated",
        "2",
        "--skip",
        "50",
        "--tour",
        "cross-room",
        "--visits",
        "6",
        "--out",
        &at("tour"),
        "-q",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Training defaults to the Mozos features and boosting for scans.
    let model = at("laser.placekit");
    let out = placekit(&["train", "--laser-log", &at("train"), "--out", &model, "-q"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let said = text(&out.stdout);
    assert!(
        said.contains("Mozos") && said.contains("decision list"),
        "{said}"
    );
    let out = placekit(&["describe-model", &model]);
    assert!(
        text(&out.stdout).contains("683 beams"),
        "{}",
        text(&out.stdout)
    );
    // Classify a tour scan by scan: one CSV line per scan.
    let tour = at("tour/apartment-50.txt");
    let out = placekit(&[
        "classify",
        "--model",
        &model,
        "--laser-log",
        &tour,
        "--map",
        &at("m.png"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let lines = text(&out.stdout).lines().count();
    let scans = std::fs::read_to_string(&tour).unwrap().lines().count(); // header + rows
    assert_eq!(lines, scans);
    assert!(d.path().join("m.png").is_file());
    // Evaluate along the tour, with a window sweep.
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--laser-log",
        &tour,
        "--json",
        &at("e.json"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("with temporal integration"));
    let out = placekit(&[
        "eval",
        "--model",
        &model,
        "--laser-log",
        &tour,
        "--sweep-window",
        "1,10,inf",
        "--sweep-reset",
        "none,door",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Resets where the scans show a doorway passed: the window restarts there, and so does
    // the Bayes filter's row of its own.
    let said = text(&out.stdout);
    assert!(
        said.contains("window, reset door") && said.contains("Bayes filter at doors"),
        "{said}"
    );
    let rows: Vec<Vec<f64>> = said
        .lines()
        .filter(|l| l.starts_with("window, reset"))
        .map(|l| {
            l.split_whitespace()
                .skip(3)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    // L = 1 has nothing to reset; with L = inf the door-cut window is no longer one sum.
    assert_eq!(rows[0][0], rows[1][0], "{said}");
    assert_ne!(rows[0][2], rows[1][2], "{said}");
    // A model's own window cannot reset at doors (the stream has no scans' geometry).
    let out = placekit(&[
        "classify",
        "--model",
        &model,
        "--laser-log",
        &tour,
        "--integrate",
        "window:10",
        "--reset",
        "door",
    ]);
    run::assert_fails(&out, 2, "door resets are found in a run's laser scans");
    // The exploratory protocol, both ways of deciding a room, then their t-test.
    let train = at("train");
    for (decision, json) in [("summary", "s.json"), ("vote", "v.json")] {
        let json = at(json);
        let mut args = vec![
            "eval",
            "--protocol",
            "exploratory",
            "--laser-log",
            &train,
            "--trials",
            "6",
            "--room-decision",
            decision,
            "--json",
            &json,
            "-q",
        ];
        if decision == "summary" {
            args.extend(["--classifier", "svm:linear", "--c-grid", "0.1,10"]);
        } else {
            args.extend(["--scan-stride", "4", "--rounds", "20"]);
        }
        let out = placekit(&args);
        assert!(out.status.success(), "{decision}: {}", text(&out.stderr));
        assert!(
            text(&out.stdout).contains("6 trials; accuracy"),
            "{}",
            text(&out.stdout)
        );
    }
    let out = placekit(&["compare", &at("s.json"), &at("v.json")]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("paired t-tests"));
    // A model for scans refuses images, and scans of another sensor.
    let out = placekit(&[
        "simulate",
        "--generated",
        "1",
        "--sensor",
        "360",
        "--out",
        &at("other"),
        "-q",
    ]);
    assert!(out.status.success());
    let other = at("other");
    let out = placekit(&["eval", "--model", &model, "--laser-log", &other]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("the model was trained on 683 beams"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn bad_laser_logs_name_the_line_or_are_skipped_with_lenient() {
    let d = tempfile::tempdir().unwrap();
    let log = d.path().join("bad.log");
    std::fs::write(
        &log,
        "FLASER 3 1 2 3 0 0 0 0 0 0 1 h 1.0\nFLASER 3 1 nan 3 0 0 0 0 0 0 1 h 1.1\nFLASER 3 1 2 3 0 0 0 0 0 0 1 h 1.2\n",
    )
    .unwrap();
    let labels = d.path().join("l.csv");
    std::fs::write(
        &labels,
        "logger_timestamp,label\n1.0,room\n1.1,room\n1.2,corridor\n",
    )
    .unwrap();
    let (l, b) = (log.to_str().unwrap(), labels.to_str().unwrap());
    let out = placekit(&["describe", "--laser-log", l]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("bad.log:2") && err.contains("NaN"), "{err}");
    let out = placekit(&["describe", "--laser-log", l, "--labels", b, "--lenient"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("skipped 1 bad line"));
    assert_eq!(text(&out.stdout).lines().count(), 3);
    // HoC rows have the same header and label columns as Mozos rows.
    let out = placekit(&[
        "describe",
        "--laser-log",
        l,
        "--labels",
        b,
        "--lenient",
        "--descriptor",
        "hoc",
        "--hoc-layer",
        "0",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = text(&out.stdout);
    let rows: Vec<&str> = csv.lines().collect();
    assert!(
        rows[0].starts_with("scan,time,label,hoc0,hoc1,"),
        "{}",
        rows[0]
    );
    assert_eq!(rows[0].split(',').count(), 3 + 24);
    assert!(rows[2].starts_with("1,1.2,corridor,"), "{}", rows[2]);
    // Two label files for one log is a usage error.
    let out = placekit(&["describe", "--laser-log", l, "--labels", b, "--labels", b]);
    assert_eq!(out.status.code(), Some(2));
    // A floor plan without doors cannot be scaled.
    let plan = d.path().join("plan.txt");
    std::fs::write(&plan, "0 0 100 0 wall 1 1\n0 0 0 100 wall 1 1\n").unwrap();
    let out = placekit(&[
        "simulate",
        "--plans",
        plan.to_str().unwrap(),
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(
        text(&out.stderr).contains("no doors"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn part_libraries_are_learned_drawn_and_used_by_hoc_models() {
    let d = tempfile::tempdir().unwrap();
    let at = |p: &str| d.path().join(p).to_string_lossy().into_owned();
    let out = placekit(&[
        "simulate",
        "--generated",
        "6",
        "--out",
        &at("rooms"),
        "--scans",
        "100",
        "-q",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let lib = at("lib.json");
    let out = placekit(&[
        "learn-parts",
        "--laser-log",
        &at("rooms"),
        "--layer3-parts",
        "40",
        "--out",
        &lib,
        "--picture",
        &at("lib.png"),
        "-q",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("parts per layer [18, 12, 40]"),
        "{}",
        text(&out.stdout)
    );
    assert!(d.path().join("lib.png").is_file());
    // A HoC model on layer 3: the library travels inside the model file.
    let model = at("hoc.placekit");
    let out = placekit(&[
        "train",
        "--laser-log",
        &at("rooms"),
        "--descriptor",
        "hoc",
        "--parts",
        &lib,
        "--out",
        &model,
        "--scan-stride",
        "4",
        "-q",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::remove_file(&lib).unwrap();
    let out = placekit(&["describe-model", &model]);
    let said = text(&out.stdout);
    assert!(
        said.contains("Histogram of Compositions, layer 3") && said.contains("[18, 12, 40]"),
        "{said}"
    );
    let out = placekit(&["eval", "--model", &model, "--laser-log", &at("rooms")]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // The parts found in one scan, drawn.
    let out = placekit(&[
        "describe",
        "--laser-log",
        &at("rooms"),
        "--model",
        &model,
        "--picture",
        &at("p.png"),
        "--scan",
        "3",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(d.path().join("p.png").is_file());
    // Layer 3 without a library is a usage error; a corrupt library a named failure.
    let out = placekit(&[
        "train",
        "--laser-log",
        &at("rooms"),
        "--descriptor",
        "hoc",
        "--out",
        &at("x"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::write(
        &lib,
        "{\"format\": \"placekit-part-library\", \"version\": 9}",
    )
    .unwrap();
    let out = placekit(&[
        "train",
        "--laser-log",
        &at("rooms"),
        "--descriptor",
        "hoc",
        "--parts",
        &lib,
        "--out",
        &at("x"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("version 9"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_config_file_trains_what_its_flags_train_and_typed_flags_override_it() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    let data = d.path().join("train");
    let data = data.to_str().unwrap();
    let at = |name: &str| d.path().join(name).to_str().unwrap().to_string();
    let train = |extra: &[&str], out: &str| {
        let mut args = vec!["train", "--quiet", "--data", data, "--out", out];
        args.extend_from_slice(extra);
        let o = placekit(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let flags = [
        "--descriptor",
        "global-centrist",
        "--codebook",
        "som:4x4",
        "--som-epochs",
        "3",
        "--integrate",
        "window:5",
        "--seed",
        "3",
    ];
    let config = at("run.toml");
    std::fs::write(
        &config,
        "# the same run as the flags\ndescriptor = \"global-centrist\"\ncodebook = \"som:4\"\nsom-epochs = 3\nintegrate = \"window:5\"\nseed = 3\n",
    )
    .unwrap();
    let by_flags = train(&flags, &at("flags.placekit"));
    let by_file = train(&["--config", &config], &at("file.placekit"));
    assert_eq!(
        by_flags, by_file,
        "the same settings give the same model bytes"
    );
    // A flag typed on the command line overrides the file's value, and only that one.
    let seed4 = train(&["--config", &config, "--seed", "4"], &at("seed4.placekit"));
    assert_ne!(seed4, by_file);
    let mut flags4 = flags.to_vec();
    flags4[9] = "4";
    assert_eq!(seed4, train(&flags4, &at("flags4.placekit")));
    // The file's seed also draws the held-out split (it once came from the flags alone).
    let mut held = flags.to_vec();
    held.extend(["--holdout", "0.3"]);
    assert_eq!(
        train(&held, &at("held-flags.placekit")),
        train(
            &["--config", &config, "--holdout", "0.3"],
            &at("held-file.placekit")
        ),
        "the held-out split follows the file's seed"
    );
    // An unknown key or a bad value: exit 2, naming the file and the key, before any work.
    for (content, says) in [
        ("codebok = \"kmeans\"\n", "codebok"),
        ("codebook = \"som:3x4\"\n", "a square map"),
        ("k = \"fifty\"\n", "k"),
    ] {
        std::fs::write(&config, content).unwrap();
        let o = placekit(&[
            "train",
            "--data",
            "/nonexistent",
            "--config",
            &config,
            "--out",
            &at("never.placekit"),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(err.contains("run.toml") && err.contains(says), "{err}");
    }
}

#[test]
fn describe_model_config_repeats_the_run() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    let data = d.path().join("train");
    let at = |name: &str| d.path().join(name).to_str().unwrap().to_string();
    let first = at("first.placekit");
    let o = placekit(&[
        "train",
        "--quiet",
        "--data",
        data.to_str().unwrap(),
        "--k",
        "3",
        "--grid",
        "2",
        "--integrate",
        "window:inf",
        "--reset",
        "auto",
        "--out",
        &first,
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = placekit(&["describe-model", &first, "--config"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let config = text(&o.stdout);
    assert!(
        config.contains("k = 3") && config.contains("integrate = \"window:inf\""),
        "{config}"
    );
    std::fs::write(at("printed.toml"), &config).unwrap();
    let again = at("again.placekit");
    let o = placekit(&[
        "train",
        "--quiet",
        "--data",
        data.to_str().unwrap(),
        "--config",
        &at("printed.toml"),
        "--out",
        &again,
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read(&first).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // The demo's own model was trained through the library, without a configuration.
    let o = placekit(&["describe-model", &at("model.placekit"), "--config"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("no training configuration recorded"));
}

#[test]
fn describe_model_upgrades_an_old_file_to_one_that_classifies_the_same() {
    let d = tempfile::tempdir().unwrap();
    demo_into(d.path());
    let old = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../placekit/tests/fixtures/format5-svm-chi2.placekit");
    let old = old.to_str().unwrap();
    let new = d.path().join("upgraded.placekit");
    let new = new.to_str().unwrap();
    let out = placekit(&["describe-model", old, "--upgrade", new]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let format = format!("(format version {})", placekit::model_file::FORMAT_VERSION);
    assert!(text(&out.stdout).contains(&format), "{}", text(&out.stdout));
    let summary = |m: &str| {
        let out = placekit(&["describe-model", m]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let t = text(&out.stdout);
        let (first, rest) = t.split_once('\n').unwrap();
        (first.to_string(), rest.to_string())
    };
    let (old_first, old_rest) = summary(old);
    let (new_first, new_rest) = summary(new);
    assert!(
        old_first.contains(&format!(
            "format version 5, read as {}",
            placekit::model_file::FORMAT_VERSION
        )),
        "{old_first}"
    );
    assert!(new_first.contains(&format[1..]), "{new_first}");
    assert_eq!(old_rest, new_rest);
    let train = d.path().join("train").join("office");
    let classify = |m: &str| {
        let out = placekit(&[
            "classify",
            "--model",
            m,
            train.to_str().unwrap(),
            "--no-filter",
            "--format",
            "jsonl",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let answers = classify(new);
    assert_eq!(answers.lines().count(), 60);
    assert_eq!(classify(old), answers);
    // The upgraded file is upgraded again to the same bytes.
    let again = d.path().join("again.placekit");
    let out = placekit(&["describe-model", new, "--upgrade", again.to_str().unwrap()]);
    assert!(out.status.success());
    assert_eq!(std::fs::read(&again).unwrap(), std::fs::read(new).unwrap());
}
