//! placekit's answers as a bag topic: `placekit_msgs/msg/PlaceBelief`, one message per
//! classified sensor message, with the classified message's header (so that its stamp and
//! frame line up with the camera's or the laser's), the class names, the frame's own posterior
//! and the temporal integrator's belief. The definition below is the schema every belief bag
//! carries; tools that do not know the type read it from there (e.g. `rosbags`'
//! `get_types_from_msg`).

use std::path::Path;

use placekit_core::Result;

use crate::bag_writer::BagWriter;
use crate::cdr::CdrWriter;
use crate::messages::{with_dependencies, Header};

/// The message type's name.
pub const BELIEF_TYPE: &str = "placekit_msgs/msg/PlaceBelief";

/// The message definition (its fields, in order).
pub const BELIEF_MSG: &str = "\
# placekit's belief about the place, one message per classified sensor message.
std_msgs/Header header      # the classified message's header (its stamp and frame_id)
string[] classes            # the class names, in the order of the arrays below
float64[] frame_posterior   # P(class | this frame alone)
float64[] posterior         # P(class | the frames so far): the temporal integrator's belief
string predicted            # the most probable class of frame_posterior
string filtered             # the most probable class of posterior";

/// One belief.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaceBelief {
    /// The classified message's header.
    pub header: Header,
    /// Class names.
    pub classes: Vec<String>,
    /// The frame's own posterior, per class.
    pub frame_posterior: Vec<f64>,
    /// The integrated posterior, per class.
    pub posterior: Vec<f64>,
    /// argmax of `frame_posterior`.
    pub predicted: String,
    /// argmax of `posterior`.
    pub filtered: String,
}

impl PlaceBelief {
    /// The CDR message.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        w.i32(self.header.stamp.sec)
            .u32(self.header.stamp.nanosec)
            .string(&self.header.frame_id)
            .string_seq(&self.classes)
            .f64_seq(&self.frame_posterior)
            .f64_seq(&self.posterior)
            .string(&self.predicted)
            .string(&self.filtered);
        w.finish()
    }
}

/// A bag of beliefs on one topic.
pub struct BeliefWriter {
    bag: BagWriter,
    channel: u16,
}

impl BeliefWriter {
    /// Beliefs on `topic` of a bag for `path`.
    pub fn new(path: &Path, topic: &str) -> Result<Self> {
        let mut bag = BagWriter::new(path)?;
        let channel = bag.add_topic(topic, BELIEF_TYPE, &with_dependencies(BELIEF_MSG))?;
        Ok(BeliefWriter { bag, channel })
    }

    /// Writes one belief, recorded at `log_time` (the classified message's).
    pub fn write(&mut self, log_time: u64, belief: &PlaceBelief) -> Result<()> {
        self.bag.write(self.channel, log_time, &belief.encode())
    }

    /// Finishes and writes the bag (atomically).
    pub fn finish(self) -> Result<()> {
        self.bag.finish()
    }
}
