//! Sensor data written as a bag topic, the way a robot's driver records it: laser scans as
//! `sensor_msgs/msg/LaserScan` with their own stamps, image files as `sensor_msgs/msg/Image`
//! (mono8, rgb8, bgr8) or `sensor_msgs/msg/CompressedImage` (the file's own JPEG or PNG bytes)
//! at a fixed rate from a start time. `placekit make-bag` is a thin caller.

use std::path::Path;

use placekit_core::{Error, Result};
use placekit_laser::Scan;
use placekit_vision::decode::ImageLoader;

use crate::bag_writer::BagWriter;
use crate::messages::{encode_compressed_image, encode_image, encode_laser_scan};
use crate::messages::{Header, SensorType, Stamp};

/// How images are stored in the bag (the variants' comments are `make-bag --encoding`'s help).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ImageEncoding {
    /// sensor_msgs/msg/CompressedImage holding each file's own bytes (JPEG or PNG files).
    Compressed,
    /// sensor_msgs/msg/Image, 8-bit RGB.
    Rgb8,
    /// sensor_msgs/msg/Image, 8-bit BGR (OpenCV's order).
    Bgr8,
    /// sensor_msgs/msg/Image, 8-bit grey.
    Mono8,
}

impl ImageEncoding {
    /// The message type the encoding is stored as.
    pub fn sensor_type(self) -> SensorType {
        match self {
            ImageEncoding::Compressed => SensorType::CompressedImage,
            _ => SensorType::Image,
        }
    }

    /// The conventional topic for images of this encoding.
    pub fn default_topic(self) -> &'static str {
        match self {
            ImageEncoding::Compressed => "/camera/image_raw/compressed",
            _ => "/camera/image_raw",
        }
    }
}

/// The default topic of laser scans.
pub const SCAN_TOPIC: &str = "/scan";

impl Stamp {
    /// A stamp from seconds since 1970, to the whole nanosecond (an f64 of seconds since 1970
    /// does not keep nanoseconds: the fraction is rounded separately). Times before 1970 are
    /// 0; a time that is not finite or past 2038 (the stamp's `i32` seconds) is an error.
    pub fn from_seconds(t: f64) -> Result<Stamp> {
        if !(t.is_finite() && t < i32::MAX as f64) {
            return Err(Error::param(
                "stamp",
                format!("{t}: seconds since 1970, finite and before 2038"),
            ));
        }
        Ok(Stamp::from_nanoseconds(Stamp::nanoseconds_of(t)))
    }

    /// A stamp from nanoseconds since 1970.
    pub fn from_nanoseconds(ns: u64) -> Stamp {
        Stamp {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    fn nanoseconds_of(t: f64) -> u64 {
        let sec = t.floor();
        (sec.max(0.0) as u64) * 1_000_000_000 + ((t - sec).max(0.0) * 1e9).round() as u64
    }
}

/// Writes `scans` as one `LaserScan` topic of `bag`, each stamped with its own time stamp;
/// returns the number of messages.
pub fn write_scans(
    bag: &mut BagWriter,
    topic: &str,
    frame_id: &str,
    scans: &[Scan],
) -> Result<usize> {
    let kind = SensorType::LaserScan;
    let channel = bag.add_topic(topic, kind.name(), &kind.definition())?;
    for s in scans {
        let header = Header {
            stamp: Stamp::from_seconds(s.timestamp)?,
            frame_id: frame_id.to_string(),
        };
        bag.write(
            channel,
            header.stamp.nanoseconds(),
            &encode_laser_scan(&header, s),
        )?;
    }
    Ok(scans.len())
}

/// Writes image files as one image topic of `bag`: the i-th at `start + i / rate` seconds
/// since 1970; returns the number of messages.
pub fn write_images<'a>(
    bag: &mut BagWriter,
    topic: &str,
    frame_id: &str,
    images: impl IntoIterator<Item = &'a Path>,
    (start, rate): (f64, f64),
    encoding: ImageEncoding,
) -> Result<usize> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::param(
            "rate",
            format!("{rate}: frames per second > 0"),
        ));
    }
    if !(start.is_finite() && (0.0..i32::MAX as f64).contains(&start)) {
        return Err(Error::param(
            "start",
            format!("{start}: seconds since 1970"),
        ));
    }
    let start = Stamp::from_seconds(start)?.nanoseconds();
    let kind = encoding.sensor_type();
    let channel = bag.add_topic(topic, kind.name(), &kind.definition())?;
    let loader = ImageLoader::default();
    let mut count = 0;
    for (i, path) in images.into_iter().enumerate() {
        let header = Header {
            stamp: Stamp::from_nanoseconds(start + (i as f64 * 1e9 / rate).round() as u64),
            frame_id: frame_id.to_string(),
        };
        let message = image_message(&loader, path, &header, encoding)?;
        bag.write(channel, header.stamp.nanoseconds(), &message)?;
        count += 1;
    }
    Ok(count)
}

