//! The other side of the monitor protocol: one request as Groot2 sends it and the reply's
//! parts, for tools and tests that talk to a publisher (betr's or BT.CPP's).

use super::PROTOCOL;
use crate::MonitorError;
use std::time::Duration;
use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

/// The 6-byte header of a request of `kind` (`b'T'`, `b'S'`, ...) with `id`.
pub fn header(kind: u8, id: u32) -> [u8; 6] {
    let [a, b, c, d] = id.to_le_bytes();
    [PROTOCOL, kind, a, b, c, d]
}

/// Sends a request of `kind` (with `body` as its second part, as hook requests carry
/// their JSON) to the REP socket on 127.0.0.1:`port` and returns the reply's parts;
/// an error names the port when no reply comes within `timeout`.
pub fn request(
    port: u16,
    kind: u8,
    body: Option<&[u8]>,
    timeout: Duration,
) -> Result<Vec<Vec<u8>>, MonitorError> {
    let head = header(kind, 1);
    match body {
        Some(b) => request_parts(port, &[&head, b], timeout),
        None => request_parts(port, &[&head], timeout),
    }
}

/// Sends `parts` as one multipart request (the first should be a [`header`]; anything
/// else gets the publisher's error reply) and returns the reply's parts.
pub fn request_parts(
    port: u16,
    parts: &[&[u8]],
    timeout: Duration,
) -> Result<Vec<Vec<u8>>, MonitorError> {
    let failed = |what: &str, e: &dyn std::fmt::Display| {
        MonitorError::Request(format!("port {port}: {what} {e}"))
    };
    let Some((first, rest)) = parts.split_first() else {
        return Err(failed("request:", &"a request has at least one part"));
    };
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| failed("runtime:", &e))?;
    runtime.block_on(async {
        let mut req = zeromq::ReqSocket::new();
        let exchange = async {
            req.connect(&format!("tcp://127.0.0.1:{port}"))
                .await
                .map_err(|e| failed("connect:", &e))?;
            let mut m = ZmqMessage::from(first.to_vec());
            for p in rest {
                m.push_back(p.to_vec().into());
            }
            req.send(m).await.map_err(|e| failed("send:", &e))?;
            req.recv().await.map_err(|e| failed("receive:", &e))
        };
        let reply = tokio::time::timeout(timeout, exchange)
            .await
            .map_err(|_| failed("no reply", &format!("within {timeout:?}")))??;
        Ok(reply.iter().map(|b| b.to_vec()).collect())
    })
}
