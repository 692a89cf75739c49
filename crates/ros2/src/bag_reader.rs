//! Reading an MCAP file (rosbag2's default storage) message by message, with bounded memory:
//! the `mcap` crate's sans-io linear reader is fed from the file as it asks, so a bag of any
//! size streams, chunks (zstd, lz4 or none) are decompressed one at a time, and a truncated
//! file gives every message before the damage and then an error that says so. No record may
//! exceed [`RECORD_LIMIT`], and reads go in pieces of a few MiB: a damaged length field
//! cannot make the reader allocate more than the file holds, or than the limit.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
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

/// The largest record read (a message, or a chunk's compressed or decompressed content):
/// 512 MiB, two 8K RGB frames. A damaged length field larger than this is an error, not an
/// allocation.
pub const RECORD_LIMIT: usize = 512 << 20;

/// Bytes read from the file at a time: the reader's buffer grows only with data that exists.
const READ_SIZE: usize = 4 << 20;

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
            reader: LinearReader::new_with_options(
                LinearReaderOptions::default().with_record_length_limit(RECORD_LIMIT),
            ),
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
                    // The request is the record's declared length: read it in pieces, so
                    // that a damaged length meets the end of the file, not the allocator.
                    let buf = self.reader.insert(need.min(READ_SIZE));
                    let n = match self.input.read(buf) {
                        Ok(n) => n,
                        Err(e) => return Err(Error::io(&self.path, e)),
                    };
                    self.reader.notify_read(n);
                    continue;
                }
                LinearReadEvent::Record { opcode, data } => (opcode, data),
            };
            match opcode {
                SCHEMA => {
                    let (id, name) =
                        schema(data).ok_or_else(|| self.damaged("a damaged schema record"))?;
                    self.schemas.insert(id, name);
                }
                CHANNEL => {
                    let c =
                        channel(data).ok_or_else(|| self.damaged("a damaged channel record"))?;
                    let schema_name = self.schemas.get(&c.1).cloned().unwrap_or_default();
                    self.channels.insert(
                        c.0,
                        Arc::new(Channel {
                            topic: c.2,
                            schema_name,
                            message_encoding: c.3,
                        }),
                    );
                }
                MESSAGE => {
                    let parsed = message(data).map(|(c, t, p)| (c, t, p.to_vec()));
                    let (channel_id, log_time, data) =
                        parsed.ok_or_else(|| self.damaged("a damaged message record"))?;
                    let Some(channel) = self.channels.get(&channel_id).cloned() else {
                        return Err(self.error(format!(
                            "message {} is on channel {channel_id}, which the file never declares",
                            self.next
                        )));
                    };
                    let index = self.next;
                    self.next += 1;
                    return Ok(Some(Message {
                        channel,
                        index,
                        log_time,
                        data,
                    }));
                }
                _ => {}
            }
        }
    }
}

// The three records a reader of messages needs, parsed here (the MCAP specification's
// layouts): the `mcap` crate's record parser sizes a string from its length field before
// checking that the record holds it, so a damaged length would ask the allocator for up to
// 4 GB. These read lengths against what the record holds.
const SCHEMA: u8 = 0x03;
const CHANNEL: u8 = 0x04;
const MESSAGE: u8 = 0x05;

/// Little-endian fields of one record, each length checked against what is left.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        (n <= self.0.len()).then(|| {
            let (a, b) = self.0.split_at(n);
            self.0 = b;
            a
        })
    }
    fn u16(&mut self) -> Option<u16> {
        self.take(2).map(|b| u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8).map(|b| {
            let mut a = [0u8; 8];
            a.copy_from_slice(b);
            u64::from_le_bytes(a)
        })
    }
    fn string(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        let b = self.take(n)?;
        Some(String::from_utf8_lossy(b).into_owned())
    }
}

/// Schema: id, name (then encoding and data, not needed).
fn schema(data: &[u8]) -> Option<(u16, String)> {
    let mut f = Fields(data);
    Some((f.u16()?, f.string()?))
}

/// Channel: id, schema id, topic, message encoding (then metadata, not needed).
fn channel(data: &[u8]) -> Option<(u16, u16, String, String)> {
    let mut f = Fields(data);
    Some((f.u16()?, f.u16()?, f.string()?, f.string()?))
}

/// Message: channel id, sequence, log time, publish time, then the payload.
fn message(data: &[u8]) -> Option<(u16, u64, &[u8])> {
    let mut f = Fields(data);
    let channel = f.u16()?;
    let _sequence = f.u32()?;
    let log_time = f.u64()?;
    let _publish_time = f.u64()?;
    Some((channel, log_time, f.0))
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