/// One sensor's topic of a multi-modal bag.
#[derive(Clone, Copy, Debug)]
pub struct TopicSpec<'a> {
    /// The topic name.
    pub topic: &'a str,
    /// The messages' `header.frame_id`.
    pub frame_id: &'a str,
}

/// Writes a multi-modal tour into `bag` as two topics, a `LaserScan` topic of `scans` (each
/// stamped with its own time) and an image topic of `images` (each file at its time, seconds
/// since 1970), the messages of both in one time order (an image before a scan of the same
/// stamp: the order `eval` fuses a tour in when the camera's model comes first), as a robot's
/// recorder writes them; returns the numbers of scans and images.
pub fn write_tour(
    bag: &mut BagWriter,
    (laser, scans): (TopicSpec, &[Scan]),
    (camera, images): (TopicSpec, &[(f64, &Path)]),
    encoding: ImageEncoding,
) -> Result<(usize, usize)> {
    let scan_kind = SensorType::LaserScan;
    let scan_channel = bag.add_topic(laser.topic, scan_kind.name(), &scan_kind.definition())?;
    let image_kind = encoding.sensor_type();
    let image_channel = bag.add_topic(camera.topic, image_kind.name(), &image_kind.definition())?;
    let loader = ImageLoader::default();
    let (mut i, mut j) = (0, 0);
    while i < scans.len() || j < images.len() {
        let scan_first = j == images.len() || (i < scans.len() && scans[i].timestamp < images[j].0);
        if scan_first {
            let s = &scans[i];
            let header = Header {
                stamp: Stamp::from_seconds(s.timestamp)?,
                frame_id: laser.frame_id.to_string(),
            };
            let message = encode_laser_scan(&header, s);
            bag.write(scan_channel, header.stamp.nanoseconds(), &message)?;
            i += 1;
        } else {
            let (t, path) = images[j];
            let header = Header {
                stamp: Stamp::from_seconds(t)?,
                frame_id: camera.frame_id.to_string(),
            };
            let message = image_message(&loader, path, &header, encoding)?;
            bag.write(image_channel, header.stamp.nanoseconds(), &message)?;
            j += 1;
        }
    }
    Ok((scans.len(), images.len()))
}

