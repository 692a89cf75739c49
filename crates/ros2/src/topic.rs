//! The sensor messages of one topic of a bag (or of several, in file order: a multi-modal
//! run's camera and laser), decoded: what a classifier of a recorded run reads. A damaged bag, or a topic whose type placekit does not read, ends the stream with an
//! error; one message that does not decode (an unknown pixel encoding, a damaged JPEG) is an
//! error for that message only, so that a caller can go on past it.

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};
use placekit_vision::decode::ImageLoader;

use crate::bag_reader::BagReader;
use crate::messages::{decode, SensorFrame, SensorType};

/// One message of the topic.
#[derive(Debug)]
pub struct TopicMessage {
    /// Position in the bag (all topics counted from 0).
    pub index: usize,
    /// When it was recorded (nanoseconds).
    pub log_time: u64,
    /// Which of the reader's topics it is on (0 with one topic).
    pub topic: usize,
    /// What the topic carries (from its schema, known even when the message does not decode).
    pub kind: SensorType,
    /// The decoded message, or why it does not decode.
    pub frame: Result<SensorFrame>,
}

/// The messages of one topic (or several) of a bag, in file order.
pub struct TopicReader {
    bag: BagReader<std::fs::File>,
    path: PathBuf,
    topics: Vec<String>,
    loader: ImageLoader,
    seen: Vec<usize>,
    done: bool,
}

impl TopicReader {
    /// The messages of `topic` in the bag at `path`; images decoded by `loader`.
    pub fn open(path: &Path, topic: &str, loader: ImageLoader) -> Result<Self> {
        Self::with_bag(BagReader::open(path)?, path, &[topic], loader)
    }

    /// The messages of every topic of `topics` in the bag at `path`, in file order (each
    /// message says which); with `lenient`, the bag's damaged chunks are skipped.
    pub fn open_topics(
        path: &Path,
        topics: &[&str],
        loader: ImageLoader,
        lenient: bool,
    ) -> Result<Self> {
        let bag = BagReader::open(path)?;
        let bag = if lenient { bag.lenient() } else { bag };
        Self::with_bag(bag, path, topics, loader)
    }

    /// [`TopicReader::open`] that skips the bag's damaged chunks ([`BagReader::lenient`]);
    /// [`TopicReader::skipped`] says what was lost.
    pub fn open_lenient(path: &Path, topic: &str, loader: ImageLoader) -> Result<Self> {
        Self::with_bag(BagReader::open(path)?.lenient(), path, &[topic], loader)
    }

    /// The damaged chunks skipped so far, and the messages lost with their channels.
    pub fn skipped(&self) -> (&[crate::bag_reader::SkippedChunk], usize) {
        (self.bag.skipped(), self.bag.orphaned_messages())
    }

    fn with_bag(
        bag: BagReader<std::fs::File>,
        path: &Path,
        topics: &[&str],
        loader: ImageLoader,
    ) -> Result<Self> {
        Ok(TopicReader {
            bag,
            path: path.to_path_buf(),
            topics: topics.iter().map(|t| t.to_string()).collect(),
            seen: vec![0; topics.len()],
            loader,
            done: false,
        })
    }

    fn error(&self, message: String) -> Error {
        Error::Dataset {
            path: self.path.clone(),
            line: None,
            message,
        }
    }

    fn next_message(&mut self) -> Result<Option<TopicMessage>> {
        for m in self.bag.by_ref() {
            let m = m?;
            let Some(topic) = self.topics.iter().position(|t| *t == m.channel.topic) else {
                continue;
            };
            let this = self.topics[topic].clone();
            let Some(kind) = SensorType::from_schema(&m.channel.schema_name) else {
                return Err(self.error(format!(
                    "topic {} carries {}, not a sensor_msgs Image, CompressedImage or LaserScan",
                    this,
                    if m.channel.schema_name.is_empty() {
                        "messages without a schema"
                    } else {
                        &m.channel.schema_name
                    }
                )));
            };
            if m.channel.message_encoding != "cdr" {
                return Err(self.error(format!(
                    "topic {} is encoded as `{}`, not ROS 2's cdr",
                    this, m.channel.message_encoding
                )));
            }
            self.seen[topic] += 1;
            let name = PathBuf::from(format!("{}#{}", self.path.display(), m.index));
            let frame =
                decode(kind, &m.data, &self.loader, &name).map_err(|message| Error::Dataset {
                    path: self.path.clone(),
                    line: None,
                    message: format!(
                        "message {} on {} ({}): {message}",
                        m.index,
                        this,
                        kind.name()
                    ),
                });
            return Ok(Some(TopicMessage {
                index: m.index,
                log_time: m.log_time,
                topic,
                kind,
                frame,
            }));
        }
        if let Some(missing) = self.seen.iter().position(|&n| n == 0) {
            let topics: Vec<String> = self
                .bag
                .channels()
                .iter()
                .map(|c| format!("{} ({})", c.topic, c.schema_name))
                .collect();
            return Err(self.error(format!(
                "no message on topic {}; the bag has {}",
                self.topics[missing],
                if topics.is_empty() {
                    "no topics".to_string()
                } else {
                    topics.join(", ")
                }
            )));
        }
        Ok(None)
    }
}

impl Iterator for TopicReader {
    type Item = Result<TopicMessage>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let r = self.next_message().transpose();
        if !matches!(r, Some(Ok(_))) {
            self.done = true;
        }
        r
    }
}
