//! Reading an MCAP file (rosbag2's default storage) message by message, with bounded memory:
//! the `mcap` crate's sans-io linear reader is fed from the file as it asks, so a bag of any
//! size streams, chunks (zstd, lz4 or none) are decompressed one at a time, and a truncated
//! file gives every message before the damage and then an error that says so.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};
use placekit_core::{Error, Result};

/// A channel of the bag: its topic and the type of its messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Channel {
    /// The topic (`/camera/image_raw`).
    pub topic: String,
    /// The schema's name, the message type (`sensor_msgs/msg/Image`; empty without a schema).
    pub schema_name: String,
    /// How messages are encoded (`cdr` for ROS 2).
    pub message_encoding: String,
}

/// One message of the bag.
#[derive(Clone, Debug)]
pub struct Message {
    /// Its channel.
    pub channel: Arc<Channel>,
    /// Position in the bag, counting every message of every topic from 0.
    pub index: usize,
    /// When it was recorded (nanoseconds since 1970).
    pub log_time: u64,
    /// The message's bytes (CDR for ROS 2).
    pub data: Vec<u8>,
}

/// The messages of an MCAP file, in file order.
pub struct BagReader<R: Read> {
    input: R,
    path: PathBuf,
    reader: LinearReader,
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, Arc<Channel>>,
    next: usize,
    failed: bool,
}

impl BagReader<std::fs::File> {
    /// Opens the bag at `path`.
    pub fn open(path: &Path) -> Result<Self> {
        let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Ok(BagReader::new(f, path))
    }
}

impl<R: Read> BagReader<R> {
    /// Reads a bag from `input`; `path` names it in errors.
    pub fn new(input: R, path: &Path) -> Self {
        BagReader {
            input,
            path: path.to_path_buf(),
            reader: LinearReader::new(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            next: 0,
            failed: false,
        }
    }

    /// The channels seen so far (all of them once the bag is read).
    pub fn channels(&self) -> Vec<Arc<Channel>> {
        let mut c: Vec<Arc<Channel>> = self.channels.values().cloned().collect();
        c.sort_by(|a, b| a.topic.cmp(&b.topic));
        c
    }

    fn error(&self, message: String) -> Error {
        Error::Dataset {
            path: self.path.clone(),
            line: None,
            message,
        }
    }

    fn damaged(&self, e: impl std::fmt::Display) -> Error {
        self.error(format!(
            "not a readable MCAP file after {} message(s): {e}",
            self.next
        ))
    }

    fn next_message(&mut self) -> Result<Option<Message>> {
        loop {
            let event = match self.reader.next_event() {
                None => return Ok(None),
                Some(Err(mcap::McapError::UnexpectedEof)) => {
                    return Err(self.damaged(
                        "the file ends in the middle of a record: it is truncated (a recording cut short, or a copy not finished)",
                    ))
                }
                Some(Err(e)) => return Err(self.damaged(e)),
                Some(Ok(e)) => e,
            };
            let (opcode, data) = match event {
                LinearReadEvent::ReadRequest(need) => {
                    let buf = self.reader.insert(need);
                    let n = match self.input.read(buf) {
                        Ok(n) => n,
                        Err(e) => return Err(Error::io(&self.path, e)),
                    };
                    self.reader.notify_read(n);
                    continue;
                }
                LinearReadEvent::Record { opcode, data } => (opcode, data),
            };
            let record = match mcap::parse_record(opcode, data) {
                Ok(r) => r,
                Err(e) => {
                    let msg = format!("record {opcode:#04x}: {e}");
                    return Err(self.damaged(msg));
                }
            };
            match record {
                Record::Schema { header, .. } => {
                    self.schemas.insert(header.id, header.name);
                }
                Record::Channel(c) => {
                    let schema_name = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                    self.channels.insert(
                        c.id,
                        Arc::new(Channel {
                            topic: c.topic,
                            schema_name,
                            message_encoding: c.message_encoding,
                        }),
                    );
                }
                Record::Message { header, data } => {
                    let data = data.into_owned();
                    let Some(channel) = self.channels.get(&header.channel_id).cloned() else {
                        return Err(self.error(format!(
                            "message {} is on channel {}, which the file never declares",
                            self.next, header.channel_id
                        )));
                    };
                    let index = self.next;
                    self.next += 1;
                    return Ok(Some(Message {
                        channel,
                        index,
                        log_time: header.log_time,
                        data,
                    }));
                }
                _ => {}
            }
        }
    }
}

impl<R: Read> Iterator for BagReader<R> {
    type Item = Result<Message>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let r = self.next_message().transpose();
        if matches!(r, Some(Err(_))) {
            self.failed = true;
        }
        r
    }
}
