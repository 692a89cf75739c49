//! A model run over one topic of a recorded ROS 2 bag: every message decoded, through the
//! model's [`Stream`](crate::Stream) (its evidence and the temporal integrator's belief), each
//! answer handed to the caller and, optionally, written back as a `placekit_msgs/PlaceBelief`
//! topic stamped like the classified message. Or several models fused
//! ([`classify_fused`]): one topic per model (a camera's and a laser's), their messages in the
//! bag's order through one [`FusedStream`], each at its header stamp. The topic's schema must match the model's sense;
//! a message that does not decode is the caller's to report or (`strict`) the end of the run;
//! what was classified before a failure is kept (the belief bag is finished either way).

use std::path::Path;

use placekit_core::{ClassSet, Error, Result};
use placekit_ros2::bag_reader::SkippedChunk;
use placekit_ros2::{BeliefWriter, Header, PlaceBelief, SensorFrame, SensorType, TopicReader};

use crate::describe::Sense;
use crate::fusion::FusedStream;
use crate::pipeline::Model;
use crate::stream::FrameOutput;

/// How a bag's topic is read.
#[derive(Clone, Debug, Default)]
pub struct BagRunOptions {
    /// Skip damaged chunks (the messages of every complete chunk are classified).
    pub lenient: bool,
    /// A message that does not decode or classify ends the run (by default it is reported
    /// and skipped).
    pub strict: bool,
    /// Keep every answer in [`BagRun::outputs`] (for a timeline plot). By default the run
    /// hands each answer to its visitor and keeps none: memory stays flat however long the
    /// bag (issue 27).
    pub keep_outputs: bool,
}

/// One message's answer, as handed to the caller.
pub struct BagAnswer<'a> {
    /// Its position among the messages classified (from 0).
    pub index: usize,
    /// Which topic it came from (0 with one).
    pub topic: usize,
    /// `BAG#t=STAMP` (the message's header stamp) for an answer, `BAG#INDEX` (its place in
    /// the bag) for a message that failed.
    pub name: String,
    /// The answer, or why there is none.
    pub output: std::result::Result<&'a FrameOutput, &'a Error>,
}

/// What a run leaves once the topic is read.
#[derive(Debug)]
pub struct BagRun {
    /// How many messages were classified.
    pub classified: usize,
    /// Every answer, in message order, with [`BagRunOptions::keep_outputs`] (empty without).
    pub outputs: Vec<FrameOutput>,
    /// The damaged chunks skipped (`lenient`), and the later messages lost with them.
    pub skipped: (Vec<SkippedChunk>, usize),
    /// What ended the run early: a damaged bag, a topic of the other sense, or (`strict`) a
    /// message that failed.
    pub failure: Option<Error>,
}

/// The belief message for one answer over `classes`.
pub fn place_belief(classes: &ClassSet, header: Header, o: &FrameOutput) -> PlaceBelief {
    PlaceBelief {
        header,
        classes: classes.names().to_vec(),
        frame_posterior: o.posterior(),
        posterior: o.filtered_posterior(),
        predicted: classes.name(o.predicted).to_string(),
        filtered: classes.name(o.filtered).to_string(),
    }
}

/// Runs `model` over `topic` of `bag`, calling `visit` with every message's answer, and
/// writing the beliefs to `beliefs` when given. An error of `visit` (its output failing)
/// ends the run at once.
pub fn classify_topic<E: From<Error>>(
    model: &Model,
    bag: &Path,
    topic: &str,
    options: &BagRunOptions,
    beliefs: Option<BeliefWriter>,
    visit: impl FnMut(BagAnswer) -> std::result::Result<(), E>,
) -> std::result::Result<BagRun, E> {
    let mut stream = model.stream()?;
    let reader =
        TopicReader::open_topics(bag, &[topic], model.image_loader().clone(), options.lenient)?;
    let senses = [model.descriptor().sense()];
    run_topics(
        reader,
        (bag, &[topic], &senses),
        options,
        (model.classes(), beliefs),
        |_, f| stream.push_sensor(f),
        visit,
    )
}

