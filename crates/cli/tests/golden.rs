//! Golden transcripts: a fixed set of `placekit` commands (every protocol, image and laser,
//! `--json`, `report`, `classify` lines, bags written and read back) whose outputs, and the
//! files they write, are compared byte for byte with `tests/golden/*.txt`.
//!
//! They pin behaviour across refactors (issue 26: one road for both senses): a change that
//! moves code must leave every transcript as it is. Commands run in a scratch directory with
//! relative paths; only what cannot repeat is masked: the scratch directory's absolute path
//! (written `$D`, should one be printed) and the HTML report's creation time. Model files are
//! compared by hash, so a model trained with the same flags must stay the same bytes.
//!
//! Everything runs on data the project draws itself (the demo's images, generated
//! apartments), never on `../shared/data`, so the transcripts may live in the repository.
//!
//! A change that is meant to change an output: run
//! `PLACEKIT_BLESS=1 cargo test --release -p placekit-cli --test golden`, then read the
//! transcripts' `git diff` before committing it.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod run;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use run::{deal_round_robin, placekit_in, text};

/// One command of a transcript, run in the scratch directory: its arguments (split at
/// spaces; paths relative, so that model files, which record them, repeat) and the files it
/// writes (a folder: every file in it, by hash).
struct Step {
    args: &'static str,
    files: &'static [&'static str],
}

const fn step(args: &'static str, files: &'static [&'static str]) -> Step {
    Step { args, files }
}

/// Outputs longer than this many lines are recorded by their first lines and a hash.
const INLINE_LINES: usize = 60;
/// The lines kept of a long output.
const HEAD_LINES: usize = 12;

/// FNV-1a, 64 bits: a change detector (not a cryptographic hash), so no dependency is needed.
fn fnv64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Masks what cannot repeat: the scratch directory and the report's creation time.
/// Fails on a text that names where the workspace was built: such an output cannot repeat on
/// another machine (a report page once recorded the binary's absolute path; CI's clone lives
/// elsewhere, so its hash differed there while it matched here).
fn normalise(s: &str, dir: &Path) -> String {
    let s = s.replace(dir.to_str().unwrap(), "$D");
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let workspace = workspace.canonicalize().unwrap();
    assert!(
        !s.contains(workspace.to_str().unwrap()),
        "an output names the workspace's path {}: it would differ on another machine",
        workspace.display()
    );
    // The HTML report's "created 2026-12-22 06:55 UTC".
    let mut out = String::with_capacity(s.len());
    let mut rest = s.as_str();
    while let Some(i) = rest.find(" UTC") {
        let (before, after) = rest.split_at(i);
        let stamp = before.len().saturating_sub(16);
        let looks_like_time = before.len() >= 16
            && before.is_char_boundary(stamp)
            && before[stamp..]
                .chars()
                .all(|c| c.is_ascii_digit() || "-: ".contains(c))
            && before[stamp..].matches(':').count() == 1;
        if looks_like_time {
            out.push_str(&before[..stamp]);
            out.push_str("YYYY-MM-DD hh:mm");
        } else {
            out.push_str(before);
        }
        out.push_str(" UTC");
        rest = &after[4..];
    }
    out.push_str(rest);
    out
}

/// A text as it goes into the transcript: whole, or its head and a hash when long.
fn record_text(t: &mut String, what: &str, body: &str) {
    let lines = body.lines().count();
    if lines <= INLINE_LINES {
        writeln!(t, "--- {what}").unwrap();
        t.push_str(body);
        if !body.is_empty() && !body.ends_with('\n') {
            t.push_str("\n[no newline at the end]\n");
        }
    } else {
        writeln!(
            t,
            "--- {what}: {lines} lines, fnv64 {:016x}, the first {HEAD_LINES}:",
            fnv64(body.as_bytes())
        )
        .unwrap();
        for l in body.lines().take(HEAD_LINES) {
            writeln!(t, "{l}").unwrap();
        }
    }
}

fn is_binary(p: &Path) -> bool {
    matches!(
        p.extension().and_then(|e| e.to_str()),
        Some("placekit" | "png" | "pgm" | "jpg" | "mcap" | "gz")
    )
}

fn files_under(p: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(p)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for e in entries {
        if e.is_dir() {
            out.extend(files_under(&e));
        } else {
            out.push(e);
        }
    }
    out
}

fn record_file(t: &mut String, dir: &Path, name: &str) {
    let path = dir.join(name);
    if path.is_dir() {
        let files = files_under(&path);
        let mut all = Vec::new();
        for f in &files {
            let rel = f.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            all.extend_from_slice(rel.as_bytes());
            let bytes = std::fs::read(f).unwrap();
            let bytes = if is_binary(f) {
                bytes
            } else {
                normalise(&String::from_utf8_lossy(&bytes), dir).into_bytes()
            };
            all.extend_from_slice(&fnv64(&bytes).to_le_bytes());
        }
        writeln!(
            t,
            "--- folder {name}: {} files, fnv64 {:016x}",
            files.len(),
            fnv64(&all)
        )
        .unwrap();
        return;
    }
    let Ok(bytes) = std::fs::read(&path) else {
        writeln!(t, "--- file {name}: missing").unwrap();
        return;
    };
    if is_binary(&path) {
        writeln!(
            t,
            "--- file {name}: {} bytes, fnv64 {:016x}",
            bytes.len(),
            fnv64(&bytes)
        )
        .unwrap();
    } else {
        let body = normalise(&String::from_utf8_lossy(&bytes), dir);
        record_text(t, &format!("file {name}"), &body);
    }
}

/// Runs `steps` in a fresh scratch directory (after `setup`, which may write files there)
/// and compares the transcript with `tests/golden/<name>.txt`, or writes it when
/// `PLACEKIT_BLESS` is set.
fn check(name: &str, setup: &[Step], prepare: impl Fn(&Path), steps: &[Step]) {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let mut t = String::new();
    for (i, s) in setup.iter().chain(steps).enumerate() {
        if i == setup.len() {
            prepare(dir);
        }
        let out = placekit_in(dir, s.args.split(' '));
        writeln!(t, "$ placekit {}", s.args).unwrap();
        writeln!(t, "exit {}", out.status.code().unwrap_or(-1)).unwrap();
        record_text(&mut t, "stdout", &normalise(&text(&out.stdout), dir));
        let stderr = normalise(&text(&out.stderr), dir);
        if !stderr.is_empty() {
            record_text(&mut t, "stderr", &stderr);
        }
        for f in s.files {
            record_file(&mut t, dir, f);
        }
        t.push('\n');
    }
    let golden = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.txt"));
    if std::env::var_os("PLACEKIT_BLESS").is_some() {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::write(&golden, &t).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&golden).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; write it with PLACEKIT_BLESS=1 cargo test --release -p placekit-cli \
             --test golden",
            golden.display()
        )
    });
    if want != t {
        let (w, g): (Vec<_>, Vec<_>) = (want.lines().collect(), t.lines().collect());
        let at = w.iter().zip(&g).take_while(|(a, b)| a == b).count();
        let command = g[..at.min(g.len())]
            .iter()
            .rev()
            .find(|l| l.starts_with("$ placekit"))
            .unwrap_or(&"(before the first command)");
        panic!(
            "{}: the transcript differs from line {} on, in\n{command}\nwant: {}\ngot:  {}\n\
             If the change is meant, rerun with PLACEKIT_BLESS=1 and read the git diff.",
            golden.display(),
            at + 1,
            w.get(at).unwrap_or(&"(end)"),
            g.get(at).unwrap_or(&"(end)"),
        );
    }
}

