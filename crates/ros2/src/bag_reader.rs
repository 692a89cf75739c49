//! Reading an MCAP file (rosbag2's default storage) message by message, with bounded memory:
//! the `mcap` crate's sans-io linear reader is fed from the file as it asks, so a bag of any
//! size streams, chunks (zstd, lz4 or none) are decompressed one at a time, and a truncated
//! file gives every message before the damage and then an error that says so. Each chunk's
//! CRC and the data section's CRC are checked when the writer stored them. No record may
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
    /// The chunk being read, decompressed, and its records not yet taken in (opcode, body).
    chunk: Vec<u8>,
    pending: std::collections::VecDeque<(u8, std::ops::Range<usize>)>,
    /// Chunks met so far (an error names its chunk by number).
    chunks: usize,
    /// Skip a chunk that is damaged (a failed CRC, a bad compression) instead of failing.
    lenient: bool,
    /// The chunks skipped, each with why.
    skipped: Vec<SkippedChunk>,
    /// Messages after a skipped chunk on a channel it declared (so never declared to us).
    orphans: usize,
    /// Past the Data End record: the summary section, where no message, chunk or attachment
    /// may be (a damaged opcode there used to read as one more message).
    in_summary: bool,
}

/// A damaged chunk a lenient reader skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkippedChunk {
    /// Its number, counting the bag's chunks from 1.
    pub chunk: usize,
    /// Messages read before it.
    pub after_messages: usize,
    /// Why it was skipped.
    pub message: String,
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
            reader: linear_reader(true),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            next: 0,
            failed: false,
            chunk: Vec::new(),
            pending: std::collections::VecDeque::new(),
            chunks: 0,
            lenient: false,
            skipped: Vec::new(),
            orphans: 0,
            in_summary: false,
        }
    }

    /// The same reader skipping damaged chunks (a chunk's records are framed by the chunk
    /// record, so the records after it are still found): the messages in them are lost and
    /// listed by [`BagReader::skipped`]. Damage outside a chunk (a truncated file, a broken
    /// record length) still ends the stream with an error.
    /// The data section's CRC (what the writer stored in the Data End record) is not checked
    /// by a lenient reader: a chunk it skips already says the bytes are damaged.
    pub fn lenient(mut self) -> Self {
        self.lenient = true;
        self.reader = linear_reader(false);
        self
    }

    /// The damaged chunks skipped so far (lenient readers only).
    pub fn skipped(&self) -> &[SkippedChunk] {
        &self.skipped
    }

    /// Messages a lenient reader dropped because their channel was declared only inside a
    /// skipped chunk.
    pub fn orphaned_messages(&self) -> usize {
        self.orphans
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
            if let Some((opcode, body)) = self.pending.pop_front() {
                let chunk = std::mem::take(&mut self.chunk);
                let m = self.record(opcode, &chunk[body]);
                self.chunk = chunk;
                match m? {
                    Some(m) => return Ok(Some(m)),
                    None => continue,
                }
            }
            let event = match self.reader.next_event() {
                None => return Ok(None),
                Some(Err(mcap::McapError::UnexpectedEof)) => {
                    return Err(self.damaged(
                        "the file ends in the middle of a record: it is truncated (a recording cut short, or a copy not finished)",
                    ))
                }
                Some(Err(mcap::McapError::BadDataCrc { saved, calculated })) => {
                    return Err(self.error(format!(
                        "the data section fails its CRC (stored {saved:08x}, computed {calculated:08x}) after {} message(s): bytes outside the chunks' checked records (a chunk's header, a record between chunks) are damaged; a lenient reader keeps the messages",
                        self.next
                    )))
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
            if opcode == DATA_END {
                self.in_summary = true;
                continue;
            }
            if self.in_summary && matches!(opcode, MESSAGE | CHUNK | ATTACHMENT) {
                if self.lenient {
                    continue;
                }
                return Err(self.damaged(format!(
                    "a record of opcode {opcode:#04x} (a message, a chunk or an attachment) in the summary section, after the data section's end: a damaged summary"
                )));
            }
            if opcode == CHUNK {
                self.chunks += 1;
                match chunk_records(data) {
                    Ok((raw, records)) => {
                        self.chunk = raw;
                        self.pending.extend(records);
                    }
                    Err(e) if self.lenient => self.skipped.push(SkippedChunk {
                        chunk: self.chunks,
                        after_messages: self.next,
                        message: e,
                    }),
                    Err(e) => return Err(self.damaged(format!("chunk {}: {e}", self.chunks))),
                }
                continue;
            }
            let data = data.to_vec();
            if let Some(m) = self.record(opcode, &data)? {
                return Ok(Some(m));
            }
        }
    }

    /// Takes in one record: a schema or a channel is noted, a message returned.
    fn record(&mut self, opcode: u8, data: &[u8]) -> Result<Option<Message>> {
        match opcode {
            SCHEMA => {
                let (id, name) =
                    schema(data).ok_or_else(|| self.damaged("a damaged schema record"))?;
                self.schemas.insert(id, name);
            }
            CHANNEL => {
                let c = channel(data).ok_or_else(|| self.damaged("a damaged channel record"))?;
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
                let (channel_id, log_time, payload) =
                    message(data).ok_or_else(|| self.damaged("a damaged message record"))?;
                let Some(channel) = self.channels.get(&channel_id).cloned() else {
                    if self.lenient && !self.skipped.is_empty() {
                        self.orphans += 1;
                        return Ok(None);
                    }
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
                    data: payload.to_vec(),
                }));
            }
            ATTACHMENT => {
                // Not read by placekit, but a damaged one says the file is: its CRC is checked
                // (strict readers only; 0 means none stored).
                if let Err(e) = attachment_crc(data) {
                    if !self.lenient {
                        return Err(self.damaged(e));
                    }
                }
            }
            _ => {}
        }
        Ok(None)
    }
}

