//! ROS 2 bags: the MCAP stream reader, then every message decoded as each sensor type. And
//! damage is found (issue 29, class 7): the input's first bytes also pick a burst of up to four
//! bytes to scramble in a small bag placekit wrote; the damaged bag must end in an error or
//! read exactly the messages written (CRC-32 detects every burst of up to 32 bits, and every
//! byte of the data section is under the chunk's or the data section's CRC).
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::ros2::{decode, BagReader, BagWriter, SensorType};
use placekit::vision::decode::ImageLoader;
use std::path::Path;
use std::sync::OnceLock;

type Messages = Vec<(String, u64, Vec<u8>)>;

/// A strict reader's messages of `bytes`, or `None` when an error ended them.
fn read(bytes: &[u8]) -> Option<Messages> {
    let mut got = Vec::new();
    for m in BagReader::new(bytes, Path::new("fuzz.mcap")) {
        let m = m.ok()?;
        got.push((m.channel.topic.clone(), m.log_time, m.data));
    }
    Some(got)
}

/// Twelve messages on two topics in chunks of 256 bytes, and what they read as.
fn reference() -> &'static (Vec<u8>, Messages) {
    static BAG: OnceLock<(Vec<u8>, Messages)> = OnceLock::new();
    BAG.get_or_init(|| {
        let path = std::env::temp_dir().join(format!("placekit-fuzz-{}.mcap", std::process::id()));
        let mut bag = BagWriter::with_chunk_size(&path, 256).expect("a bag in the temp folder");
        let image = SensorType::Image;
        let cam = bag.add_topic("/cam", image.name(), &image.definition()).expect("topic");
        let laser = SensorType::LaserScan;
        let scan = bag.add_topic("/scan", laser.name(), &laser.definition()).expect("topic");
        for i in 0..12u8 {
            let data: Vec<u8> = (0..40 + i as usize).map(|k| (k as u8).wrapping_mul(i)).collect();
            bag.write(if i % 2 == 0 { cam } else { scan }, 1_000 + i as u64, &data).expect("write");
        }
        bag.finish().expect("finish");
        let bytes = std::fs::read(&path).expect("read back");
        let _ = std::fs::remove_file(&path);
        let messages = read(&bytes).expect("the reference bag reads");
        (bytes, messages)
    })
}

fuzz_target!(|data: &[u8]| {
    let loader = ImageLoader {
        max_pixels: 4_000_000,
        ..ImageLoader::default()
    };
    for m in BagReader::new(data, Path::new("fuzz.mcap")).take(64) {
        let Ok(m) = m else { break };
        for kind in [SensorType::Image, SensorType::CompressedImage, SensorType::LaserScan] {
            let _ = decode(kind, &m.data, &loader, Path::new("fuzz.mcap#0"));
        }
    }
    if data.len() >= 3 {
        let (bag, messages) = reference();
        let at = u16::from_le_bytes([data[0], data[1]]) as usize % bag.len();
        let mut damaged = bag.clone();
        let end = (at + 4).min(bag.len());
        for (b, x) in damaged[at..end].iter_mut().zip(data[2..].iter()) {
            *b ^= x;
        }
        if let Some(got) = read(&damaged) {
            assert!(&got == messages, "damage at byte {at} read as other messages, no error");
        }
    }
});