/// Runs the fused `stream` over `bag`: `topics[k]` carries model `k`'s frames, every message
/// of them in the bag's order at its header stamp; `visit` gets each fused answer (over the
/// fused classes), the beliefs written to `beliefs` when given.
pub fn classify_fused<E: From<Error>>(
    stream: &mut FusedStream,
    bag: &Path,
    topics: &[&str],
    options: &BagRunOptions,
    beliefs: Option<BeliefWriter>,
    visit: impl FnMut(BagAnswer) -> std::result::Result<(), E>,
) -> std::result::Result<BagRun, E> {
    if topics.len() != stream.models() {
        return Err(Error::usage(format!(
            "{} topic(s) for a fusion of {} models: give one --topic per model, in order",
            topics.len(),
            stream.models()
        ))
        .into());
    }
    let senses: Vec<Sense> = (0..topics.len()).filter_map(|k| stream.sense(k)).collect();
    let reader = TopicReader::open_topics(bag, topics, stream.image_loader(), options.lenient)?;
    let classes = stream.classes().clone();
    run_topics(
        reader,
        (bag, topics, &senses),
        options,
        (&classes, beliefs),
        |k, f| stream.push_frame(k, f.header.stamp.seconds(), frame_of(f)),
        visit,
    )
}

fn frame_of(f: &SensorFrame) -> crate::describe::Frame<'_> {
    match &f.data {
        placekit_ros2::SensorData::Image(d) => crate::describe::Frame::Decoded(d),
        placekit_ros2::SensorData::Scan(s) => crate::describe::Frame::Scan(s),
    }
}

/// The loop of both runs: every message of the reader's topics through `push`, each topic's
/// schema checked against the sense of the model reading it.
fn run_topics<E: From<Error>>(
    mut reader: TopicReader,
    (bag, topics, senses): (&Path, &[&str], &[Sense]),
    options: &BagRunOptions,
    (classes, mut beliefs): (&ClassSet, Option<BeliefWriter>),
    mut push: impl FnMut(usize, &SensorFrame) -> Result<FrameOutput>,
    mut visit: impl FnMut(BagAnswer) -> std::result::Result<(), E>,
) -> std::result::Result<BagRun, E> {
    let mut outputs = Vec::new();
    let mut classified = 0;
    let mut failure = None;
    for (index, m) in reader.by_ref().enumerate() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        // The topic's schema says what every message is: a topic of the other sense is one
        // wrong argument (exit 2), not an error per message with exit 0 (issue 29).
        let is_image = m.kind != SensorType::LaserScan;
        let camera = senses[m.topic] == Sense::Camera;
        if is_image != camera {
            let what = |image: bool| if image { "images" } else { "laser scans" };
            failure = Some(Error::param(
                "topic",
                format!(
                    "{}: {} carries {} ({}), the model reads {}",
                    bag.display(),
                    topics[m.topic],
                    what(is_image),
                    m.kind.name(),
                    what(camera)
                ),
            ));
            break;
        }
        let answer: Result<(FrameOutput, Header)> =
            m.frame.and_then(|f| Ok((push(m.topic, &f)?, f.header)));
        match answer {
            Ok((o, header)) => {
                let name = format!("{}#t={}", bag.display(), header.stamp.text());
                visit(BagAnswer {
                    index,
                    topic: m.topic,
                    name,
                    output: Ok(&o),
                })?;
                if let Some(b) = &mut beliefs {
                    b.write(m.log_time, &place_belief(classes, header, &o))?;
                }
                classified += 1;
                if options.keep_outputs {
                    outputs.push(o);
                }
            }
            Err(e) if options.strict => {
                failure = Some(e);
                break;
            }
            Err(e) => visit(BagAnswer {
                index,
                topic: m.topic,
                name: format!("{}#{}", bag.display(), m.index),
                output: Err(&e),
            })?,
        }
    }
    // What was classified is kept, even when the bag ends in damage.
    if let Some(b) = beliefs {
        b.finish()?;
    }
    let (skipped, orphans) = reader.skipped();
    Ok(BagRun {
        classified,
        outputs,
        skipped: (skipped.to_vec(), orphans),
        failure,
    })
}
