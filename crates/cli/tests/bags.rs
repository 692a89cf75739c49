//! ROS 2 bags through the `placekit` binary, on real data (`../shared/data`): `make-bag`
//! writes images and CARMEN scans as sensor_msgs messages, `classify --bag` answers them
//! exactly as `classify --list` / `--laser-log` answer the same frames, the beliefs written
//! with `--out` read back in an independent reader, and a bag written by an independent
//! writer (Python `rosbags`) is read by placekit. The independent tools are the pinned
//! `rosbags` and `mcap` Python packages of `tests/ros2/requirements.txt`, installed into
//! `tests/ros2/.venv` by `tests/ros2/setup.sh` (which `.ci/run` calls). Bad bags: truncated,
//! an unknown pixel encoding, another type on the topic, a missing topic: named errors.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod run;

#[path = "../../placekit/tests/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use placekit::ros2::messages::encode_image;
use placekit::ros2::{BagWriter, Header, SensorType, Stamp};
use run::{placekit, text};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The venv's Python with rosbags and mcap, or `None` after saying why (a failure in CI).
fn python() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ros2");
    let py = dir.join(".venv/bin/python");
    let ok = Command::new(&py)
        .args(["-c", "import rosbags, mcap"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(py);
    }
    let msg = format!(
        "{} has no rosbags/mcap: run {} (.ci/run does) to check bags with independent readers",
        py.display(),
        dir.join("setup.sh").display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this test cannot be skipped");
    }
    eprintln!("SKIPPED: {msg}");
    None
}

/// Runs tests/ros2/bag_tool.py with `args`; its stdout.
fn bag_tool(py: &Path, args: &[&str]) -> String {
    let tool = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ros2/bag_tool.py");
    let out = Command::new(py).arg(tool).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "bag_tool {args:?}: {}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "{}", text(&out.stderr));
    text(&out.stdout)
}

/// `classify --model MODEL --bag BAG --topic TOPIC` and `extra`.
fn classify_bag(model: &Path, bag: &Path, topic: &str, extra: &[&str]) -> Output {
    let base = [
        "classify",
        "--model",
        s(model),
        "--bag",
        s(bag),
        "--topic",
        topic,
    ];
    placekit(&[&base[..], extra].concat())
}

/// Every column but the path (the frame number, the answer and the status).
fn answers(csv: &str) -> Vec<String> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!("{},{}", f[0], f[3..].join(","))
        })
        .collect()
}

/// A VPC model trained on rooms6 and 40 test images (10 per class of four), listed.
struct Camera {
    _dir: tempfile::TempDir,
    model: PathBuf,
    list: PathBuf,
    images: Vec<PathBuf>,
    dir: PathBuf,
}

fn camera() -> Option<&'static Camera> {
    static C: OnceLock<Option<Camera>> = OnceLock::new();
    C.get_or_init(|| {
        let data = common::data_dir()?;
        let d = tempfile::tempdir().unwrap();
        let model = d.path().join("rooms.placekit");
        ok(placekit(&[
            "-q",
            "train",
            "--data",
            s(&data.join("rooms6")),
            "--classes",
            "bedroom,bathroom,kitchen,living_room",
            "--out",
            s(&model),
        ]));
        let mut images = Vec::new();
        for class in ["kitchen", "bedroom", "bathroom", "living_room"] {
            let mut files: Vec<PathBuf> = std::fs::read_dir(data.join("rooms6/test").join(class))
                .unwrap()
                .map(|e| e.unwrap().path())
                .collect();
            files.sort();
            images.extend(files.into_iter().take(10));
        }
        let list = d.path().join("list.txt");
        let lines: Vec<&str> = images.iter().map(|p| s(p)).collect();
        std::fs::write(&list, lines.join("\n")).unwrap();
        Some(Camera {
            dir: d.path().to_path_buf(),
            _dir: d,
            model,
            list,
            images,
        })
    })
    .as_ref()
}