/// Attachment: log time, create time, name, media type, data (u64 length), then the CRC-32 of
/// every field before it (0 when the writer computed none). `Ok` when it matches or is 0.
fn attachment_crc(data: &[u8]) -> std::result::Result<(), String> {
    let mut f = Fields(data);
    let parsed = (|| {
        let (_log, _create) = (f.u64()?, f.u64()?);
        let name = f.string()?;
        let _media_type = f.string()?;
        let n = usize::try_from(f.u64()?).ok()?;
        f.take(n)?;
        let covered = data.len() - f.0.len();
        Some((name, covered, f.u32()?))
    })();
    let (name, covered, stored) =
        parsed.ok_or_else(|| "a damaged attachment record".to_string())?;
    let computed = crc32fast::hash(&data[..covered]);
    if stored != 0 && stored != computed {
        return Err(format!(
            "attachment {name:?} fails its CRC (stored {stored:08x}, computed {computed:08x}): its bytes are damaged"
        ));
    }
    Ok(())
}

/// The sans-io reader: chunks emitted whole (their records are taken in here), records
/// bounded by [`RECORD_LIMIT`], the data section's CRC checked when `check_data_crc` (the
/// writer's, 0 when it stored none).
fn linear_reader(check_data_crc: bool) -> LinearReader {
    LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(RECORD_LIMIT)
            .with_emit_chunks(true)
            .with_validate_data_section_crc(check_data_crc),
    )
}

