//! Watching mantis runs: the live view on Zenoh, MCAP recordings for Foxglove, Groot2 live
//! monitoring, and reading recordings back.
//!
//! Data enters as the engine's records of a running [`executive::Tree`] — an
//! [`executive::Observer`] sees each tick's [`executive::TickJournal`] of transitions and
//! every blackboard write — and as the Zenoh messages of the robot (`mantis/<robot>/**`).
//! It leaves as the monitoring messages of `interfaces` under `executive/*`
//! ([`MonitorPublisher`]), an MCAP file whose CBOR channels hold every message and whose
//! Foxglove channels show depth images, scenes, grasps, transforms and the tree's log
//! ([`Recorder`]), BehaviorTree.CPP's Groot2 protocol on ZeroMQ ([`Groot2Server`]), and the
//! messages of a recording read back ([`Recording`]). [`Telemetry`] attaches the recorder,
//! the publisher and the Groot2 server to a run at once and finishes them together.
//!
//! | module | does |
//! | --- | --- |
//! | [`attach`] | [`Telemetry`]: recorder, monitor publisher and Groot2 server of one run, started and finished together |
//! | `monitor_publisher`, `monitor_publisher/batch.rs` | the live view on Zenoh: structure and state queryables, batched transitions, blackboard, outcome, liveliness |
//! | [`monitoring`] | the tree's structure, transitions, writes and outcome as `interfaces` messages |
//! | [`recorder`], `recorder/{channels,file}.rs`, [`recorder::foxglove_messages`] | the MCAP recorder and its Foxglove channels, written off the tick path |
//! | [`groot2`], `groot2/{protocol,tree_xml}.rs` | the Groot2 server: request/reply protocol, the tree as XML with `_uid`s, status buffer, blackboards |
//! | [`replay`] | a recording's CBOR channels read back as messages, decoded by the topic table of `interfaces::topics` |
//!
//! ```
//! use executive::{NodeStatus, Registry, TreeOptions};
//! use interfaces::{Keys, ZenohOptions};
//! use telemetry::{MonitorEnd, Telemetry, TelemetryOptions};
//!
//! let registry = Registry::with_builtins();
//! let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
//!     <Sequence><Script code="n := 1"/><AlwaysSuccess/></Sequence>
//! </BehaviorTree></root>"#;
//! let mut tree = registry.load_str(xml, &TreeOptions::default()).unwrap();
//! let runtime = tokio::runtime::Runtime::new().unwrap();
//! let report = runtime.block_on(async {
//!     let session = ZenohOptions::default().open().await.unwrap();
//!     let keys = Keys::new("doc").unwrap();
//!     let options = TelemetryOptions::default();
//!     let telemetry = Telemetry::attach(&session, &keys, &mut tree, &registry, options)
//!         .await
//!         .unwrap();
//!     let outcome = tree.run().await;
//!     assert_eq!(outcome.status, NodeStatus::Success);
//!     telemetry.finish(&outcome, tree.clock().now()).await
//! });
//! let MonitorEnd::Published(published) = report.monitor else { panic!("{report:?}") };
//! assert_eq!((published.writes, published.dropped), (1, 0)); // `n := 1`, nothing lost
//! assert!(published.transitions >= 4); // Script and AlwaysSuccess: IDLE -> SUCCESS -> IDLE
//! assert!(report.warnings().is_empty());
//! ```

pub mod attach;
pub mod groot2;
mod monitor_publisher;
pub mod monitoring;
pub mod recorder;
pub mod replay;

pub use attach::{MonitorEnd, Telemetry, TelemetryError, TelemetryOptions, TelemetryReport};
pub use groot2::{Groot2Error, Groot2Observer, Groot2Options, Groot2Server};
pub use monitor_publisher::{
    DEFAULT_MAX_TRANSITIONS_PER_S, MonitorError, MonitorObserver, MonitorOptions, MonitorPublisher,
    MonitorReport,
};
pub use recorder::{RecordError, RecordOptions, RecordSummary, Recorder};
pub use replay::{Recording, ReplayError};
