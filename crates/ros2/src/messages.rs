//! The ROS 2 messages placekit reads and writes, decoded from CDR ([`crate::cdr`]):
//! `sensor_msgs/msg/Image` (encodings mono8, rgb8, bgr8; 8UC1 and 8UC3 as mono8 and bgr8,
//! OpenCV's meaning), `sensor_msgs/msg/CompressedImage` (JPEG or PNG bytes, whatever the
//! format string says) and `sensor_msgs/msg/LaserScan`, and the message definitions
//! (`ros2msg` text, dependencies appended as rosbag2 stores them) a bag's schemas carry.

use std::path::Path;

use placekit_laser::{Scan, ScanGeometry};
use placekit_vision::decode::{Decoded, ImageLoader, PixelLayout};

use crate::cdr::{CdrError, CdrReader, CdrWriter};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stamp {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds (0..1e9).
    pub nanosec: u32,
}

impl Stamp {
    /// The time in seconds.
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// The time in nanoseconds (MCAP's log time), 0 before 1970.
    pub fn nanoseconds(&self) -> u64 {
        (self.sec.max(0) as u64) * 1_000_000_000 + self.nanosec as u64
    }

    /// `sec.nanosec` with nine digits, exact.
    pub fn text(&self) -> String {
        format!("{}.{:09}", self.sec, self.nanosec)
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Stamp,
    /// The sensor's frame.
    pub frame_id: String,
}

fn header(r: &mut CdrReader<'_>) -> Result<Header, CdrError> {
    Ok(Header {
        stamp: Stamp {
            sec: r.i32("header.stamp.sec")?,
            nanosec: r.u32("header.stamp.nanosec")?,
        },
        frame_id: r.string("header.frame_id")?.to_string(),
    })
}

fn write_header(w: &mut CdrWriter, h: &Header) {
    w.i32(h.stamp.sec).u32(h.stamp.nanosec).string(&h.frame_id);
}

/// The message types placekit reads, by their ROS 2 names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorType {
    /// `sensor_msgs/msg/Image`.
    Image,
    /// `sensor_msgs/msg/CompressedImage`.
    CompressedImage,
    /// `sensor_msgs/msg/LaserScan`.
    LaserScan,
}

impl SensorType {
    /// The type of a schema name (`sensor_msgs/msg/Image`, or ROS 1's `sensor_msgs/Image`).
    pub fn from_schema(name: &str) -> Option<SensorType> {
        match name.replace("/msg/", "/").as_str() {
            "sensor_msgs/Image" => Some(SensorType::Image),
            "sensor_msgs/CompressedImage" => Some(SensorType::CompressedImage),
            "sensor_msgs/LaserScan" => Some(SensorType::LaserScan),
            _ => None,
        }
    }

    /// The ROS 2 name.
    pub fn name(self) -> &'static str {
        match self {
            SensorType::Image => "sensor_msgs/msg/Image",
            SensorType::CompressedImage => "sensor_msgs/msg/CompressedImage",
            SensorType::LaserScan => "sensor_msgs/msg/LaserScan",
        }
    }

    /// The message definition, dependencies appended (a bag schema's `ros2msg` data).
    pub fn definition(self) -> String {
        let main = match self {
            SensorType::Image => IMAGE_MSG,
            SensorType::CompressedImage => COMPRESSED_IMAGE_MSG,
            SensorType::LaserScan => LASER_SCAN_MSG,
        };
        with_dependencies(main)
    }
}

/// `main` followed by the Header and Time definitions it uses, rosbag2's layout.
pub(crate) fn with_dependencies(main: &str) -> String {
    let sep = "=".repeat(80);
    format!("{main}\n{sep}\nMSG: std_msgs/Header\n{HEADER_MSG}\n{sep}\nMSG: builtin_interfaces/Time\n{TIME_MSG}\n")
}

const TIME_MSG: &str = "int32 sec\nuint32 nanosec";
const HEADER_MSG: &str = "builtin_interfaces/Time stamp\nstring frame_id";
const IMAGE_MSG: &str = "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data";
const COMPRESSED_IMAGE_MSG: &str = "std_msgs/Header header\nstring format\nuint8[] data";
const LASER_SCAN_MSG: &str = "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities";

/// A decoded sensor message: an image or a scan, with its header.
#[derive(Clone, Debug)]
pub struct SensorFrame {
    /// The message's header.
    pub header: Header,
    /// What it holds.
    pub data: SensorData,
}

/// The content of a [`SensorFrame`].
#[derive(Clone, Debug)]
pub enum SensorData {
    /// A camera image (decoded, grey or colour).
    Image(Decoded),
    /// A laser scan (its timestamp the header's).
    Scan(Scan),
}