/// The records of a chunk record: its header (start and end time, uncompressed size and CRC,
/// compression), then its records (their CRC-32 checked when the writer stored one), uncompressed or decompressed (zstd, lz4), each length
/// checked against what the chunk holds. Read here rather than by the `mcap` crate, whose
/// walk through an uncompressed chunk subtracts an inner record's length from the chunk's
/// without checking it (a damaged length wraps, and the reader then asks for exabytes).
/// Returns the decompressed content and each record's opcode and body range in it.
#[allow(clippy::type_complexity)]
fn chunk_records(
    data: &[u8],
) -> std::result::Result<(Vec<u8>, Vec<(u8, std::ops::Range<usize>)>), String> {
    let damaged = || "a damaged chunk header".to_string();
    let mut f = Fields(data);
    let _start = f.u64().ok_or_else(damaged)?;
    let _end = f.u64().ok_or_else(damaged)?;
    let size = f.u64().ok_or_else(damaged)?;
    let crc = f.u32().ok_or_else(damaged)?;
    let compression = f.string().ok_or_else(damaged)?;
    let len = f.u64().ok_or_else(damaged)?;
    let compressed = usize::try_from(len)
        .ok()
        .and_then(|n| f.take(n))
        .ok_or_else(|| format!("a chunk of {len} bytes in a record of {}", data.len()))?;
    if size > RECORD_LIMIT as u64 {
        return Err(format!(
            "a chunk of {size} bytes uncompressed, over the limit of {RECORD_LIMIT}"
        ));
    }
    let size = size as usize;
    let raw: Vec<u8> = match compression.as_str() {
        "" => compressed.to_vec(),
        "zstd" => zstd::bulk::decompress(compressed, size)
            .map_err(|e| format!("a zstd chunk that does not decompress: {e}"))?,
        "lz4" => {
            use std::io::Read as _;
            let mut out = Vec::with_capacity(size);
            lz4::Decoder::new(compressed)
                .and_then(|d| d.take(size as u64 + 1).read_to_end(&mut out))
                .map_err(|e| format!("an lz4 chunk that does not decompress: {e}"))?;
            out
        }
        other => {
            return Err(format!(
                "chunk compression `{other}` (placekit reads none, zstd, lz4)"
            ))
        }
    };
    if raw.len() != size {
        return Err(format!(
            "a chunk of {} bytes where its header says {size}",
            raw.len()
        ));
    }
    // MCAP: the CRC-32 of the uncompressed records, 0 when the writer computed none.
    if crc != 0 {
        let actual = crc32fast::hash(&raw);
        if actual != crc {
            return Err(format!(
                "a chunk whose records fail their CRC (stored {crc:08x}, computed {actual:08x}): its bytes are damaged"
            ));
        }
    }
    let mut f = Fields(&raw);
    let mut records = Vec::new();
    while !f.0.is_empty() {
        let (Some(op), Some(n)) = (f.take(1), f.u64()) else {
            return Err("a chunk that ends inside a record header".into());
        };
        let start = raw.len() - f.0.len();
        usize::try_from(n)
            .ok()
            .and_then(|n| f.take(n))
            .ok_or_else(|| format!("a record of {n} bytes in a chunk of {size}"))?;
        records.push((op[0], start..raw.len() - f.0.len()));
    }
    Ok((raw, records))
}

