//! ROS 2 bags (rosbag2's MCAP storage): the topics they hold and the depth frames of one
//! topic as organized clouds, for `mantis perceive BAG.mcap` and `mantis replay BAG.mcap`.
//!
//! A ROS 2 bag's channels carry CDR messages (`message_encoding` `cdr`) with `ros2msg`
//! schemas named by type (`sensor_msgs/msg/Image`). A depth topic is a `sensor_msgs/Image`
//! (16UC1 millimetres or 32FC1 metres) or a `sensor_msgs/PointCloud2` topic. An image is
//! perceived with the camera info recorded last before it (else the first after it) on the
//! camera info topic: the one given, else `camera_info` beside the image topic, else the
//! bag's only `sensor_msgs/CameraInfo` topic. The bag is read twice: once for the topics,
//! the camera infos and the depth topic's times, once for the frames asked for.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use bytes::Bytes;
use perception::{DepthRange, OrganizedCloud, UnorganizedPoints, reproject};
use ros2::Message as _;
use ros2::msg::sensor_msgs::{CameraInfo, Image, PointCloud2};

/// The bytes every MCAP file starts with (the MCAP specification, "Magic").
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// One topic of a bag: its message type and number of messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    /// The topic name (`/camera/depth/image_raw`).
    pub name: String,
    /// The message type (`sensor_msgs/msg/Image`), as the bag's schema names it.
    pub type_name: String,
    /// Messages on the topic.
    pub messages: u64,
}

/// Which frames of the depth topic to perceive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameSelection {
    /// The topic's first frame.
    First,
    /// The frame nearest to this many seconds after the bag's first message.
    At(f64),
    /// Every frame, in recording order.
    All,
}

/// A depth frame read from a bag, as an organized cloud.
#[derive(Debug)]
pub struct BagFrame {
    /// The frame's place among the topic's messages, from 0.
    pub index: usize,
    /// When the frame was recorded, seconds after the bag's first message.
    pub log_time_s: f64,
    /// The message's header stamp, seconds.
    pub stamp_s: f64,
    /// The cloud to perceive (camera optical frame).
    pub cloud: OrganizedCloud,
}

/// A ROS 2 bag in memory.
#[derive(Debug)]
pub struct Ros2Bag {
    path: PathBuf,
    bytes: Vec<u8>,
    topics: BTreeMap<String, Topic>,
    /// Log time of the bag's first message, ns.
    start_ns: u64,
}

/// The message type `name` as `package/msg/Name` (bags may spell it `package/Name`).
fn full_type_name(name: &str) -> String {
    match name.split('/').collect::<Vec<_>>().as_slice() {
        [package, type_name] => format!("{package}/msg/{type_name}"),
        _ => name.to_owned(),
    }
}

impl Ros2Bag {
    /// True when `path` names an MCAP file (by its extension).
    pub fn is_mcap(path: &Path) -> bool {
        path.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
    }

    /// True when the file's bytes are an MCAP file with at least one CDR channel.
    pub fn holds_ros2_messages(bytes: &[u8]) -> bool {
        bytes.starts_with(MCAP_MAGIC)
            && mcap::MessageStream::new(bytes).is_ok_and(|stream| {
                stream
                    .take(10_000)
                    .filter_map(Result::ok)
                    .any(|m| m.channel.message_encoding == "cdr")
            })
    }