/// Decodes one CDR message of type `kind`; images through `loader` (its pixel limit and
/// resize width); `name` names the message in image errors.
pub fn decode(
    kind: SensorType,
    message: &[u8],
    loader: &ImageLoader,
    name: &Path,
) -> Result<SensorFrame, String> {
    let mut r = CdrReader::new(message)?;
    let header = header(&mut r)?;
    let data = match kind {
        SensorType::Image => {
            let height = r.u32("height")?;
            let width = r.u32("width")?;
            let encoding = r.string("encoding")?;
            let _big_endian = r.u8("is_bigendian")?;
            let step = r.u32("step")? as usize;
            let data = r.bytes("data")?;
            let layout = match encoding {
                "mono8" | "8UC1" => PixelLayout::Mono8,
                "rgb8" => PixelLayout::Rgb8,
                "bgr8" | "8UC3" => PixelLayout::Bgr8,
                other => {
                    return Err(format!(
                        "image encoding `{other}` is not one placekit reads (mono8, rgb8, bgr8)"
                    ))
                }
            };
            SensorData::Image(
                loader
                    .from_pixels(layout, (width, height, step), data, name)
                    .map_err(|e| e.to_string())?,
            )
        }
        SensorType::CompressedImage => {
            let format = r.string("format")?.to_string();
            let data = r.bytes("data")?;
            SensorData::Image(loader.decode_bytes(data, name).map_err(|e| {
                format!("compressed image (format `{format}`, JPEG or PNG expected): {e}")
            })?)
        }
        SensorType::LaserScan => SensorData::Scan(laser_scan(&mut r, &header)?),
    };
    Ok(SensorFrame { header, data })
}

/// The scan of a `LaserScan` body (after its header). Ranges follow REP 117: NaN (an invalid
/// reading), +inf and anything above `range_max` are no-returns; -inf and anything below
/// `range_min` (too close to measure) read as `range_min`.
fn laser_scan(r: &mut CdrReader<'_>, header: &Header) -> Result<Scan, String> {
    let angle_min = r.f32("angle_min")?;
    let _angle_max = r.f32("angle_max")?;
    let angle_increment = r.f32("angle_increment")?;
    let _time_increment = r.f32("time_increment")?;
    let _scan_time = r.f32("scan_time")?;
    let range_min = r.f32("range_min")?;
    let range_max = r.f32("range_max")?;
    let ranges = r.f32_seq("ranges")?;
    let _intensities = r.f32_seq("intensities")?;
    if !(range_max.is_finite() && range_max > 0.0) {
        return Err(format!("range_max {range_max}: not a positive distance"));
    }
    if range_min > range_max {
        // Every range would be both too close and too far: a damaged or misconfigured driver
        // (issue 29), not a scan to read as all no-returns.
        return Err(format!(
            "range_min {range_min} is above range_max {range_max}"
        ));
    }
    let floor = if range_min.is_finite() {
        range_min.max(0.0)
    } else {
        0.0
    };
    let ranges = ranges
        .into_iter()
        .map(|x| {
            if x.is_nan() || x > range_max {
                f32::INFINITY
            } else if x < floor {
                floor
            } else {
                x
            }
        })
        .collect::<Vec<f32>>();
    let geometry = ScanGeometry {
        beams: ranges.len(),
        start_angle: angle_min,
        angle_step: angle_increment,
        max_range: range_max,
    };
    Scan::new(ranges, geometry, header.stamp.seconds(), None).map_err(|e| e.to_string())
}

/// An `Image` message (for tests and tools that make bags).
pub fn encode_image(
    header: &Header,
    encoding: &str,
    (width, height, step): (u32, u32, u32),
    data: &[u8],
) -> Vec<u8> {
    let mut w = CdrWriter::new();
    write_header(&mut w, header);
    w.u32(height)
        .u32(width)
        .string(encoding)
        .u8(0)
        .u32(step)
        .bytes(data);
    w.finish()
}

/// A `CompressedImage` message.
pub fn encode_compressed_image(header: &Header, format: &str, data: &[u8]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    write_header(&mut w, header);
    w.string(format).bytes(data);
    w.finish()
}