// The records a reader of messages needs, parsed here (the MCAP specification's
// layouts): the `mcap` crate's record parser sizes a string from its length field before
// checking that the record holds it, so a damaged length would ask the allocator for up to
// 4 GB. These read lengths against what the record holds.
const SCHEMA: u8 = 0x03;
const CHANNEL: u8 = 0x04;
const MESSAGE: u8 = 0x05;
const CHUNK: u8 = 0x06;
const ATTACHMENT: u8 = 0x09;
const DATA_END: u8 = 0x0f;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// A chunk record holding `records` (opcode, declared length, body), uncompressed.
    fn chunk(records: &[(u8, u64, &[u8])]) -> Vec<u8> {
        let mut inner = Vec::new();
        for (op, len, body) in records {
            inner.push(*op);
            inner.extend_from_slice(&len.to_le_bytes());
            inner.extend_from_slice(body);
        }
        let mut c = Vec::new();
        c.extend_from_slice(&0u64.to_le_bytes());
        c.extend_from_slice(&0u64.to_le_bytes());
        c.extend_from_slice(&(inner.len() as u64).to_le_bytes());
        c.extend_from_slice(&0u32.to_le_bytes());
        c.extend_from_slice(&0u32.to_le_bytes()); // compression "" (none)
        c.extend_from_slice(&(inner.len() as u64).to_le_bytes());
        c.extend_from_slice(&inner);
        c
    }

    #[test]
    fn attachments_are_checked_by_their_crc() {
        let mut body = Vec::new();
        body.extend_from_slice(&1u64.to_le_bytes());
        body.extend_from_slice(&2u64.to_le_bytes());
        for s in ["calibration.yaml", "text/yaml"] {
            body.extend_from_slice(&(s.len() as u32).to_le_bytes());
            body.extend_from_slice(s.as_bytes());
        }
        body.extend_from_slice(&5u64.to_le_bytes());
        body.extend_from_slice(b"k: 1\n");
        let mut good = body.clone();
        good.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        let mut none = body.clone();
        none.extend_from_slice(&0u32.to_le_bytes());
        let mut flipped = good.clone();
        flipped[body.len() - 2] ^= 0x20;
        assert_eq!(attachment_crc(&good), Ok(()));
        assert_eq!(
            attachment_crc(&none),
            Ok(()),
            "no CRC stored: nothing to check"
        );
        let e = attachment_crc(&flipped).unwrap_err();
        assert!(e.contains("\"calibration.yaml\" fails its CRC"), "{e}");
        assert!(attachment_crc(&good[..10])
            .unwrap_err()
            .contains("damaged attachment"));
        // A strict reader stops with the file's name; a lenient one reads on (no message).
        let path = Path::new("b.mcap");
        let mut strict = BagReader::new(std::io::empty(), path);
        let e = strict.record(ATTACHMENT, &flipped).unwrap_err().to_string();
        assert!(e.contains("b.mcap") && e.contains("fails its CRC"), "{e}");
        assert!(strict.record(ATTACHMENT, &good).unwrap().is_none());
        let mut lenient = BagReader::new(std::io::empty(), path).lenient();
        assert!(lenient.record(ATTACHMENT, &flipped).unwrap().is_none());
    }

    #[test]
    fn chunks_give_their_records_and_damaged_lengths_are_errors() {
        // Regression of the ros2_bags fuzzer's crash-4e9b07de, crash-594dbde3, crash-f9b9d70f: an
        // uncompressed chunk whose inner record claims more bytes than the chunk has.
        let ok = chunk(&[(MESSAGE, 3, b"abc"), (CHANNEL, 1, b"x")]);
        let (raw, records) = chunk_records(&ok).unwrap();
        let bodies: Vec<(u8, &[u8])> = records
            .iter()
            .map(|(op, r)| (*op, &raw[r.clone()]))
            .collect();
        assert_eq!(bodies, vec![(MESSAGE, &b"abc"[..]), (CHANNEL, &b"x"[..])]);
        // An inner record longer than the chunk (what made mcap's own walk wrap around).
        let long = chunk(&[(MESSAGE, u64::MAX - 3, b"abc")]);
        // A stored CRC is checked: the right one passes, one damaged byte of the records fails.
        let inner_len = ok.len() - 40;
        let mut with_crc = ok.clone();
        let crc = crc32fast::hash(&ok[40..]);
        with_crc[24..28].copy_from_slice(&crc.to_le_bytes());
        assert!(chunk_records(&with_crc).is_ok());
        let mut flipped = with_crc.clone();
        flipped[40 + inner_len - 1] ^= 0xff;
        let e = chunk_records(&flipped).unwrap_err();
        assert!(e.contains("fail their CRC"), "{e}");
        let e = chunk_records(&long).unwrap_err();
        assert!(e.contains("a record of 18446744073709551612 bytes"), "{e}");
        // A chunk whose header claims more than the record holds, or too much uncompressed.
        let mut short = ok.clone();
        short.truncate(ok.len() - 2);
        assert!(chunk_records(&short).unwrap_err().contains("a chunk of"));
        let mut huge = ok.clone();
        huge[16..24].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(chunk_records(&huge).unwrap_err().contains("over the limit"));
        let mut odd = ok;
        odd[28..32].copy_from_slice(&4u32.to_le_bytes()); // a 4-byte compression name
        assert!(chunk_records(&odd).is_err());
    }
}