/// One image file as the message of `encoding`.
pub fn image_message(
    loader: &ImageLoader,
    path: &Path,
    header: &Header,
    encoding: ImageEncoding,
) -> Result<Vec<u8>> {
    Ok(match encoding {
        ImageEncoding::Compressed => {
            let bytes = placekit_vision::decode::read_image_file(path)?;
            let format = if bytes.starts_with(&[0xff, 0xd8]) {
                "jpeg"
            } else if bytes.starts_with(b"\x89PNG") {
                "png"
            } else {
                return Err(Error::dataset(
                    path,
                    None,
                    "not a JPEG or PNG file (a CompressedImage holds one); use --encoding rgb8",
                ));
            };
            encode_compressed_image(header, format, &bytes)
        }
        ImageEncoding::Mono8 => {
            let g = loader.load_gray(path)?;
            let (w, h) = (g.width() as u32, g.height() as u32);
            encode_image(header, "mono8", (w, h, w), g.as_slice())
        }
        ImageEncoding::Rgb8 => {
            let rgb = loader.load_rgb(path)?;
            let (w, h) = (rgb.width() as u32, rgb.height() as u32);
            encode_image(header, "rgb8", (w, h, 3 * w), rgb.as_slice())
        }
        ImageEncoding::Bgr8 => {
            let rgb = loader.load_rgb(path)?;
            let (w, h) = (rgb.width() as u32, rgb.height() as u32);
            let bgr: Vec<u8> = rgb
                .as_slice()
                .chunks_exact(3)
                .flat_map(|p| [p[2], p[1], p[0]])
                .collect();
            encode_image(header, "bgr8", (w, h, 3 * w), &bgr)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_keep_whole_nanoseconds_and_refuse_what_an_i32_cannot_hold() {
        let s = Stamp::from_seconds(1_700_000_000.25).unwrap();
        assert_eq!((s.sec, s.nanosec), (1_700_000_000, 250_000_000));
        assert_eq!(Stamp::from_seconds(-5.0).unwrap(), Stamp::default());
        for bad in [f64::NAN, f64::INFINITY, 3e9] {
            assert!(Stamp::from_seconds(bad).is_err(), "{bad}");
        }
        let ns = 1_234_567_890_123_456_789;
        assert_eq!(Stamp::from_nanoseconds(ns).nanoseconds(), ns);
    }

    #[test]
    fn a_tour_bag_interleaves_both_topics_in_time_order() {
        use crate::bag_reader::BagReader;
        use placekit_laser::ScanGeometry;
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("v.png");
        // A 2 x 1 grey PNG, written by hand (this crate has no encoder).
        std::fs::write(&png, tiny_png()).unwrap();
        let g = ScanGeometry {
            beams: 3,
            start_angle: -1.0,
            angle_step: 1.0,
            max_range: 5.0,
        };
        let scans: Vec<Scan> = [0.0, 0.1, 0.2, 0.3]
            .iter()
            .map(|&t| Scan::new(vec![1.0, 2.0, 3.0], g, t, None).unwrap())
            .collect();
        let images = [(0.0, png.as_path()), (0.2, png.as_path())];
        let path = dir.path().join("t.mcap");
        let mut bag = BagWriter::new(&path).unwrap();
        let laser = TopicSpec {
            topic: "/scan",
            frame_id: "laser",
        };
        let camera = TopicSpec {
            topic: "/camera/image_raw/compressed",
            frame_id: "camera",
        };
        let n = write_tour(
            &mut bag,
            (laser, &scans),
            (camera, &images),
            ImageEncoding::Compressed,
        )
        .unwrap();
        bag.finish().unwrap();
        assert_eq!(n, (4, 2));
        let order: Vec<(String, u64)> = BagReader::open(&path)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.channel.topic.clone(), m.log_time / 100_000_000)
            })
            .collect();
        let want = [
            ("/camera/image_raw/compressed", 0),
            ("/scan", 0),
            ("/scan", 1),
            ("/camera/image_raw/compressed", 2),
        ];
        for (got, want) in order.iter().zip(want) {
            assert_eq!((got.0.as_str(), got.1), want);
        }
        assert_eq!(order.len(), 6);
        assert_eq!(order[4].0, "/scan");
    }

    fn tiny_png() -> Vec<u8> {
        // Only the signature matters to a CompressedImage message (its bytes are the file's).
        let mut v = b"\x89PNG\r\n\x1a\n".to_vec();
        v.extend_from_slice(&[0; 16]);
        v
    }
}
