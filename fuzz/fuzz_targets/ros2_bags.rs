//! ROS 2 bags: the MCAP stream reader, then every message decoded as each sensor type.
#![no_main]
use libfuzzer_sys::fuzz_target;
use placekit::ros2::{decode, BagReader, SensorType};
use placekit::vision::decode::ImageLoader;
use std::path::Path;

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
});
