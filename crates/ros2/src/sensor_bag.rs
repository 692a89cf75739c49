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

/// One image file as the message of `encoding`.
pub fn image_message(
    loader: &ImageLoader,
    path: &Path,
    header: &Header,
    encoding: ImageEncoding,
) -> Result<Vec<u8>> {
    Ok(match encoding {
        ImageEncoding::Compressed => {
            let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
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
}
