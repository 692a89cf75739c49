//! Bag files end to end in the library: what [`BagWriter`] writes, [`BagReader`] and
//! [`TopicReader`] read back; chunks compressed with zstd and lz4 (as rosbag2 records them)
//! read the same; a bag cut at any byte gives the messages before the cut, then an error that
//! names the file, and never a panic.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::BTreeMap;
use std::path::Path;

use placekit_laser::{Scan, ScanGeometry};
use placekit_ros2::messages::{encode_image, encode_laser_scan};
use placekit_ros2::{BagReader, BagWriter, Header, SensorData, SensorType, Stamp, TopicReader};
use placekit_vision::decode::ImageLoader;

fn header(i: u32) -> Header {
    Header {
        stamp: Stamp {
            sec: 100 + i as i32,
            nanosec: 7,
        },
        frame_id: "base".into(),
    }
}

fn image(i: u32) -> Vec<u8> {
    let pixels: Vec<u8> = (0..32 * 24 * 3).map(|k| (k as u32 * 7 + i) as u8).collect();
    encode_image(&header(i), "rgb8", (32, 24, 96), &pixels)
}

fn scan(i: u32) -> Vec<u8> {
    let g = ScanGeometry {
        beams: 181,
        start_angle: -std::f32::consts::FRAC_PI_2,
        angle_step: std::f32::consts::PI / 180.0,
        max_range: 30.0,
    };
    let ranges = (0..181)
        .map(|k| 1.0 + ((k + i) % 40) as f32 * 0.5)
        .collect();
    encode_laser_scan(&header(i), &Scan::new(ranges, g, 0.0, None).unwrap())
}

/// Ten images on /cam and ten scans on /scan, interleaved.
fn messages() -> Vec<(&'static str, u64, Vec<u8>)> {
    (0..10)
        .flat_map(|i| {
            [
                ("/cam", 1_000 + 2 * i as u64, image(i)),
                ("/scan", 1_001 + 2 * i as u64, scan(i)),
            ]
        })
        .collect()
}

fn write_with_placekit(path: &Path) {
    let mut bag = BagWriter::new(path).unwrap();
    let cam = bag
        .add_topic(
            "/cam",
            SensorType::Image.name(),
            &SensorType::Image.definition(),
        )
        .unwrap();
    let laser = bag
        .add_topic(
            "/scan",
            SensorType::LaserScan.name(),
            &SensorType::LaserScan.definition(),
        )
        .unwrap();
    for (topic, t, data) in messages() {
        bag.write(if topic == "/cam" { cam } else { laser }, t, &data)
            .unwrap();
    }
    bag.finish().unwrap();
}

/// The same messages through the mcap crate's own writer, chunks compressed.
fn write_compressed(path: &Path, compression: mcap::Compression) {
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(Some(compression))
        .chunk_size(Some(4096))
        .create(f)
        .unwrap();
    let mut ids = BTreeMap::new();
    for (topic, kind) in [
        ("/cam", SensorType::Image),
        ("/scan", SensorType::LaserScan),
    ] {
        let schema = w
            .add_schema(kind.name(), "ros2msg", kind.definition().as_bytes())
            .unwrap();
        ids.insert(
            topic,
            w.add_channel(schema, topic, "cdr", &BTreeMap::new())
                .unwrap(),
        );
    }
    for (seq, (topic, t, data)) in messages().into_iter().enumerate() {
        let h = mcap::records::MessageHeader {
            channel_id: ids[topic],
            sequence: seq as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&h, &data).unwrap();
    }
    w.finish().unwrap();
}

/// A message as the tests compare them: topic, log time, bytes.
type ReadMessage = (String, u64, Vec<u8>);

fn read_all(path: &Path) -> Vec<ReadMessage> {
    let (messages, error) = read_to_error(path);
    assert_eq!(error, None, "{}", path.display());
    messages
}

/// The messages (topic, log time, bytes) a strict reader gives, and the error that ends it.
fn read_to_error(path: &Path) -> (Vec<ReadMessage>, Option<String>) {
    let mut got = Vec::new();
    let mut error = None;
    for m in BagReader::open(path).unwrap() {
        match m {
            Ok(m) => got.push((m.channel.topic.clone(), m.log_time, m.data)),
            Err(e) => error = Some(e.to_string()),
        }
    }
    (got, error)
}