/// A `LaserScan` message of `scan` (no-returns as +inf, no intensities).
pub fn encode_laser_scan(header: &Header, scan: &Scan) -> Vec<u8> {
    let g = scan.geometry();
    let mut w = CdrWriter::new();
    write_header(&mut w, header);
    w.f32(g.start_angle)
        .f32(g.start_angle + g.span())
        .f32(g.angle_step)
        .f32(0.0)
        .f32(0.0)
        .f32(0.0)
        .f32(g.max_range)
        .f32_seq(scan.ranges())
        .f32_seq(&[]);
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h() -> Header {
        Header {
            stamp: Stamp {
                sec: 1_700_000_000,
                nanosec: 5,
            },
            frame_id: "camera".into(),
        }
    }

    #[test]
    fn images_of_every_encoding_decode_to_the_same_pixels() {
        let loader = ImageLoader::default();
        let name = Path::new("bag#0");
        let rgb = [10u8, 20, 30, 40, 50, 60];
        let bgr = [30u8, 20, 10, 60, 50, 40];
        let a = decode(
            SensorType::Image,
            &encode_image(&h(), "rgb8", (2, 1, 6), &rgb),
            &loader,
            name,
        )
        .unwrap();
        let b = decode(
            SensorType::Image,
            &encode_image(&h(), "bgr8", (2, 1, 6), &bgr),
            &loader,
            name,
        )
        .unwrap();
        let (SensorData::Image(a), SensorData::Image(b)) = (a.data, b.data) else {
            panic!("images")
        };
        assert_eq!(a.rgb().unwrap().as_slice(), &rgb);
        assert_eq!(b.rgb().unwrap().as_slice(), &rgb);
        let m = decode(
            SensorType::Image,
            &encode_image(&h(), "mono8", (3, 1, 3), &[1, 2, 3]),
            &loader,
            name,
        )
        .unwrap();
        assert_eq!(m.header, h());
        let e = decode(
            SensorType::Image,
            &encode_image(&h(), "16UC1", (1, 1, 2), &[0, 0]),
            &loader,
            name,
        )
        .unwrap_err();
        assert!(e.contains("`16UC1`"), "{e}");
        let e = decode(
            SensorType::CompressedImage,
            &encode_compressed_image(&h(), "jpeg", b"not a jpeg"),
            &loader,
            name,
        )
        .unwrap_err();
        assert!(e.contains("format `jpeg`"), "{e}");
    }

    #[test]
    fn scans_round_trip_and_follow_rep_117() {
        let g = ScanGeometry {
            beams: 4,
            start_angle: -1.5,
            angle_step: 1.0,
            max_range: 10.0,
        };
        let scan = Scan::new(vec![1.0, 2.5, f32::INFINITY, 9.0], g, 0.0, None).unwrap();
        let m = encode_laser_scan(&h(), &scan);
        let f = decode(
            SensorType::LaserScan,
            &m,
            &ImageLoader::default(),
            Path::new("x"),
        )
        .unwrap();
        let SensorData::Scan(s) = f.data else {
            panic!("a scan")
        };
        assert_eq!(s.ranges(), scan.ranges());
        assert!(s.geometry().matches(&g));
        assert_eq!(s.timestamp, h().stamp.seconds());
        // A LaserScan of angles 0..3 by 1 with these range limits and ranges.
        let scan_message = |range_min: f32, range_max: f32, ranges: &[f32]| {
            let mut w = CdrWriter::new();
            write_header(&mut w, &h());
            w.f32(0.0)
                .f32(3.0)
                .f32(1.0)
                .f32(0.0)
                .f32(0.0)
                .f32(range_min)
                .f32(range_max)
                .f32_seq(ranges)
                .f32_seq(&[]);
            decode(
                SensorType::LaserScan,
                &w.finish(),
                &ImageLoader::default(),
                Path::new("x"),
            )
        };
        // NaN and above range_max: no-return; -inf and below range_min: range_min.
        let f = scan_message(0.5, 10.0, &[f32::NAN, 11.0, f32::NEG_INFINITY, 0.1]).unwrap();
        let SensorData::Scan(s) = f.data else {
            panic!("a scan")
        };
        assert_eq!(s.ranges(), &[f32::INFINITY, f32::INFINITY, 0.5, 0.5]);
        // A message cut short.
        let e = decode(
            SensorType::LaserScan,
            &m[..m.len() - 6],
            &ImageLoader::default(),
            Path::new("x"),
        )
        .unwrap_err();
        assert!(e.contains("ranges") || e.contains("intensities"), "{e}");
        // range_min above range_max: the message's error, not a scan of no-returns.
        let e = scan_message(12.0, 10.0, &[1.0, 2.0, 3.0, 4.0]).unwrap_err();
        assert!(e.contains("range_min 12 is above range_max 10"), "{e}");
    }

    #[test]
    fn schema_names_and_definitions() {
        assert_eq!(
            SensorType::from_schema("sensor_msgs/msg/Image"),
            Some(SensorType::Image)
        );
        assert_eq!(
            SensorType::from_schema("sensor_msgs/LaserScan"),
            Some(SensorType::LaserScan)
        );
        assert_eq!(SensorType::from_schema("std_msgs/msg/String"), None);
        let d = SensorType::LaserScan.definition();
        assert!(d.starts_with("std_msgs/Header header\nfloat32 angle_min"));
        assert!(
            d.contains("MSG: std_msgs/Header\n")
                && d.contains("MSG: builtin_interfaces/Time\nint32 sec")
        );
    }
}
