//! `make-bag`: images or scans written as a ROS 2 bag; `classify --bag`: the messages of one topic of a ROS 2 bag through the model's stream, one
//! line each (named by the bag and the message's header stamp), and with `--out` the beliefs
//! written back as a bag.

use std::path::Path;

use anyhow::Result;
use placekit::bag_run::{classify_topic, BagRunOptions};
use placekit::eval::dataset::Sequence;
use placekit::ros2::BeliefWriter;
use placekit::{note_all, Model, Progress};

use crate::args::{ClassifyCmd, MakeBagCmd};
use crate::progress::Bars;
use crate::usage::usage;

/// Classifies `--topic` of `bag`.
pub fn classify(model: &Model, c: &ClassifyCmd, bag: &Path, bars: &Bars) -> Result<()> {
    let topic = c.topic.as_deref().unwrap_or_default();
    let mut writer = crate::output::frame_writer(c.format, model.classes().clone())?;
    let beliefs = match &c.out {
        Some(p) => Some(BeliefWriter::new(p, &c.out_topic)?),
        None => None,
    };
    let options = BagRunOptions {
        lenient: c.laser.lenient,
        strict: c.strict,
    };
    let run = classify_topic(model, bag, topic, &options, beliefs, |a| -> Result<()> {
        match a.output {
            Ok(o) => writer.write(a.index, Path::new(&a.name), None, o)?,
            Err(e) => writer.write_error(a.index, &a.name, &e.to_string())?,
        }
        Ok(())
    })?;
    writer.flush()?;
    let (skipped, orphans) = &run.skipped;
    if !skipped.is_empty() {
        note_all(
            bars,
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
        bars.note(&format!(
            "{}: skipped {} damaged chunk(s) (--lenient){}",
            bag.display(),
            skipped.len(),
            if *orphans > 0 {
                format!(", and {orphans} later message(s) on channels declared only inside them")
            } else {
                String::new()
            }
        ));
    }
    if let Some(p) = &c.plot {
        placekit::eval::plot::timeline(
            p,
            model.classes().names(),
            &placekit::timeline_tracks(None, &run.outputs),
            "placekit classify (bag)",
        )?;
    }
    match run.failure {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// `make-bag`: images (files, folders, a sequence) or laser scans as one topic of a bag.
pub fn make_bag(c: MakeBagCmd, bars: &Bars) -> Result<()> {
    use placekit::ros2::sensor_bag::{self, SCAN_TOPIC};
    if let Some(t) = &c.topic {
        // Before anything is read or written.
        placekit::ros2::bag_writer::check_topic(t)?;
    }
    let mut bag = placekit::ros2::BagWriter::with_chunk_size(&c.out, c.chunk_size)?;
    let count = if !c.laser.laser_log.is_empty() {
        if !c.inputs.is_empty() || c.sequence.is_some() {
            return Err(usage("make-bag takes images or --laser-log, not both"));
        }
        let set = c.laser.read(bars)?;
        let topic = c.topic.as_deref().unwrap_or(SCAN_TOPIC);
        sensor_bag::write_scans(&mut bag, topic, &c.frame_id, &set.scans)?
    } else {
        let seq = match (&c.sequence, c.inputs.is_empty()) {
            (Some(s), true) => placekit::eval::dataset::Sequence::read(s)?,
            (None, false) => Sequence::of_images(&c.inputs)?,
            _ => {
                return Err(usage(
                    "make-bag takes image files/folders, --sequence FILE or --laser-log FILE (one of them)",
                ))
            }
        };
        let encoding = c.encoding;
        let topic = c.topic.as_deref().unwrap_or(encoding.default_topic());
        let images = seq.frames.iter().filter_map(|f| f.path.as_deref());
        sensor_bag::write_images(
            &mut bag,
            topic,
            &c.frame_id,
            images,
            (c.start, c.rate),
            encoding,
        )?
    };
    if count == 0 {
        return Err(usage("nothing to write: no images or scans"));
    }
    bag.finish()?;
    outln!("wrote {count} message(s) to {}", c.out.display());
    Ok(())
}