#[test]
fn bags_read_back_what_was_written_compressed_or_not() {
    let d = tempfile::tempdir().unwrap();
    let expected: Vec<(String, u64, Vec<u8>)> = messages()
        .into_iter()
        .map(|(t, time, data)| (t.to_string(), time, data))
        .collect();
    let plain = d.path().join("plain.mcap");
    write_with_placekit(&plain);
    assert_eq!(read_all(&plain), expected);
    for (name, c) in [
        ("zstd", mcap::Compression::Zstd),
        ("lz4", mcap::Compression::Lz4),
    ] {
        let p = d.path().join(format!("{name}.mcap"));
        write_compressed(&p, c);
        assert_eq!(read_all(&p), expected, "{name} chunks");
    }
    // The channels, with their types.
    let mut r = BagReader::open(&plain).unwrap();
    r.by_ref().for_each(drop);
    let channels: Vec<(String, String)> = r
        .channels()
        .iter()
        .map(|c| (c.topic.clone(), c.schema_name.clone()))
        .collect();
    assert_eq!(
        channels,
        [
            ("/cam".to_string(), "sensor_msgs/msg/Image".to_string()),
            ("/scan".to_string(), "sensor_msgs/msg/LaserScan".to_string())
        ]
    );
}

#[test]
fn a_topic_reads_as_decoded_frames() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("b.mcap");
    write_with_placekit(&p);
    let scans: Vec<_> = TopicReader::open(&p, "/scan", ImageLoader::default())
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(scans.len(), 10);
    for (i, m) in scans.iter().enumerate() {
        assert_eq!(m.index, 2 * i + 1, "counted over both topics");
        let f = m.frame.as_ref().unwrap();
        assert_eq!(f.header, header(i as u32));
        let SensorData::Scan(s) = &f.data else {
            panic!("a scan")
        };
        assert_eq!(s.ranges().len(), 181);
        assert_eq!(s.timestamp, 100.0 + i as f64 + 7e-9);
    }
    let images: Vec<_> = TopicReader::open(&p, "/cam", ImageLoader::default())
        .unwrap()
        .map(|m| m.unwrap().frame.unwrap())
        .collect();
    let SensorData::Image(img) = &images[3].data else {
        panic!("an image")
    };
    let rgb = img.rgb().unwrap();
    assert_eq!((rgb.width(), rgb.height()), (32, 24));
    assert_eq!(rgb.as_slice()[0], 3);
}

#[test]
fn a_bag_cut_anywhere_gives_the_messages_before_the_cut_then_a_named_error() {
    let d = tempfile::tempdir().unwrap();
    let full = d.path().join("full.mcap");
    write_with_placekit(&full);
    let bytes = std::fs::read(&full).unwrap();
    let all = read_all(&full);
    let cut = d.path().join("cut.mcap");
    let mut previous = 0;
    for at in (0..bytes.len()).step_by(97).chain([bytes.len() - 1]) {
        std::fs::write(&cut, &bytes[..at]).unwrap();
        let (got, error) = read_to_error(&cut);
        assert_eq!(
            got[..],
            all[..got.len()],
            "cut at {at}: a prefix of the messages"
        );
        assert!(
            got.len() >= previous,
            "cut at {at}: no fewer than an earlier cut"
        );
        previous = got.len();
        let e = error.unwrap_or_else(|| panic!("cut at {at} of {}: no error", bytes.len()));
        assert!(
            e.contains("cut.mcap") && e.contains("not a readable MCAP file"),
            "{e}"
        );
    }
    assert!(
        previous >= 15,
        "most messages come before the summary at the end"
    );
}

#[test]
fn a_damaged_byte_outside_the_chunks_records_fails_the_data_sections_crc() {
    let d = tempfile::tempdir().unwrap();
    let full = d.path().join("full.mcap");
    write_with_placekit(&full);
    let all = read_all(&full);
    let mut bytes = std::fs::read(&full).unwrap();
    // Walk the records after the 8-byte magic to the first chunk (opcode 0x06) and damage its
    // message start time: a chunk header field, outside the records its own CRC covers.
    let mut at = 8;
    loop {
        let op = bytes[at];
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if op == 0x06 {
            bytes[at + 9] ^= 0x01;
            break;
        }
        at += 9 + len;
    }
    let damaged = d.path().join("damaged.mcap");
    std::fs::write(&damaged, &bytes).unwrap();
    let (got, error) = read_to_error(&damaged);
    // Every message is read (the chunks' records are sound), then the file is named damaged.
    assert_eq!(got, all);
    let e = error.expect("an error for the data section's CRC");
    assert!(
        e.contains("damaged.mcap") && e.contains("the data section fails its CRC"),
        "{e}"
    );
    // A lenient reader keeps the messages and says nothing of it.
    let lenient: Vec<_> = BagReader::open(&damaged)
        .unwrap()
        .lenient()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    assert_eq!(lenient.len(), all.len());
    // The undamaged file passes its CRC.
    assert!(BagReader::open(&full).unwrap().all(|m| m.is_ok()));
}

