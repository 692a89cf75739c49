//! Writing an MCAP file with the ROS 2 profile (what `ros2 bag record` writes: `ros2msg`
//! schemas, `cdr` messages, chunked and indexed), streamed to a temporary file and renamed when
//! finished, so that a reader never sees half a bag under its name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use placekit_core::fsio::AtomicFile;
use placekit_core::{Error, Result};

/// The chunk size of [`BagWriter::new`]: 768 KiB, the mcap writers' (and rosbag2's) default.
pub const DEFAULT_CHUNK_SIZE: u64 = 768 * 1024;

/// A bag being written.
pub struct BagWriter {
    writer: mcap::Writer<AtomicFile>,
    path: PathBuf,
    sequence: u32,
}

impl BagWriter {
    /// A bag for `path` (under its name once [`BagWriter::finish`]ed), in chunks of
    /// [`DEFAULT_CHUNK_SIZE`] bytes.
    pub fn new(path: &Path) -> Result<Self> {
        Self::with_chunk_size(path, DEFAULT_CHUNK_SIZE)
    }

    /// A bag whose chunks hold about `chunk_size` bytes of messages: the unit a reader of a
    /// truncated bag recovers (the messages of every complete chunk).
    pub fn with_chunk_size(path: &Path, chunk_size: u64) -> Result<Self> {
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("placekit ", env!("CARGO_PKG_VERSION")))
            .chunk_size(Some(chunk_size.max(1)))
            // Uncompressed chunks: every MCAP reader takes them, compression library or not.
            .compression(None);
        let writer = options
            .create(AtomicFile::create(path)?)
            .map_err(|e| Self::err(path, e))?;
        Ok(BagWriter {
            writer,
            path: path.to_path_buf(),
            sequence: 0,
        })
    }

    fn err(path: &Path, e: impl std::fmt::Display) -> Error {
        Error::Output {
            path: path.to_path_buf(),
            message: format!("cannot write the MCAP file: {e}"),
        }
    }

    /// Declares `topic` with messages of type `schema_name` defined by `definition`
    /// (`ros2msg` text); returns its channel for [`BagWriter::write`].
    pub fn add_topic(&mut self, topic: &str, schema_name: &str, definition: &str) -> Result<u16> {
        check_topic(topic)?;
        let schema = self
            .writer
            .add_schema(schema_name, "ros2msg", definition.as_bytes())
            .map_err(|e| Self::err(&self.path, e))?;
        self.writer
            .add_channel(schema, topic, "cdr", &BTreeMap::new())
            .map_err(|e| Self::err(&self.path, e))
    }

    /// Writes one CDR message on `channel`, recorded at `log_time` (nanoseconds).
    pub fn write(&mut self, channel: u16, log_time: u64, data: &[u8]) -> Result<()> {
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| Self::err(&self.path, e))
    }

    /// Finishes the file (summary, indexes, footer) and renames it to its name.
    pub fn finish(mut self) -> Result<()> {
        self.writer.finish().map_err(|e| Self::err(&self.path, e))?;
        self.writer.into_inner().commit()
    }
}

/// Checks a topic name by ROS 2's rules (design article "Topic and Service name mapping"):
/// not empty; letters, digits, `_`, `/`, `~` and `{}` substitutions only; no `//`, no
/// trailing `/`, no token that starts with a digit. An empty or spaced name used to be
/// written into the bag, which ROS 2 tools then cannot subscribe to (issue 29).
pub fn check_topic(topic: &str) -> Result<()> {
    let bad = |why: &str| Err(Error::param("topic", format!("`{topic}`: {why}")));
    if topic.is_empty() {
        return bad("a topic name is not empty (e.g. /scan)");
    }
    if let Some(c) = topic
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || "_/~{}".contains(*c)))
    {
        return bad(&format!(
            "`{}` is not allowed in a ROS 2 topic name (letters, digits, _, /, ~)",
            c.escape_default()
        ));
    }
    if topic.contains("//") || (topic.len() > 1 && topic.ends_with('/')) || topic == "/" {
        return bad("no empty token (`//`, a trailing `/`)");
    }
    if topic
        .split('/')
        .any(|t| t.starts_with(|c: char| c.is_ascii_digit()))
    {
        return bad("a token does not start with a digit");
    }
    Ok(())
}

#[cfg(test)]
mod topic_tests {
    use super::check_topic;

    #[test]
    fn topic_names_follow_ros2_rules() {
        for good in [
            "/scan",
            "scan",
            "/camera/image_raw/compressed",
            "~/beliefs",
            "/a_1/b2",
        ] {
            assert!(check_topic(good).is_ok(), "{good}");
        }
        for bad in [
            "", " ", "/scan ", "/", "//scan", "/scan/", "/2d/scan", "/scan-1", "/é",
        ] {
            let e = check_topic(bad).unwrap_err().to_string();
            assert!(e.contains("topic"), "{bad}: {e}");
        }
    }
}
