//! `--groot2 [PORT]` for `mantis exec` and `mantis run`: serve the run to Groot2 as a
//! BehaviorTree.CPP executor does (see [`telemetry::groot2`]).

use std::net::IpAddr;

use telemetry::Groot2Options;

/// Groot2 live monitoring options.
#[derive(Debug, Clone, clap::Args)]
pub struct Groot2Args {
    /// Serve the run to Groot2 (BehaviorTree.CPP's Groot2 protocol over ZeroMQ) on this port,
    /// 1667 when given alone; its publisher takes the next port.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "1667")]
    pub groot2: Option<u16>,
    /// The address the Groot2 server binds: 127.0.0.1 for a Groot2 on this machine, 0.0.0.0
    /// for one on another.
    #[arg(
        long,
        value_name = "ADDR",
        default_value = "127.0.0.1",
        requires = "groot2"
    )]
    pub groot2_address: IpAddr,
}

impl Groot2Args {
    /// Where to serve Groot2, when asked for.
    pub fn options(&self) -> Option<Groot2Options> {
        self.groot2.map(|port| Groot2Options {
            address: self.groot2_address,
            port,
        })
    }
}