    /// Reads the bag at `path` and lists its topics.
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::from_bytes(path, bytes)
    }

    /// The bag whose file `path` holds `bytes`.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> anyhow::Result<Self> {
        anyhow::ensure!(
            bytes.starts_with(MCAP_MAGIC),
            "{} is not an MCAP file (it does not start with MCAP's magic bytes); give a ROS 2 \
             bag recorded with `ros2 bag record -s mcap`",
            path.display()
        );
        let mut topics = BTreeMap::<String, Topic>::new();
        let mut start_ns = u64::MAX;
        let stream = mcap::MessageStream::new(&bytes)
            .with_context(|| format!("{} is not an MCAP file", path.display()))?;
        for message in stream {
            let message = message.with_context(|| format!("{}: unreadable", path.display()))?;
            start_ns = start_ns.min(message.log_time);
            let channel = &message.channel;
            let type_name = channel
                .schema
                .as_ref()
                .map_or_else(|| "(no schema)".to_owned(), |s| full_type_name(&s.name));
            topics
                .entry(channel.topic.clone())
                .or_insert_with(|| Topic {
                    name: channel.topic.clone(),
                    type_name: if channel.message_encoding == "cdr" {
                        type_name
                    } else {
                        format!("{type_name} ({})", channel.message_encoding)
                    },
                    messages: 0,
                })
                .messages += 1;
        }
        Ok(Ros2Bag {
            path: path.to_owned(),
            bytes,
            topics,
            start_ns: if start_ns == u64::MAX { 0 } else { start_ns },
        })
    }

    /// The bag's topics, sorted by name.
    pub fn topics(&self) -> impl Iterator<Item = &Topic> {
        self.topics.values()
    }

    fn seconds(&self, log_time_ns: u64) -> f64 {
        log_time_ns.saturating_sub(self.start_ns) as f64 / 1e9
    }

    /// The depth topics (Image and PointCloud2), for error messages.
    fn depth_topics(&self) -> String {
        let names: Vec<String> = self
            .topics()
            .filter(|t| t.type_name == Image::TYPE_NAME || t.type_name == PointCloud2::TYPE_NAME)
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect();
        if names.is_empty() {
            "none: the bag has no sensor_msgs/msg/Image or sensor_msgs/msg/PointCloud2 topic"
                .to_owned()
        } else {
            names.join(", ")
        }
    }

    /// The camera info topic for the image topic `image_topic`.
    fn camera_info_topic(&self, image_topic: &str, given: Option<&str>) -> anyhow::Result<String> {
        let infos: Vec<&Topic> = self
            .topics()
            .filter(|t| t.type_name == CameraInfo::TYPE_NAME)
            .collect();
        let listed = || {
            let names: Vec<&str> = infos.iter().map(|t| t.name.as_str()).collect();
            if names.is_empty() {
                "the bag has none".to_owned()
            } else {
                format!("the bag has {}", names.join(", "))
            }
        };
        if let Some(given) = given {
            anyhow::ensure!(
                infos.iter().any(|t| t.name == given),
                "{}: --camera-info {given} is not a sensor_msgs/msg/CameraInfo topic of the bag; {}",
                self.path.display(),
                listed()
            );
            return Ok(given.to_owned());
        }
        let beside = match image_topic.rsplit_once('/') {
            Some((parent, _)) => format!("{parent}/camera_info"),
            None => "camera_info".to_owned(),
        };
        if infos.iter().any(|t| t.name == beside) {
            return Ok(beside);
        }
        match infos.as_slice() {
            [only] => Ok(only.name.clone()),
            _ => anyhow::bail!(
                "{}: which camera info belongs to {image_topic}? No {beside}, and {}; give \
                 --camera-info TOPIC",
                self.path.display(),
                listed()
            ),
        }
    }

    /// Perceivable frames of `topic`, as `selection` says, each handed to `each` in recording
    /// order; `camera_info` names the camera info topic of an image topic (see module docs).
    pub fn for_each_frame(
        &self,
        topic: &str,
        camera_info: Option<&str>,
        selection: FrameSelection,
        mut each: impl FnMut(BagFrame) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let path = self.path.display();
        let Some(depth) = self.topics.get(topic) else {
            anyhow::bail!(
                "{path}: no topic {topic}; its depth topics: {}",
                self.depth_topics()
            );
        };
        let is_image = depth.type_name == Image::TYPE_NAME;
        anyhow::ensure!(
            is_image || depth.type_name == PointCloud2::TYPE_NAME,
            "{path}: {topic} is {}, not depth; give a sensor_msgs/msg/Image (16UC1, 32FC1) or \
             sensor_msgs/msg/PointCloud2 topic: {}",
            depth.type_name,
            self.depth_topics()
        );
        let info_topic = is_image
            .then(|| self.camera_info_topic(topic, camera_info))
            .transpose()?;
        // First pass: the camera infos and the depth topic's log times.
        let mut infos: Vec<(u64, CameraInfo)> = Vec::new();
        let mut times: Vec<u64> = Vec::new();
        for message in mcap::MessageStream::new(&self.bytes)? {
            let message = message?;
            if message.channel.topic == topic {
                times.push(message.log_time);
            } else if Some(&message.channel.topic) == info_topic.as_ref() {
                let info: CameraInfo = ros2::decode(&message.data).with_context(|| {
                    format!(
                        "{path}: {} at {:.3} s",
                        message.channel.topic,
                        self.seconds(message.log_time)
                    )
                })?;
                infos.push((message.log_time, info));
            }
        }
        if let Some(info_topic) = &info_topic {
            anyhow::ensure!(!infos.is_empty(), "{path}: {info_topic} has no message");
        }
        infos.sort_by_key(|(t, _)| *t);
        let wanted: Option<usize> = match selection {
            FrameSelection::All => None,
            FrameSelection::First => Some(0),
            FrameSelection::At(seconds) => {
                let target = seconds * 1e9;
                times
                    .iter()
                    .enumerate()
                    .min_by(|(_, a), (_, b)| {
                        let da = (self.seconds(**a) * 1e9 - target).abs();
                        let db = (self.seconds(**b) * 1e9 - target).abs();
                        da.total_cmp(&db)
                    })
                    .map(|(i, _)| i)
            }
        };
        anyhow::ensure!(!times.is_empty(), "{path}: {topic} has no message");
        // Second pass: the frames.
        let mut index = 0usize;
        for message in mcap::MessageStream::new(&self.bytes)? {
            let message = message?;
            if message.channel.topic != topic {
                continue;
            }
            let this = index;
            index += 1;
            if wanted.is_some_and(|w| w != this) {
                continue;
            }
            let log_time_s = self.seconds(message.log_time);
            let place = || format!("{path}: {topic} message {this} at {log_time_s:.3} s");
            let (stamp_s, cloud) = if is_image {
                let info = info_at(&infos, message.log_time);
                let payload = Bytes::from(message.data.into_owned());
                let frame = ros2::depth_frame(&payload, info).with_context(place)?;
                let cloud = OrganizedCloud::from_frame(&frame, DepthRange::default())
                    .with_context(place)?;
                (frame.stamp_s, cloud)
            } else {
                let points = ros2::cloud_points(&message.data).with_context(place)?;
                let cloud = if points.is_organized() {
                    OrganizedCloud::from_xyz(
                        points.width as usize,
                        points.height as usize,
                        points.x,
                        points.y,
                        points.z,
                    )
                } else {
                    reproject(UnorganizedPoints {
                        x: &points.x,
                        y: &points.y,
                        z: &points.z,
                        rgb: None,
                        labels: None,
                    })
                }
                .with_context(place)?;
                (points.stamp_s, cloud)
            };
            each(BagFrame {
                index: this,
                log_time_s,
                stamp_s,
                cloud,
            })?;
            if wanted.is_some() {
                break;
            }
        }
        Ok(())
    }
}

/// The camera info recorded last at or before `log_time`, else the first one (`infos` sorted
/// by time, not empty).
fn info_at(infos: &[(u64, CameraInfo)], log_time: u64) -> &CameraInfo {
    let after = infos.partition_point(|(t, _)| *t <= log_time);
    let i = after.saturating_sub(1);
    &infos[i.min(infos.len() - 1)].1
}
