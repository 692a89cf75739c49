//! `make-bag`: images or scans written as a ROS 2 bag; `classify --bag`: the messages of one topic of a ROS 2 bag through the model's stream, one
//! line each (named by the bag and the message's header stamp), and with `--out` the beliefs
//! written back as a bag.

use std::path::Path;

use anyhow::Result;
use placekit::bag_run::{classify_fused, classify_topic, BagRun, BagRunOptions};
use placekit::eval::dataset::Sequence;
use placekit::ros2::BeliefWriter;
use placekit::{note_all, Model, Progress};

use crate::args::{ClassifyCmd, MakeBagCmd};
use crate::progress::Bars;
use crate::usage::usage;

/// The belief bag `--out` asks for, and how the bag is read.
fn run_options(c: &ClassifyCmd) -> Result<(Option<BeliefWriter>, BagRunOptions)> {
    let beliefs = match &c.out {
        Some(p) => Some(BeliefWriter::new(p, &c.out_topic)?),
        None => None,
    };
    let options = BagRunOptions {
        lenient: c.laser.lenient,
        strict: c.strict,
        keep_outputs: c.plot.is_some(),
    };
    Ok((beliefs, options))
}

/// Classifies `--topic` of `bag`.
pub fn classify(model: &Model, c: &ClassifyCmd, bag: &Path, bars: &Bars) -> Result<()> {
    let topic = match c.topic.as_slice() {
        [t] => t.as_str(),
        _ => return Err(usage("classify --bag with one model takes one --topic")),
    };
    let mut writer = crate::output::frame_writer(c.format, model.classes().clone())?;
    let (beliefs, options) = run_options(c)?;
    let run = classify_topic(model, bag, topic, &options, beliefs, |a| -> Result<()> {
        match a.output {
            Ok(o) => writer.write(a.index, Path::new(&a.name), None, o)?,
            Err(e) => writer.write_error(a.index, &a.name, &e.to_string())?,
        }
        Ok(())
    })?;
    writer.flush()?;
    finish(run, model.classes().names(), c, bag, bars)
}

/// `classify --model A --model B --bag X --topic TA --topic TB` (or `--fusion F`): the
/// models fused over the bag's topics, one line per message over the fused classes.
pub fn classify_fused_bag(c: &ClassifyCmd, bag: &Path, bars: &Bars) -> Result<()> {
    use placekit::fusion::{FusedStream, FusionConfig};
    let config = FusionConfig::of_flags(c.fusion.as_deref(), &c.model, &c.class_map)?;
    let mut stream = FusedStream::from_config(&config)?;
    let classes = stream.classes().clone();
    let mut writer = crate::output::frame_writer(c.format, classes.clone())?;
    let (beliefs, options) = run_options(c)?;
    let topics: Vec<&str> = c.topic.iter().map(String::as_str).collect();
    let run = classify_fused(
        &mut stream,
        bag,
        &topics,
        &options,
        beliefs,
        |a| -> Result<()> {
            match a.output {
                Ok(o) => writer.write(a.index, Path::new(&a.name), None, o)?,
                Err(e) => writer.write_error(a.index, &a.name, &e.to_string())?,
            }
            Ok(())
        },
    )?;
    writer.flush()?;
    finish(run, classes.names(), c, bag, bars)
}

/// What both bag runs say once the bag is read: the chunks skipped, the timeline drawn, the
/// failure that ended the run.
fn finish(run: BagRun, classes: &[String], c: &ClassifyCmd, bag: &Path, bars: &Bars) -> Result<()> {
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
            classes,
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
    let count = if let (false, Some(s)) = (c.laser.laser_log.is_empty(), &c.sequence) {
        if !c.inputs.is_empty() {
            return Err(usage(
                "make-bag takes image files/folders or a multi-modal --sequence with --laser-log, not both",
            ));
        }
        let set = c.laser.read(bars)?;
        let seq = placekit::eval::dataset::Sequence::read(s)?;
        let images = seq
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| match (f.time, f.path.as_deref()) {
                (Some(t), Some(p)) => Ok((t, p)),
                _ => Err(usage(format!(
                    "{}: frame {} has no time stamp (a multi-modal bag needs the time column of make-tour --laser-tour)",
                    s.display(),
                    i + 1
                ))),
            })
            .collect::<Result<Vec<_>>>()?;
        let encoding = c.encoding;
        let camera = sensor_bag::TopicSpec {
            topic: c.topic.as_deref().unwrap_or(encoding.default_topic()),
            frame_id: "camera",
        };
        let laser = sensor_bag::TopicSpec {
            topic: &c.scan_topic,
            frame_id: "laser",
        };
        let (scans, frames) =
            sensor_bag::write_tour(&mut bag, (laser, &set.scans), (camera, &images), encoding)?;
        scans + frames
    } else if !c.laser.laser_log.is_empty() {
        if !c.inputs.is_empty() {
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
