//! ROS 2 messages for mantis: the messages it reads and writes, their CDR encoding and their
//! type identity.
//!
//! Messages ([`msg`]) are structs field for field as the ROS 2 `.msg` files declare them;
//! [`encode`] and [`decode`] turn them into and out of the CDR payloads ROS 2 publishes and
//! records (the encapsulation header included; byte sequences such as an image's data
//! borrow from the payload). Each message knows its type description and REP-2011 type hash
//! ([`Message`]), as rmw_zenoh's key expressions and a bag's schemas name them. [`depth`]
//! turns depth images and point clouds into mantis's [`interfaces::DepthFrame`] and
//! coordinate arrays; [`rmw_zenoh`] names topics, liveliness tokens and sample attachments
//! the way ROS 2's Zenoh middleware does.
//!
//! ```
//! use ros2::msg::std_msgs::StringMessage;
//! use ros2::{Message, decode, encode};
//!
//! let hello = StringMessage { data: "hello".into() };
//! let payload = encode(&hello).unwrap();
//! assert_eq!(&payload[..4], &[0, 1, 0, 0]); // little-endian CDR
//! assert_eq!(decode::<StringMessage>(&payload).unwrap(), hello);
//! assert_eq!(StringMessage::dds_type_name(), "std_msgs::msg::dds_::String_");
//! assert!(StringMessage::type_hash().starts_with("RIHS01_"));
//! ```

mod cdr;
pub mod depth;
pub mod msg;
pub mod rmw_zenoh;
mod type_description;

pub use cdr::{ByteSequence, CDR_BE_HEADER, CDR_LE_HEADER, CdrError, LongArray, decode, encode};
pub use depth::{CloudPoints, DepthError, cloud_points, depth_frame};
pub use type_description::{
    FieldDescription, FieldKind, FieldType, IndividualTypeDescription, Message, TypeDescription,
    dds_type_name,
};
