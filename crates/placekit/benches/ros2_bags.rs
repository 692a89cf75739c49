//! Reading ROS 2 bags: messages per second through `TopicReader` (the MCAP stream, CDR, the
//! image decoded and turned grey, what `classify --bag` does before the descriptor), against
//! the baseline of the same 50 rooms6 photographs read from their JPEG files in the same run.
//!
//! Rows (group `bag_read_decode_50_images`, throughput in messages): `jpeg_files` (baseline:
//! `ImageLoader::load` + grey per file), `bag_compressed` (CompressedImage holding the same
//! JPEG bytes), `bag_rgb8`, `bag_mono8` (raw Image messages), and `bag_laser_scans` (4 791
//! LaserScan messages of the Freiburg 079 log, its own group).
//!
//! Needs `../shared/data`. Run: `cargo bench -p placekit --bench ros2_bags`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use placekit::laser::io::carmen::{self, CarmenOptions};
use placekit::ros2::messages::{encode_compressed_image, encode_image, encode_laser_scan};
use placekit::ros2::{BagWriter, Header, SensorData, SensorType, Stamp, TopicReader};
use placekit::vision::decode::ImageLoader;

fn data() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    assert!(
        d.join("README.md").is_file(),
        "this benchmark reads ../shared/data (not found at {})",
        d.display()
    );
    d
}

fn header(i: usize) -> Header {
    Header {
        stamp: Stamp {
            sec: i as i32,
            nanosec: 0,
        },
        frame_id: "camera".into(),
    }
}

/// Writes one bag of `messages` on /t.
fn bag(path: &Path, kind: SensorType, messages: impl Iterator<Item = Vec<u8>>) {
    let mut b = BagWriter::new(path).unwrap();
    let ch = b.add_topic("/t", kind.name(), &kind.definition()).unwrap();
    for (i, m) in messages.enumerate() {
        b.write(ch, i as u64, &m).unwrap();
    }
    b.finish().unwrap();
}

/// Reads every message of /t, turning images grey; the number read.
fn read(path: &Path, loader: &ImageLoader) -> usize {
    let mut n = 0;
    for m in TopicReader::open(path, "/t", loader.clone()).unwrap() {
        match m.unwrap().frame.unwrap().data {
            SensorData::Image(d) => {
                std::hint::black_box(d.gray().unwrap());
            }
            SensorData::Scan(s) => {
                std::hint::black_box(s);
            }
        }
        n += 1;
    }
    n
}

fn bench(c: &mut Criterion) {
    let data = data();
    let mut files: Vec<PathBuf> = std::fs::read_dir(data.join("rooms6/test/kitchen"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files.truncate(50);
    let loader = ImageLoader::default();
    let d = tempfile::tempdir().unwrap();
    let compressed = d.path().join("compressed.mcap");
    bag(
        &compressed,
        SensorType::CompressedImage,
        files
            .iter()
            .enumerate()
            .map(|(i, f)| encode_compressed_image(&header(i), "jpeg", &std::fs::read(f).unwrap())),
    );
    let rgb8 = d.path().join("rgb8.mcap");
    bag(
        &rgb8,
        SensorType::Image,
        files.iter().enumerate().map(|(i, f)| {
            let rgb = loader.load_rgb(f).unwrap();
            let (w, h) = (rgb.width() as u32, rgb.height() as u32);
            encode_image(&header(i), "rgb8", (w, h, 3 * w), rgb.as_slice())
        }),
    );
    let mono8 = d.path().join("mono8.mcap");
    bag(
        &mono8,
        SensorType::Image,
        files.iter().enumerate().map(|(i, f)| {
            let g = loader.load_gray(f).unwrap();
            let (w, h) = (g.width() as u32, g.height() as u32);
            encode_image(&header(i), "mono8", (w, h, w), g.as_slice())
        }),
    );
    let mut group = c.benchmark_group("bag_read_decode_50_images");
    group.sample_size(20);
    group.throughput(Throughput::Elements(files.len() as u64));
    group.bench_function("jpeg_files", |b| {
        b.iter(|| {
            for f in &files {
                std::hint::black_box(loader.load(f).unwrap().gray().unwrap());
            }
        })
    });
    for (name, path) in [
        ("bag_compressed", &compressed),
        ("bag_rgb8", &rgb8),
        ("bag_mono8", &mono8),
    ] {
        group.bench_function(name, |b| b.iter(|| assert_eq!(read(path, &loader), 50)));
    }
    group.finish();

    let log = data.join("laser/carmen/freiburg-079-corrected.log.gz");
    let scans = carmen::read(&log, CarmenOptions::default()).unwrap().scans;
    let laser = d.path().join("scans.mcap");
    bag(
        &laser,
        SensorType::LaserScan,
        scans
            .iter()
            .enumerate()
            .map(|(i, s)| encode_laser_scan(&header(i), s)),
    );
    let mut group = c.benchmark_group("bag_read_decode_scans");
    group.sample_size(20);
    group.throughput(Throughput::Elements(scans.len() as u64));
    group.bench_function("bag_laser_scans", |b| {
        b.iter(|| assert_eq!(read(&laser, &loader), scans.len()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
