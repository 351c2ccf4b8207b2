//! `mantis exec --foxglove`: a Foxglove WebSocket server on 127.0.0.1 advertises the
//! recorder's channels and streams them; a minimal WebSocket client (the Foxglove protocol's
//! handshake, `advertise`, `subscribe` and a binary message frame) watches the tree's log.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::Log;

/// Reads one unmasked server frame: `(opcode, payload)`.
fn read_frame(s: &mut TcpStream) -> (u8, Vec<u8>) {
    let mut head = [0u8; 2];
    s.read_exact(&mut head).unwrap();
    let mut len = u64::from(head[1] & 0x7f);
    if len == 126 {
        let mut b = [0u8; 2];
        s.read_exact(&mut b).unwrap();
        len = u64::from(u16::from_be_bytes(b));
    } else if len == 127 {
        let mut b = [0u8; 8];
        s.read_exact(&mut b).unwrap();
        len = u64::from_be_bytes(b);
    }
    let mut payload = vec![0u8; len as usize];
    s.read_exact(&mut payload).unwrap();
    (head[0] & 0x0f, payload)
}

/// Sends one masked text frame.
fn send_text(s: &mut TcpStream, text: &str) {
    let mask = [0x12u8, 0x34, 0x56, 0x78];
    let bytes = text.as_bytes();
    let mut frame = vec![0x81u8];
    if bytes.len() < 126 {
        frame.push(0x80 | bytes.len() as u8);
    } else {
        frame.push(0x80 | 126);
        frame.extend_from_slice(&(bytes.len() as u16).to_be_bytes());
    }
    frame.extend_from_slice(&mask);
    frame.extend(bytes.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    s.write_all(&frame).unwrap();
}

fn connect(port: u16) -> TcpStream {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Ok(s) = TcpStream::connect(("127.0.0.1", port)) {
            return s;
        }
        assert!(
            Instant::now() < deadline,
            "no Foxglove server on port {port}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn the_foxglove_server_streams_the_tree_log() {
    let port = child::free_port();
    let _exec = child::Mantis::start(&[
        "exec",
        &child::tree("long_run.xml"),
        "--robot",
        "live",
        "--foxglove",
        "--foxglove-port",
        &port.to_string(),
    ]);
    let mut s = connect(port);
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\
         Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
    )
    .unwrap();
    let mut response = Vec::new();
    while !response.ends_with(b"\r\n\r\n") {
        let mut b = [0u8; 1];
        s.read_exact(&mut b).unwrap();
        response.push(b[0]);
    }
    let response = String::from_utf8_lossy(&response);
    assert!(response.starts_with("HTTP/1.1 101"), "{response}");

    let log_channel = loop {
        let (opcode, payload) = read_frame(&mut s);
        if opcode != 1 {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&payload).unwrap();
        if v["op"] != "advertise" {
            continue;
        }
        let found = v["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["topic"] == "/executive/log");
        if let Some(c) = found {
            assert_eq!(c["schemaName"], "foxglove.Log");
            break c["id"].as_u64().unwrap();
        }
    };
    send_text(
        &mut s,
        &format!(r#"{{"op":"subscribe","subscriptions":[{{"id":7,"channelId":{log_channel}}}]}}"#),
    );
    let log = loop {
        let (opcode, payload) = read_frame(&mut s);
        // Binary frame, op 0x01 (message data), subscription id 7.
        if opcode == 2 && payload[0] == 1 && payload[1..5] == 7u32.to_le_bytes() {
            break Log::decode(&payload[13..]).unwrap();
        }
    };
    assert!(log.message.contains(" -> "), "{log:?}");
    assert_eq!(log.name, "executive");
}