/// The demo's training images dealt into three homes and into two sequence files.
fn homes_and_sequences(dir: &Path) {
    let train = dir.join("demo/train");
    deal_round_robin(&train, &dir.join("homes"), 3);
    // Paths relative to the scratch directory, where the CSVs are.
    let prefix = format!("{}/", dir.display());
    for (name, which) in [("a.csv", 0), ("b.csv", 1)] {
        let csv = run::sequence_csv(&train, 2, which).replace(&prefix, "");
        std::fs::write(dir.join(name), csv).unwrap();
    }
}

#[test]
fn image_commands_repeat_their_transcript() {
    let setup = [step("demo -q --out demo", &["demo"])];
    let steps = [
        step(
            "train -q --data demo/train --out vpc.placekit --k 16",
            &["vpc.placekit"],
        ),
        step("describe-model vpc.placekit", &[]),
        step("describe-model vpc.placekit --config", &[]),
        step(
            "eval -q --model vpc.placekit --sequence demo/tour.csv --json seq.json \
             --sweep-window 1,10,inf --sweep-reset none,auto --confusion --plot seq.png",
            &["seq.json", "seq.png"],
        ),
        step(
            "classify -q --model vpc.placekit --sequence demo/tour.csv --format jsonl",
            &[],
        ),
        step("classify -q --model vpc.placekit demo/train/office", &[]),
        step(
            "eval -q --model vpc.placekit --data demo/train --json folder.json",
            &["folder.json"],
        ),
        step(
            "eval -q --protocol leave-one-group-out --data homes --k 8 --json logo.json",
            &["logo.json"],
        ),
        step(
            "eval -q --protocol sequence-pairs --sequence a.csv --sequence b.csv --k 8 \
             --json pairs.json",
            &["pairs.json"],
        ),
        step(
            "eval -q --protocol random-splits --data demo/train --splits 2 \
             --train-per-class 20 --descriptor pyramid-centrist --classifier svm:rbf --C 10 \
             --block-pca 8 --folds 3 --json splits.json",
            &["splits.json"],
        ),
        step(
            "train -q --data demo/train --out som.placekit --descriptor global-centrist \
             --codebook som:6x6 --som-epochs 5 --integrate window:10",
            &["som.placekit"],
        ),
        step(
            "eval -q --model som.placekit --sequence demo/tour.csv --integrate window:10 \
             --reset auto",
            &[],
        ),
        step(
            "report -q --model vpc.placekit --sequence demo/tour.csv --out seq.html",
            &["seq.html"],
        ),
        step("describe demo/train/office/0180.pgm", &[]),
        step(
            "make-bag -q --sequence demo/tour.csv --encoding rgb8 --out tour.mcap",
            &["tour.mcap"],
        ),
        step(
            "classify -q --model vpc.placekit --bag tour.mcap --topic /camera/image_raw \
             --out beliefs.mcap",
            &["beliefs.mcap"],
        ),
    ];
    check("image", &setup, homes_and_sequences, &steps);
}