#[test]
fn image_bags_of_every_encoding_classify_as_the_files_do() {
    let Some(c) = camera() else {
        return;
    };
    let by_list = answers(&ok(placekit(&[
        "classify",
        "--model",
        s(&c.model),
        "--list",
        s(&c.list),
    ])));
    assert_eq!(by_list.len(), 40);
    let py = python();
    for (encoding, topic, schema) in [
        (
            "compressed",
            "/camera/image_raw/compressed",
            "sensor_msgs/msg/CompressedImage",
        ),
        ("rgb8", "/camera/image_raw", "sensor_msgs/msg/Image"),
        ("bgr8", "/camera/image_raw", "sensor_msgs/msg/Image"),
        ("mono8", "/camera/image_raw", "sensor_msgs/msg/Image"),
    ] {
        let bag = c.dir.join(format!("{encoding}.mcap"));
        let mut args = vec!["make-bag", "--out", s(&bag), "--encoding", encoding];
        args.extend(c.images.iter().map(|p| s(p)));
        assert!(ok(placekit(&args)).contains("wrote 40 message(s)"));
        let printed = ok(classify_bag(&c.model, &bag, topic, &[]));
        assert_eq!(
            answers(&printed),
            by_list,
            "{encoding}: the bag's answers are the files'"
        );
        assert!(
            printed.contains(&format!("{}#t=1700000000.100000000,", bag.display())),
            "{encoding}: lines are named by the header stamp"
        );
        // Two independent readers see the same bag.
        let Some(py) = &py else { continue };
        let summary: serde_json::Value =
            serde_json::from_str(&bag_tool(py, &["summary", s(&bag)])).unwrap();
        assert_eq!(summary["profile"], "ros2");
        assert_eq!(summary["mcap"][topic]["schema"], schema);
        assert_eq!(summary["mcap"][topic]["count"], 40);
        let messages = summary["messages"].as_array().unwrap();
        assert_eq!(messages.len(), 40);
        assert_eq!(
            messages[3]["stamp"],
            serde_json::json!([1_700_000_000, 300_000_000])
        );
        assert_eq!(messages[3]["log_time"], 1_700_000_000_300_000_000u64);
        if encoding != "compressed" {
            assert_eq!(messages[0]["encoding"], encoding);
            let (w, h) = (
                messages[0]["width"].as_u64().unwrap(),
                messages[0]["height"].as_u64().unwrap(),
            );
            let channels = if encoding == "mono8" { 1 } else { 3 };
            assert_eq!(messages[0]["bytes"].as_u64().unwrap(), w * h * channels);
        } else {
            assert_eq!(messages[0]["format"], "jpeg");
            assert_eq!(
                messages[0]["bytes"].as_u64().unwrap(),
                std::fs::metadata(&c.images[0]).unwrap().len()
            );
        }
    }
}

#[test]
fn beliefs_written_as_a_bag_read_back_in_rosbags() {
    let Some(c) = camera() else {
        return;
    };
    let bag = c.dir.join("beliefs-in.mcap");
    let mut args = vec!["make-bag", "--out", s(&bag), "--frame-id", "front_camera"];
    args.extend(c.images.iter().map(|p| s(p)));
    ok(placekit(&args));
    let beliefs = c.dir.join("beliefs.mcap");
    let jsonl = ok(classify_bag(
        &c.model,
        &bag,
        "/camera/image_raw/compressed",
        &["--format", "jsonl", "--out", s(&beliefs)],
    ));
    let Some(py) = python() else {
        return;
    };
    let read = bag_tool(&py, &["beliefs", s(&beliefs), "/placekit/belief"]);
    let ours: Vec<serde_json::Value> = jsonl
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let theirs: Vec<serde_json::Value> = read
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(theirs.len(), 40);
    for (i, (o, t)) in ours.iter().zip(&theirs).enumerate() {
        assert_eq!(t["type"], "placekit_msgs/msg/PlaceBelief");
        assert_eq!(t["frame_id"], "front_camera");
        let ns = 1_700_000_000_000_000_000u64 + i as u64 * 100_000_000;
        assert_eq!(
            t["log_time"], ns,
            "the belief is logged at its image's time"
        );
        assert_eq!(
            t["stamp"],
            serde_json::json!([1_700_000_000 + i / 10, (i % 10) * 100_000_000])
        );
        assert_eq!(t["classes"], o["classes"]);
        assert_eq!(t["predicted"], o["predicted"]);
        assert_eq!(t["filtered"], o["filtered"]);
        for (key, ours_key) in [
            ("frame_posterior", "posteriors"),
            ("posterior", "filtered_posteriors"),
        ] {
            let (a, b) = (t[key].as_array().unwrap(), o[ours_key].as_array().unwrap());
            assert_eq!(a.len(), 4);
            let sum: f64 = a.iter().map(|x| x.as_f64().unwrap()).sum();
            assert!((sum - 1.0).abs() < 1e-9, "{key} sums to {sum}");
            for (x, y) in a.iter().zip(b) {
                assert_eq!(
                    x.as_f64(),
                    y.as_f64(),
                    "{key} of belief {i}: the same float"
                );
            }
        }
    }
}