#[test]
fn a_damaged_attachment_fails_its_crc() {
    let d = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    {
        let mut w = mcap::Writer::new(std::io::Cursor::new(&mut bytes)).unwrap();
        w.attach(&mcap::Attachment {
            log_time: 1,
            create_time: 2,
            name: "calibration.yaml".into(),
            media_type: "text/yaml".into(),
            data: std::borrow::Cow::Borrowed(b"ATTACHED-BYTES"),
        })
        .unwrap();
        w.finish().unwrap();
    }
    let good = d.path().join("good.mcap");
    std::fs::write(&good, &bytes).unwrap();
    assert!(BagReader::open(&good).unwrap().all(|m| m.is_ok()));
    let at = bytes
        .windows(14)
        .position(|w| w == b"ATTACHED-BYTES")
        .unwrap();
    bytes[at] ^= 0x20;
    let damaged = d.path().join("damaged.mcap");
    std::fs::write(&damaged, &bytes).unwrap();
    let e = BagReader::open(&damaged)
        .unwrap()
        .find_map(|m| m.err())
        .expect("an error for the attachment")
        .to_string();
    assert!(
        e.contains("damaged.mcap") && e.contains("\"calibration.yaml\" fails its CRC"),
        "{e}"
    );
    assert!(BagReader::open(&damaged)
        .unwrap()
        .lenient()
        .all(|m| m.is_ok()));
}

/// What a strict reader gives of a bag in memory: its messages, and whether an error ended it.
fn read_bytes(bytes: &[u8]) -> (Vec<ReadMessage>, bool) {
    let mut got = Vec::new();
    for m in BagReader::new(bytes, Path::new("damaged.mcap")) {
        match m {
            Ok(m) => got.push((m.channel.topic.clone(), m.log_time, m.data)),
            Err(_) => return (got, true),
        }
    }
    (got, false)
}

/// Issue 29, class 7: damage anywhere in a bag is found. Every byte of a bag (placekit's
/// uncompressed chunks, and zstd chunks written by the mcap crate) is flipped, and bursts of
/// four bytes at every position are scrambled (CRC-32 detects every burst of up to 32 bits):
/// each damaged bag either ends in an error or reads exactly the messages written. A reader
/// that skipped a CRC would give a damaged message with no error and fail here.
#[test]
fn damage_at_any_byte_is_an_error_or_changes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let plain = d.path().join("plain.mcap");
    write_with_placekit(&plain);
    let zstd = d.path().join("zstd.mcap");
    write_compressed(&zstd, mcap::Compression::Zstd);
    // And a small bag of many chunks (the fuzz target's), every bit of every byte flipped: a
    // Channel opcode in the summary flipped into a Message used to read as a 13th message.
    let small = d.path().join("small.mcap");
    {
        let mut bag = BagWriter::with_chunk_size(&small, 256).unwrap();
        let cam = bag.add_topic(
            "/cam",
            SensorType::Image.name(),
            &SensorType::Image.definition(),
        );
        let laser = SensorType::LaserScan;
        let scan = bag.add_topic("/scan", laser.name(), &laser.definition());
        let (cam, scan) = (cam.unwrap(), scan.unwrap());
        for i in 0..12u8 {
            let data: Vec<u8> = (0..40 + i as usize)
                .map(|k| (k as u8).wrapping_mul(i))
                .collect();
            bag.write(if i % 2 == 0 { cam } else { scan }, 1_000 + i as u64, &data)
                .unwrap();
        }
        bag.finish().unwrap();
    }
    let bytes = std::fs::read(&small).unwrap();
    let all = read_all(&small);
    for at in 0..bytes.len() {
        for bit in 0..8 {
            let mut damaged = bytes.clone();
            damaged[at] ^= 1 << bit;
            let (got, failed) = read_bytes(&damaged);
            assert!(
                failed || got == all,
                "small bag: bit {bit} of byte {at} flipped read as other messages, no error"
            );
        }
    }
    for path in [&plain, &zstd] {
        let bytes = std::fs::read(path).unwrap();
        let all = read_all(path);
        let mut errors = 0;
        for at in 0..bytes.len() {
            let burst = at % 3 == 0;
            let mut damaged = bytes.clone();
            if burst {
                let end = (at + 4).min(bytes.len());
                for (k, b) in damaged[at..end].iter_mut().enumerate() {
                    *b ^= 0x5a ^ (k as u8 * 37);
                }
            } else {
                damaged[at] ^= 1 << (at % 8);
            }
            let (got, failed) = read_bytes(&damaged);
            if failed {
                errors += 1;
            } else {
                assert_eq!(
                    got,
                    all,
                    "{}: damage at byte {at} of {} read as other messages, no error",
                    path.display(),
                    bytes.len()
                );
            }
        }
        // The summary after the data section is not read by a streaming reader: its damage
        // changes nothing. Everything before it is covered.
        assert!(
            errors * 10 > bytes.len() * 7,
            "{}: {errors} of {} damaged bags were errors",
            path.display(),
            bytes.len()
        );
    }
}
