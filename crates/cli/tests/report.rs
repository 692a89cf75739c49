//! `placekit report` on real data (`../shared/data`): the page says what `eval` printed, with
//! its figures, model and command, and renders in a real browser (Debian's headless Chromium
//! through playwright-core, set up by `crates/cli/tests/browser/setup.sh`, which `.ci/run`
//! calls) without console errors, outside requests or empty figures.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod run;

#[path = "../../placekit/tests/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use run::{placekit, text};

const CLASSES: &str = "bedroom,bathroom,kitchen,living_room,dining_room";

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The browser check's folder, or `None` after saying why it cannot run (a failure in CI).
fn browser_check() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/browser");
    let chromium = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    let node = Command::new("node").arg("--version").output().is_ok();
    let missing = if !chromium.is_file() {
        format!("{} not found", chromium.display())
    } else if !node {
        "node not found".to_string()
    } else if !dir.join("node_modules/playwright-core").is_dir() {
        "playwright-core not installed".to_string()
    } else {
        return Some(dir);
    };
    let msg = format!(
        "{missing}: run {} (.ci/run does) to check the report in a browser",
        dir.join("setup.sh").display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this test cannot be skipped");
    }
    eprintln!("SKIPPED: {msg}");
    None
}

/// Renders `page` in headless Chromium; panics with the checker's reasons when it fails.
/// Returns the checker's summary (JSON) of the page.
fn render_in_browser(dir: &Path, page: &Path, screenshot: &Path) -> serde_json::Value {
    let out = Command::new("node")
        .arg(dir.join("check_report.mjs"))
        .args([page, screenshot])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the browser found problems in {}:\n{}{}",
        page.display(),
        text(&out.stderr),
        text(&out.stdout)
    );
    let png = std::fs::read(screenshot).unwrap();
    assert!(
        png.starts_with(b"\x89PNG") && png.len() > 20_000,
        "a screenshot of the page ({} bytes)",
        png.len()
    );
    serde_json::from_str(text(&out.stdout).trim()).unwrap()
}

/// The lines `report` printed are `eval`'s, then "wrote PAGE".
fn same_output_as_eval(report_args: &[&str], page: &Path) -> String {
    let r = placekit(&[&["-q", "report", "--out", s(page)], report_args].concat());
    assert!(r.status.success(), "{}", text(&r.stderr));
    let e = placekit(&[&["-q", "eval"], report_args].concat());
    assert!(e.status.success(), "{}", text(&e.stderr));
    let printed = text(&r.stdout);
    assert_eq!(
        printed,
        format!("{}wrote {}\n", text(&e.stdout), page.display()),
        "report prints what eval prints"
    );
    std::fs::read_to_string(page).unwrap()
}

