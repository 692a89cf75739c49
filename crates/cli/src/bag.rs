//! `make-bag`: images or scans written as a ROS 2 bag; `classify --bag`: the messages of one topic of a ROS 2 bag through the model's stream, one
//! line each (named by the bag and the message's header stamp), and with `--out` the beliefs
//! written back as a bag.

use std::path::{Path, PathBuf};

use anyhow::Result;
use placekit::ros2::{BeliefWriter, PlaceBelief, TopicReader};
use placekit::{Model, Sense};

use crate::args::{BagEncoding, ClassifyCmd, MakeBagCmd};
use crate::inputs::{frames_from_inputs, read_scans};
use crate::output::tracks;
use crate::output::FrameWriter;
use crate::usage::usage;

/// Classifies `--topic` of `bag`.
pub fn classify(model: &Model, c: &ClassifyCmd, bag: &Path) -> Result<()> {
    let topic = c.topic.as_deref().unwrap_or_default();
    let classes = model.classes().clone();
    let mut writer = FrameWriter::stdout(c.format, classes.clone())?;
    let mut beliefs = match &c.out {
        Some(p) => Some(BeliefWriter::new(p, &c.out_topic)?),
        None => None,
    };
    let mut stream = model.stream()?;
    let mut outputs = Vec::new();
    let camera = model.descriptor().sense() == Sense::Camera;
    let mut failure = None;
    let loader = model.image_loader().clone();
    let mut reader = if c.laser.lenient {
        TopicReader::open_lenient(bag, topic, loader)?
    } else {
        TopicReader::open(bag, topic, loader)?
    };
    for (i, m) in reader.by_ref().enumerate() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        // The topic's schema says what every message is: a topic of the other sense is one
        // wrong argument (exit 2), not an error per message with exit 0 (issue 29).
        let is_image = m.kind != placekit::ros2::SensorType::LaserScan;
        if is_image != camera {
            failure = Some(placekit::core::Error::param(
                "topic",
                format!(
                    "{}: {topic} carries {} ({}), the model reads {}",
                    bag.display(),
                    if is_image { "images" } else { "laser scans" },
                    m.kind.name(),
                    if camera { "images" } else { "laser scans" }
                ),
            ));
            break;
        }
        let answer = m
            .frame
            .and_then(|f| Ok((stream.push_sensor(&f)?, f.header)));
        match answer {
            Ok((o, header)) => {
                let name = PathBuf::from(format!("{}#t={}", bag.display(), header.stamp.text()));
                writer.write(i, &name, None, &o)?;
                if let Some(b) = &mut beliefs {
                    b.write(
                        m.log_time,
                        &PlaceBelief {
                            header,
                            classes: classes.names().to_vec(),
                            frame_posterior: o.posterior(),
                            posterior: o.filtered_posterior(),
                            predicted: classes.name(o.predicted).to_string(),
                            filtered: classes.name(o.filtered).to_string(),
                        },
                    )?;
                }
                outputs.push(o);
            }
            Err(e) if c.strict => {
                failure = Some(e);
                break;
            }
            Err(e) => {
                writer.write_error(i, &format!("{}#{}", bag.display(), m.index), &e.to_string())?
            }
        }
    }
    writer.flush()?;
    let (skipped, orphans) = reader.skipped();
    if !skipped.is_empty() {
        crate::output::print_notes(
            skipped.iter().map(|s| {
                format!(
                    "{}: skipped damaged chunk {} (after message {}): {}",
                    bag.display(),
                    s.chunk,
                    s.after_messages,
                    s.message
                )
            }),
            " skipped chunks",
        );
        errln!(
            "placekit: {}: skipped {} damaged chunk(s) (--lenient){}",
            bag.display(),
            skipped.len(),
            if orphans > 0 {
                format!(", and {orphans} later message(s) on channels declared only inside them")
            } else {
                String::new()
            }
        );
    }
    // What was classified is kept, even when the bag ends in damage.
    if let Some(b) = beliefs {
        b.finish()?;
    }
    if let Some(p) = &c.plot {
        placekit::eval::plot::timeline(
            p,
            model.classes().names(),
            &tracks(None, &outputs),
            "placekit classify (bag)",
        )?;
    }
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// `make-bag`: images (files, folders, a sequence) or laser scans as one topic of a bag.
pub fn make_bag(c: MakeBagCmd) -> Result<()> {
    use placekit::ros2::messages::{encode_compressed_image, encode_image, encode_laser_scan};
    use placekit::ros2::{BagWriter, Header, SensorType, Stamp};

    // Stamps in whole nanoseconds: seconds since 1970 do not keep nanoseconds in an f64.
    let stamp_ns = |t: f64| -> u64 {
        let sec = t.floor();
        (sec.max(0.0) as u64) * 1_000_000_000 + ((t - sec) * 1e9).round() as u64
    };
    let header = |ns: u64| Header {
        stamp: Stamp {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        },
        frame_id: c.frame_id.clone(),
    };
    if let Some(t) = &c.topic {
        // Before anything is read or written.
        placekit::ros2::bag_writer::check_topic(t)?;
    }
    let mut bag = BagWriter::with_chunk_size(&c.out, c.chunk_size)?;
    let mut count = 0;
    if !c.laser.laser_log.is_empty() {
        if !c.inputs.is_empty() || c.sequence.is_some() {
            return Err(usage("make-bag takes images or --laser-log, not both"));
        }
        let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
        let kind = SensorType::LaserScan;
        let topic = c.topic.clone().unwrap_or_else(|| "/scan".into());
        let channel = bag.add_topic(&topic, kind.name(), &kind.definition())?;
        for s in &set.scans {
            let h = header(stamp_ns(s.timestamp));
            bag.write(channel, h.stamp.nanoseconds(), &encode_laser_scan(&h, s))?;
            count += 1;
        }
    } else {
        if !(c.rate.is_finite() && c.rate > 0.0) {
            return Err(usage(format!("--rate {}: frames per second > 0", c.rate)));
        }
        let seq = match (&c.sequence, c.inputs.is_empty()) {
            (Some(s), true) => placekit::eval::dataset::Sequence::read(s)?,
            (None, false) => frames_from_inputs(&c.inputs)?,
            _ => {
                return Err(usage(
                    "make-bag takes image files/folders, --sequence FILE or --laser-log FILE (one of them)",
                ))
            }
        };
        if !(c.start.is_finite() && (0.0..2_147_483_647.0).contains(&c.start)) {
            return Err(usage(format!("--start {}: seconds since 1970", c.start)));
        }
        let start = stamp_ns(c.start);
        let compressed = c.encoding == BagEncoding::Compressed;
        let kind = if compressed {
            SensorType::CompressedImage
        } else {
            SensorType::Image
        };
        let topic = c.topic.clone().unwrap_or_else(|| {
            if compressed {
                "/camera/image_raw/compressed".into()
            } else {
                "/camera/image_raw".into()
            }
        });
        let channel = bag.add_topic(&topic, kind.name(), &kind.definition())?;
        let loader = placekit::vision::decode::ImageLoader::default();
        for (i, f) in seq.frames.iter().enumerate() {
            let Some(path) = f.path.as_deref() else {
                continue;
            };
            let h = header(start + (i as f64 * 1e9 / c.rate).round() as u64);
            let message = match c.encoding {
                BagEncoding::Compressed => {
                    let bytes =
                        std::fs::read(path).map_err(|e| placekit::core::Error::io(path, e))?;
                    let format = if bytes.starts_with(&[0xff, 0xd8]) {
                        "jpeg"
                    } else if bytes.starts_with(b"\x89PNG") {
                        "png"
                    } else {
                        return Err(anyhow::anyhow!(
                            "{}: not a JPEG or PNG file (a CompressedImage holds one); use --encoding rgb8",
                            path.display()
                        ));
                    };
                    encode_compressed_image(&h, format, &bytes)
                }
                BagEncoding::Mono8 => {
                    let g = loader.load_gray(path)?;
                    let (w, hh) = (g.width() as u32, g.height() as u32);
                    encode_image(&h, "mono8", (w, hh, w), g.as_slice())
                }
                BagEncoding::Rgb8 | BagEncoding::Bgr8 => {
                    let rgb = loader.load_rgb(path)?;
                    let (w, hh) = (rgb.width() as u32, rgb.height() as u32);
                    if c.encoding == BagEncoding::Rgb8 {
                        encode_image(&h, "rgb8", (w, hh, 3 * w), rgb.as_slice())
                    } else {
                        let bgr: Vec<u8> = rgb
                            .as_slice()
                            .chunks_exact(3)
                            .flat_map(|p| [p[2], p[1], p[0]])
                            .collect();
                        encode_image(&h, "bgr8", (w, hh, 3 * w), &bgr)
                    }
                }
            };
            bag.write(channel, h.stamp.nanoseconds(), &message)?;
            count += 1;
        }
    }
    if count == 0 {
        return Err(usage("nothing to write: no images or scans"));
    }
    bag.finish()?;
    outln!("wrote {count} message(s) to {}", c.out.display());
    Ok(())
}
