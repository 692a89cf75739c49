//! # placekit-ros2
//!
//! ROS 2 bags in and out, without a ROS 2 install: MCAP files (rosbag2's default storage)
//! read message by message ([`bag_reader`]), the CDR encoding of ROS 2 messages ([`cdr`]),
//! `sensor_msgs` images, compressed images and laser scans decoded into placekit's frames
//! ([`messages`]) and read topic by topic ([`topic`]), and placekit's beliefs written back as a bag topic ([`belief`], on
//! [`bag_writer`]); scans and image files written as a topic ([`sensor_bag`]).
#![deny(missing_docs)]

pub mod bag_reader;
pub mod bag_writer;
pub mod belief;
pub mod cdr;
pub mod messages;
pub mod sensor_bag;
pub mod topic;

pub use bag_reader::{BagReader, Channel, Message};
pub use bag_writer::BagWriter;
pub use belief::{BeliefWriter, PlaceBelief, BELIEF_MSG, BELIEF_TYPE};
pub use messages::{decode, Header, SensorData, SensorFrame, SensorType, Stamp};
pub use topic::{TopicMessage, TopicReader};