#[test]
fn a_bag_written_by_rosbags_classifies_as_the_files_do() {
    let Some(c) = camera() else {
        return;
    };
    let Some(py) = python() else {
        return;
    };
    let dir = c.dir.join("rosbags-bag");
    let mut args = vec!["write-compressed", s(&dir), "/front/compressed"];
    args.extend(c.images.iter().map(|p| s(p)));
    bag_tool(&py, &args);
    let bag = dir.join("rosbags-bag.mcap");
    let printed = ok(classify_bag(&c.model, &bag, "/front/compressed", &[]));
    let by_list = answers(&ok(placekit(&[
        "classify",
        "--model",
        s(&c.model),
        "--list",
        s(&c.list),
    ])));
    assert_eq!(answers(&printed), by_list);
}

#[test]
fn laser_scan_bags_classify_as_the_log_does() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let log = data.join("laser/carmen/freiburg-079-corrected.log.gz");
    let labels = data.join("laser/carmen/freiburg-079-place-labels.csv");
    let d = tempfile::tempdir().unwrap();
    let model = d.path().join("b79.placekit");
    ok(placekit(&[
        "-q",
        "train",
        "--laser-log",
        s(&log),
        "--labels",
        s(&labels),
        "--scan-stride",
        "10",
        "--out",
        s(&model),
    ]));
    let bag = d.path().join("scans.mcap");
    assert!(ok(placekit(&[
        "make-bag",
        "--laser-log",
        s(&log),
        "--out",
        s(&bag)
    ]))
    .contains("wrote 4791 message(s)"));
    let by_bag = ok(classify_bag(&model, &bag, "/scan", &[]));
    let by_log = ok(placekit(&[
        "classify",
        "--model",
        s(&model),
        "--laser-log",
        s(&log),
    ]));
    assert_eq!(answers(&by_bag), answers(&by_log));
    assert!(by_bag
        .lines()
        .nth(1)
        .unwrap()
        .contains("scans.mcap#t=0.227623000,"));
    // The boosted stumps find the corridor and the rooms of building 079 (a broken scan
    // decoding would not): the log's own labels, filtered.
    let corridor = by_bag.lines().filter(|l| l.contains(",corridor,")).count();
    let room = by_bag.lines().filter(|l| l.contains(",room,")).count();
    assert!(
        corridor > 1000 && room > 1000,
        "corridor {corridor}, room {room}"
    );
    if let Some(py) = python() {
        let summary: serde_json::Value =
            serde_json::from_str(&bag_tool(&py, &["summary", s(&bag)])).unwrap();
        let first = &summary["messages"][0];
        assert_eq!(first["type"], "sensor_msgs/msg/LaserScan");
        assert_eq!(first["beams"], 360);
        assert!((first["angle_increment"].as_f64().unwrap() - 0.5f64.to_radians()).abs() < 1e-6);
    }
    // An image model refuses a topic of scans at its first message, by name, as a wrong
    // argument (exit 2), strict or not (it used to fail message by message with exit 0).
    if let Some(c) = camera() {
        for strict in [&["--strict"][..], &[]] {
            let out = classify_bag(&c.model, &bag, "/scan", strict);
            assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
            let err = text(&out.stderr);
            assert!(
                err.contains(
                    "/scan carries laser scans (sensor_msgs/msg/LaserScan), the model reads images"
                ),
                "{err}"
            );
            assert!(
                text(&out.stdout).lines().count() <= 1,
                "no line per message"
            );
        }
    }
}