#[test]
fn laser_commands_repeat_their_transcript() {
    let setup = [
        step(
            "simulate -q --generated 6 --scans 60 --out rooms",
            &["rooms"],
        ),
        step(
            "simulate -q --generated 1 --skip 50 --tour cross-room --visits 4 --out tour",
            &["tour"],
        ),
    ];
    let steps = [
        step(
            "train -q --laser-log rooms --out mozos.placekit --rounds 20",
            &["mozos.placekit"],
        ),
        step("describe-model mozos.placekit", &[]),
        step(
            "eval -q --model mozos.placekit --laser-log tour/apartment-50.txt --json \
             tour.json --sweep-window 1,10,inf --confusion",
            &["tour.json"],
        ),
        step(
            "classify -q --model mozos.placekit --laser-log tour/apartment-50.txt --map \
             tour.png",
            &["tour.png"],
        ),
        step(
            "eval -q --protocol exploratory --laser-log rooms --trials 4 --room-decision \
             summary --classifier svm:linear --c-grid 0.1,10 --json summary.json",
            &["summary.json"],
        ),
        step(
            "eval -q --protocol exploratory --laser-log rooms --trials 4 --room-decision vote \
             --scan-stride 4 --rounds 20 --json vote.json",
            &["vote.json"],
        ),
        step("compare summary.json vote.json", &[]),
        step(
            "eval -q --protocol single-shot --laser-log tour/apartment-50.txt --split x:median \
             --rounds 20 --json single.json",
            &["single.json"],
        ),
        step(
            "learn-parts -q --laser-log rooms --max-scans 200 --layer3-parts 30 --out \
             parts.json",
            &["parts.json"],
        ),
        step(
            "train -q --laser-log rooms --out hoc.placekit --descriptor hoc --parts \
             parts.json --scan-stride 3",
            &["hoc.placekit"],
        ),
        step(
            "eval -q --model hoc.placekit --laser-log tour/apartment-50.txt",
            &[],
        ),
        step(
            "train -q --laser-log rooms --out both.placekit --descriptor combination \
             --combine mozos,hoc --hoc-layer 1 --scan-stride 3",
            &["both.placekit"],
        ),
        step(
            "report -q --model mozos.placekit --laser-log tour/apartment-50.txt --out tour.html",
            &["tour.html"],
        ),
        step(
            "make-bag -q --laser-log tour/apartment-50.txt --out scans.mcap",
            &["scans.mcap"],
        ),
        step(
            "classify -q --model mozos.placekit --bag scans.mcap --topic /scan --format \
             jsonl",
            &[],
        ),
    ];
    check("laser", &setup, |_| {}, &steps);
}

#[test]
fn the_mask_hides_only_the_scratch_path_and_the_report_time() {
    let dir = Path::new("/tmp/scratch-1");
    let s = "wrote /tmp/scratch-1/a.json; created 2026-12-22 06:55 UTC; 1.5 UTC offset; 12:30 UTC";
    assert_eq!(
        normalise(s, dir),
        "wrote $D/a.json; created YYYY-MM-DD hh:mm UTC; 1.5 UTC offset; 12:30 UTC"
    );
    // A long output is kept by its head and a hash that any change moves.
    let long: String = (0..100).map(|i| format!("line {i}\n")).collect();
    let (mut a, mut b) = (String::new(), String::new());
    record_text(&mut a, "stdout", &long);
    record_text(&mut b, "stdout", &long.replace("line 99", "line 98"));
    assert_ne!(a, b);
    assert_eq!(a.lines().count(), HEAD_LINES + 1);
}