#[test]
fn reports_of_a_sequence_a_sweep_and_a_test_folder_render_in_a_browser() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let browser = browser_check();
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n);
    let out = placekit(&[
        "-q",
        "train",
        "--data",
        s(&data.join("rooms6")),
        "--classes",
        CLASSES,
        "--out",
        s(&p("rooms.placekit")),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = placekit(&[
        "make-tour",
        "--labels",
        s(&data.join("sequences/vpc-labels/Home1/label.txt")),
        "--images",
        s(&data.join("rooms6/test")),
        "--out",
        s(&p("home1.csv")),
        "--seed",
        "1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));

    // A sequence: the timeline, both runs' tables and heatmaps, the model.
    let seq = same_output_as_eval(
        &[
            "--model",
            s(&p("rooms.placekit")),
            "--sequence",
            s(&p("home1.csv")),
            "--json",
            s(&p("seq.json")),
        ],
        &p("seq.html"),
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("seq.json")).unwrap()).unwrap();
    for (report, heading) in [
        (&json, "<h2>with the filter</h2>"),
        (&json["unfiltered"], "<h2>without the filter</h2>"),
    ] {
        let mean = report["mean_class_accuracy"].as_f64().unwrap();
        let at = seq.find(heading).expect(heading);
        assert!(
            seq[at..].contains(&format!("mean class accuracy <b>{:.2}%</b>", 100.0 * mean)),
            "{heading} gives the accuracy of --json"
        );
    }
    // The filter helps on this tour (a broken integrator would not).
    assert!(
        json["mean_class_accuracy"].as_f64().unwrap()
            > json["unfiltered"]["mean_class_accuracy"].as_f64().unwrap() + 0.1
    );
    assert!(seq.contains("home1.csv: ground truth and predictions"));
    assert_eq!(
        seq.matches("<svg").count(),
        3,
        "a timeline and two heatmaps"
    );
    assert!(seq.contains("<h2>Model</h2>") && seq.contains("classes         bedroom, bathroom"));
    assert!(seq.contains(&format!("placekit {}", env!("CARGO_PKG_VERSION"))));
    assert!(
        seq.contains("report --out"),
        "the command line is on the page"
    );

    // The sweep over L: the chart and its numbers.
    let sweep = same_output_as_eval(
        &[
            "--model",
            s(&p("rooms.placekit")),
            "--sequence",
            s(&p("home1.csv")),
            "--sweep-window",
            "1,10,50,inf",
            "--sweep-reset",
            "none,oracle",
        ],
        &p("sweep.html"),
    );
    assert!(sweep.contains("<h2>accuracy against the integration window L</h2>"));
    for series in [
        "window, reset none",
        "window, reset oracle",
        "Bayes filter (p_stay 0.99)",
        "single frames",
    ] {
        assert!(sweep.contains(&format!("<td>{series}</td>")), "{series}");
    }

    // A test folder: the class table and its heatmap.
    let folder = same_output_as_eval(
        &[
            "--model",
            s(&p("rooms.placekit")),
            "--data",
            s(&data.join("rooms6")),
            "--classes",
            CLASSES,
        ],
        &p("folder.html"),
    );
    assert!(folder.contains("<h2>test images</h2>"));
    assert_eq!(folder.matches("<svg").count(), 1);
    assert_eq!(
        folder.matches("<rect x=").count(),
        25,
        "5 x 5 confusion cells"
    );

    let Some(dir) = browser else {
        return;
    };
    for (page, sections, svgs) in [("seq", 4, 3), ("sweep", 2, 1), ("folder", 2, 1)] {
        let summary = render_in_browser(
            &dir,
            &p(&format!("{page}.html")),
            &p(&format!("{page}.png")),
        );
        assert_eq!(
            summary["sections"].as_array().unwrap().len(),
            sections,
            "{page}: {summary}"
        );
        assert_eq!(summary["svgs"], svgs, "{page}: {summary}");
    }
}

#[test]
fn the_browser_check_fails_a_page_that_fetches_or_errs() {
    let Some(dir) = browser_check() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let page = d.path().join("bad.html");
    std::fs::write(
        &page,
        r#"<!DOCTYPE html><html><head><title>bad</title></head><body><figure><svg width="200" height="200"></svg></figure><img src="missing.png" alt="gone"><script>console.error("boom")</script></body></html>"#,
    )
    .unwrap();
    let out = Command::new("node")
        .arg(dir.join("check_report.mjs"))
        .args([&page, &d.path().join("bad.png")])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = text(&out.stderr);
    for says in [
        "console error: boom",
        "missing.png",
        "figure 1",
        "image not loaded: gone",
    ] {
        assert!(err.contains(says), "{says}: {err}");
    }
}

#[test]
fn a_report_that_cannot_be_made_is_a_named_error_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let page = d.path().join("r.html");
    // A folder that does not exist: refused before any work (exit 2).
    let out = placekit(&[
        "report",
        "--out",
        "/nonexistent/dir/r.html",
        "--model",
        "m.placekit",
        "--data",
        "x",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("/nonexistent/dir/r.html"));
    // The report would overwrite its own model.
    let model = d.path().join("m.placekit");
    std::fs::write(&model, b"not a model").unwrap();
    let out = placekit(&[
        "report",
        "--out",
        s(&model),
        "--model",
        s(&model),
        "--data",
        "x",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert_eq!(std::fs::read(&model).unwrap(), b"not a model");
    // A damaged model: exit 1 naming it, no page.
    let report = |extra: &[&str]| {
        placekit(
            &[
                &[
                    "report",
                    "--out",
                    s(&page),
                    "--model",
                    s(&model),
                    "--data",
                    "x",
                ],
                extra,
            ]
            .concat(),
        )
    };
    let out = report(&[]);
    run::assert_fails(&out, 1, "m.placekit");
    assert!(!page.exists());
    // Training flags with --model would be ignored: refused as in eval.
    let out = report(&["--k", "10"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("--k"));
    assert!(!page.exists());
}