/// A bag with a mono8 Image and one of `encoding` on /cam, and a String message on /chatter.
fn odd_bag(path: &Path, encoding: &str) {
    let mut bag = BagWriter::new(path).unwrap();
    let cam = bag
        .add_topic(
            "/cam",
            SensorType::Image.name(),
            &SensorType::Image.definition(),
        )
        .unwrap();
    let chatter = bag
        .add_topic("/chatter", "std_msgs/msg/String", "string data")
        .unwrap();
    let header = Header {
        stamp: Stamp { sec: 5, nanosec: 0 },
        frame_id: "cam".into(),
    };
    let grey: Vec<u8> = (0..64 * 64).map(|i| (i * 37 % 251) as u8).collect();
    bag.write(
        cam,
        5_000_000_000,
        &encode_image(&header, "mono8", (64, 64, 64), &grey),
    )
    .unwrap();
    bag.write(
        cam,
        6_000_000_000,
        &encode_image(&header, encoding, (64, 64, 128), &[0; 64 * 128]),
    )
    .unwrap();
    bag.write(
        chatter,
        6_500_000_000,
        &[0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0],
    )
    .unwrap();
    bag.finish().unwrap();
}

#[test]
fn bad_bags_are_named_errors_and_what_was_classified_is_kept() {
    let Some(c) = camera() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let bag = d.path().join("odd.mcap");
    odd_bag(&bag, "16UC1");
    let classify = |extra: &[&str]| {
        placekit(
            &[
                &["classify", "--model", s(&c.model), "--bag", s(&bag)],
                extra,
            ]
            .concat(),
        )
    };
    // An unknown encoding: that message gets an error line, the stream goes on ...
    let out = classify(&["--topic", "/cam"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let lines = text(&out.stdout);
    assert!(lines.contains("0,") && lines.contains("odd.mcap#t=5.000000000,"));
    assert!(
        lines.contains("error: ") && lines.contains("`16UC1`"),
        "{lines}"
    );
    // ... unless --strict: exit 1 naming the bag, the message and the encoding.
    let out = classify(&["--topic", "/cam", "--strict"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("odd.mcap") && err.contains("message 1 on /cam") && err.contains("16UC1"),
        "{err}"
    );
    // Another type on the topic.
    let out = classify(&["--topic", "/chatter"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("/chatter carries std_msgs/msg/String"),
        "{err}"
    );
    // A topic the bag does not have: the ones it has.
    let out = classify(&["--topic", "/nope"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("no message on topic /nope") && err.contains("/cam (sensor_msgs/msg/Image)"),
        "{err}"
    );

    // A truncated bag: the messages before the cut are answered (and their beliefs written),
    // then exit 1 saying the file is truncated.
    let full = c.dir.join("compressed-for-cut.mcap");
    // Chunks of ~64 KB (three photographs): a reader recovers the complete ones.
    let mut args = vec!["make-bag", "--out", s(&full), "--chunk-size", "65536"];
    args.extend(c.images.iter().map(|p| s(p)));
    ok(placekit(&args));
    let bytes = std::fs::read(&full).unwrap();
    // Issue 29, class 7: bytes zeroed inside a chunk fail the chunk's CRC: exit 1 naming the
    // chunk, not a different answer with status ok.
    let mut zeroed = bytes.clone();
    let mid = zeroed.len() / 3;
    zeroed[mid..mid + 64].fill(0);
    let damaged = d.path().join("zeroed.mcap");
    std::fs::write(&damaged, &zeroed).unwrap();
    let out = classify_bag(&c.model, &damaged, "/camera/image_raw/compressed", &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("zeroed.mcap") && err.contains("chunk") && err.contains("CRC"),
        "{err}"
    );
    // With --lenient the damaged chunk is skipped and said, the others are classified, exit 0.
    let all = classify_bag(&c.model, &full, "/camera/image_raw/compressed", &[]);
    assert_eq!(all.status.code(), Some(0), "{}", text(&all.stderr));
    let out = classify_bag(
        &c.model,
        &damaged,
        "/camera/image_raw/compressed",
        &["--lenient"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("skipped damaged chunk")
            && err.contains("CRC")
            && err.contains("skipped 1 damaged chunk(s) (--lenient)"),
        "{err}"
    );
    let (kept, every) = (
        text(&out.stdout).lines().count(),
        text(&all.stdout).lines().count(),
    );
    assert!(kept > 1 && kept < every, "{kept} of {every} lines");
    let cut = d.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let beliefs = d.path().join("beliefs.mcap");
    let out = classify_bag(
        &c.model,
        &cut,
        "/camera/image_raw/compressed",
        &["--out", s(&beliefs)],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("cut.mcap") && err.contains("truncated"),
        "{err}"
    );
    let answered = text(&out.stdout).lines().count() - 1;
    assert!(
        (5..40).contains(&answered),
        "{answered} messages answered before the cut"
    );
    assert!(
        beliefs.is_file(),
        "the beliefs of the answered messages are kept"
    );
    if let Some(py) = python() {
        assert_eq!(
            bag_tool(&py, &["beliefs", s(&beliefs), "/placekit/belief"])
                .lines()
                .count(),
            answered
        );
    }
    // Not a bag at all.
    let junk = d.path().join("junk.mcap");
    std::fs::write(&junk, b"definitely not an MCAP file").unwrap();
    let out = classify_bag(&c.model, &junk, "/x", &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("junk.mcap: not a readable MCAP file"),
        "{}",
        text(&out.stderr)
    );
    // --bag without --topic, --out without --bag: usage errors.
    assert_eq!(
        placekit(&["classify", "--model", s(&c.model), "--bag", s(&junk)])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        placekit(&[
            "classify",
            "--model",
            s(&c.model),
            "--out",
            "x.mcap",
            s(&c.list)
        ])
        .status
        .code(),
        Some(2)
    );
}

/// The mean class accuracy of `decisions` (class names, one per message) against `truth`.
fn mean_class_accuracy(truth: &[Option<String>], decisions: &[String]) -> f64 {
    let mut per: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    for (t, d) in truth.iter().zip(decisions) {
        if let Some(t) = t {
            let e = per.entry(t.as_str()).or_default();
            e.0 += (t == d) as usize;
            e.1 += 1;
        }
    }
    per.values()
        .map(|(r, n)| *r as f64 / *n as f64)
        .sum::<f64>()
        / per.len() as f64
}

/// A JSON row of a fusion report by its name's start.
fn fusion_row<'a>(report: &'a serde_json::Value, starts: &str) -> &'a serde_json::Value {
    report["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"].as_str().unwrap().starts_with(starts))
        .unwrap_or_else(|| panic!("no row `{starts}` in {report}"))
}

#[test]
fn multimodal_tours_fuse_camera_and_laser_offline_and_over_a_bag() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let at = |p: &str| d.path().join(p).to_string_lossy().into_owned();
    let (ftoml, ljson, fjson, onejson) = (at("f.toml"), at("l.json"), at("f.json"), at("one.json"));
    let (camera, laser_model) = (at("camera.placekit"), at("laser.placekit"));
    // The laser: generated apartments toured room by room; two others toured across rooms.
    ok(placekit(&[
        "-q",
        "simulate",
        "--generated",
        "6",
        "--scans",
        "100",
        "--out",
        &at("rooms"),
    ]));
    ok(placekit(&[
        "-q",
        "train",
        "--laser-log",
        &at("rooms"),
        "--out",
        &laser_model,
    ]));
    ok(placekit(&[
        "-q",
        "simulate",
        "--generated",
        "2",
        "--skip",
        "50",
        "--tour",
        "cross-room",
        "--visits",
        "8",
        "--out",
        &at("tours"),
    ]));
    // The camera: the rooms6 test photographs of the apartments' four categories train it;
    // the tours show training photographs (disjoint).
    ok(placekit(&[
        "-q",
        "train",
        "--data",
        s(&data.join("rooms6/test")),
        "--classes",
        "bathroom,bedroom,entrance_hall,living_room",
        "--calibrate",
        "--out",
        &camera,
    ]));
    let mut tours = Vec::new();
    for k in [50, 51] {
        let (scans, track) = (
            at(&format!("tours/apartment-{k}.txt")),
            at(&format!("cam-{k}.csv")),
        );
        let said = ok(placekit(&[
            "make-tour",
            "--laser-tour",
            &scans,
            "--images",
            s(&data.join("rooms6/train")),
            "--map",
            "corridor=entrance_hall",
            "--uninformative",
            "0.2",
            "--seed",
            &k.to_string(),
            "--out",
            &track,
        ]));
        assert!(said.contains("with an image class label"), "{said}");
        let text = std::fs::read_to_string(&track).unwrap();
        assert!(
            text.starts_with("path,label,segment,time\n"),
            "{}",
            &text[..80]
        );
        assert!(
            text.contains("-uninformative/"),
            "a share of the views is uninformative"
        );
        tours.push((track, scans));
    }
    let tour_args: Vec<&str> = tours
        .iter()
        .flat_map(|(t, l)| ["--sequence", t.as_str(), "--laser-log", l.as_str()])
        .collect();
    // Offline: the product, then weights learned on the tours and saved.
    let models = [
        "eval",
        "--model",
        &camera,
        "--model",
        &laser_model,
        "--class-map",
        "entrance_hall=corridor",
    ];
    let learn = [
        &models[..],
        &tour_args,
        &[
            "--save-fusion",
            &ftoml,
            "--json",
            &ljson,
            "--learn-transitions",
        ],
    ]
    .concat();
    let printed = ok(placekit(&learn));
    assert!(
        printed.contains("transitions learned from the tours' labels"),
        "{printed}"
    );
    let saved = std::fs::read_to_string(&ftoml).unwrap();
    assert!(
        saved.contains("[transitions]") && saved.contains("leave_rate"),
        "{saved}"
    );
    assert!(
        printed.contains("classes bathroom, bedroom, corridor, living_room"),
        "{printed}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ljson.clone()).unwrap()).unwrap();
    let (cam, laser) = (
        fusion_row(&report, "camera alone"),
        fusion_row(&report, "laser alone"),
    );
    let product = fusion_row(&report, "fused: product");
    let learned = fusion_row(&report, "fused: learned");
    let acc = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    // Two senses per frame beat the better one alone; the learned weights do not lose on the
    // tours they were learned on (their negative log-likelihood is what they minimise).
    assert!(
        acc(product, "per_frame") > acc(cam, "per_frame").max(acc(laser, "per_frame")),
        "{report}"
    );
    assert!(acc(learned, "filtered") > 0.5, "{report}");
    assert_eq!(
        acc(product, "frames") as u64,
        acc(cam, "frames") as u64 + acc(laser, "frames") as u64
    );
    // The file evaluates what was learned.
    let again = [
        &["eval", "--fusion", &ftoml, "--json", &fjson][..],
        &tour_args,
    ]
    .concat();
    ok(placekit(&again));
    let from_file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fjson.clone()).unwrap()).unwrap();
    let weighted = fusion_row(&from_file, "fused: weights");
    for k in ["per_frame", "filtered", "smoothed", "viterbi"] {
        assert_eq!(acc(weighted, k), acc(learned, k), "{k}");
    }
    // Online: the first tour as one bag of both topics, classified by the fused stream,
    // decides every message as the offline fusion did.
    let bag = at("tour.mcap");
    let (track, scans) = &tours[0];
    ok(placekit(&[
        "make-bag",
        "--laser-log",
        scans,
        "--sequence",
        track,
        "--out",
        &bag,
    ]));
    let one = [
        "eval",
        "--fusion",
        &ftoml,
        "--sequence",
        track,
        "--laser-log",
        scans,
        "--json",
        &onejson,
    ];
    ok(placekit(&one));
    let offline: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(onejson.clone()).unwrap()).unwrap();
    let lines = ok(placekit(&[
        "classify",
        "--fusion",
        &ftoml,
        "--bag",
        &bag,
        "--topic",
        "/camera/image_raw/compressed",
        "--topic",
        "/scan",
        "--out",
        &at("beliefs.mcap"),
    ]));
    // The truth of each message, in the bag's order (an image before a scan of its stamp).
    let mut truth: Vec<(f64, u8, Option<String>)> = Vec::new();
    for row in std::fs::read_to_string(track).unwrap().lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let label = (!f[1].is_empty()).then(|| f[1].replace("entrance_hall", "corridor"));
        truth.push((f[3].parse().unwrap(), 0, label));
    }
    for row in std::fs::read_to_string(scans)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
    {
        let f: Vec<&str> = row.split_whitespace().collect();
        truth.push((f[0].parse().unwrap(), 1, Some(f[1].to_string())));
    }
    truth.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let classes = ["bathroom", "bedroom", "corridor", "living_room"];
    let truth: Vec<Option<String>> = truth
        .into_iter()
        .map(|t| t.2.filter(|l| classes.contains(&l.as_str())))
        .collect();
    let filtered: Vec<String> = lines
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().to_string())
        .collect();
    assert_eq!(filtered.len(), truth.len());
    let online = mean_class_accuracy(&truth, &filtered);
    let want = acc(fusion_row(&offline, "fused: weights"), "filtered");
    assert!(
        (online - want).abs() < 1e-12,
        "bag {online}, offline {want}"
    );
    // Several models need a bag, and one topic each.
    let e = placekit(&[
        "classify", "--fusion", &ftoml, "--bag", &bag, "--topic", "/scan",
    ]);
    run::assert_fails(&e, 2, "1 topic(s) for a fusion of 2 models");
    // A labelled map of one tour with its camera frames in the rooms' evidence: each frame
    // placed by the pose at its time, the camera's classes renamed onto the laser's.
    let (track, scans) = &tours[0];
    let map = |extra: &[&str]| -> serde_json::Value {
        let args = [
            &[
                "-q",
                "map",
                "--model",
                laser_model.as_str(),
                "--laser-log",
                scans,
                "--json",
            ],
            extra,
        ]
        .concat();
        serde_json::from_str(&ok(placekit(&args))).unwrap()
    };
    let laser_only = map(&[]);
    let camera_args = [
        "--camera-model",
        camera.as_str(),
        "--sequence",
        track,
        "--class-map",
        "entrance_hall=corridor",
    ];
    let both = map(&camera_args);
    let frames = std::fs::read_to_string(track).unwrap().lines().count() as u64 - 1;
    let added = both["scans"].as_u64().unwrap() - laser_only["scans"].as_u64().unwrap();
    assert!(
        added > frames / 2 && added <= frames,
        "{added} of {frames} camera frames placed"
    );
    assert_eq!(
        both["rooms"].as_array().unwrap().len(),
        laser_only["rooms"].as_array().unwrap().len()
    );
    // Camera classes that name no room class are a named error.
    let e = placekit(&[
        "map",
        "--model",
        &laser_model,
        "--laser-log",
        scans,
        "--camera-model",
        &camera,
        "--sequence",
        track,
        "--class-map",
        "bathroom=kitchen,bedroom=attic,entrance_hall=hall,living_room=lounge",
    ]);
    run::assert_fails(&e, 2, "no camera class");
}
