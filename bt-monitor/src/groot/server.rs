//! The server thread: its own tokio runtime, one request at a time, the PUB socket's
//! messages sent between requests, the heartbeat watched.

use super::{PROTOCOL, Shared, lock};
use bt_core::blackboard::Value;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

/// How long the server waits for a request before it sends what the run announced.
const POLL: Duration = Duration::from_millis(10);

pub(super) fn serve(
    port: u16,
    shared: Arc<Shared>,
    ready: std::sync::mpsc::Sender<Result<(), String>>,
) {
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            let _ = ready.send(Err(e.to_string()));
            return;
        }
    };
    runtime.block_on(async move {
        let mut rep = zeromq::RepSocket::new();
        let mut publisher = zeromq::PubSocket::new();
        if let Err(e) = rep.bind(&format!("tcp://0.0.0.0:{port}")).await {
            let _ = ready.send(Err(e.to_string()));
            return;
        }
        if let Err(e) = publisher.bind(&format!("tcp://0.0.0.0:{}", port + 1)).await {
            let _ = ready.send(Err(e.to_string()));
            return;
        }
        lock(&shared.heartbeat).0 = Instant::now();
        let _ = ready.send(Ok(()));
        let mut alive = true;
        while !shared.stop.load(Ordering::Relaxed) {
            let outgoing = std::mem::take(&mut *lock(&shared.outbox));
            for m in outgoing {
                // Nobody subscribed is not an error.
                let _ = publisher.send(m).await;
            }
            let (last, max) = *lock(&shared.heartbeat);
            if (last.elapsed() < max) != alive {
                alive = !alive;
                shared.hooks.enable_all(alive);
            }
            let Ok(request) = tokio::time::timeout(POLL, rep.recv()).await else {
                continue;
            };
            let Ok(request) = request else { continue };
            lock(&shared.heartbeat).0 = Instant::now();
            let reply = shared.answer(&request);
            let _ = rep.send(reply).await;
        }
    });
}

fn error(message: &str) -> ZmqMessage {
    let mut m = ZmqMessage::from("error");
    m.push_back(message.as_bytes().to_vec().into());
    m
}

impl Shared {
    /// The reply to one request.
    fn answer(&self, request: &ZmqMessage) -> ZmqMessage {
        let Some(head) = request.get(0).filter(|h| h.len() == 6) else {
            return error("wrong request header");
        };
        let mut header = head.to_vec();
        header[0] = PROTOCOL;
        header.extend_from_slice(&self.uuid);
        let mut reply = ZmqMessage::from(header);
        let kind = head[1];
        // The requests that carry a second part, as text.
        let arg = match (kind, request.get(1)) {
            (b'B' | b'I' | b'U' | b'R' | b'r', _) if request.len() != 2 => {
                return error("must be 2 parts message");
            }
            (_, Some(part)) => String::from_utf8_lossy(part).into_owned(),
            (_, None) => String::new(),
        };
        let payload = match self.payload(kind, &arg) {
            Ok(p) => p,
            Err(Refused::Unknown) => return error("Request not recognized"),
            Err(Refused::Bad(message)) => return error(&message),
        };
        if let Some(p) = payload {
            reply.push_back(p.into());
        }
        reply
    }

    /// What the reply carries after its header (`None`: nothing).
    fn payload(&self, kind: u8, arg: &str) -> Result<Option<Vec<u8>>, Refused> {
        Ok(match kind {
            b'T' => Some(self.xml.as_bytes().to_vec()),
            b'S' => Some(lock(&self.statuses).buffer.clone()),
            b'B' => Some(self.blackboards(arg)),
            b'I' => {
                self.hooks.insert(arg, self.nodes)?;
                None
            }
            b'U' => {
                self.hooks.unlock(arg)?;
                None
            }
            b'R' => {
                self.hooks.remove(arg)?;
                None
            }
            b'A' => {
                self.hooks.remove_all();
                None
            }
            b'X' => {
                self.hooks.enable_all(false);
                None
            }
            b'D' => Some(self.hooks.dump().into_bytes()),
            b'r' => self.record(arg),
            b't' => {
                let mut s = lock(&self.statuses);
                Some(s.recorded.drain(..).flatten().collect())
            }
            _ => return Err(Refused::Unknown),
        })
    }

    /// `r start` clears the record and starts it (the reply: the wall-clock time in
    /// microseconds), `r stop` stops it.
    fn record(&self, command: &str) -> Option<Vec<u8>> {
        let mut s = lock(&self.statuses);
        match command {
            "start" => {
                s.since = Some(Instant::now());
                s.recorded.clear();
                let now = SystemTime::now()
                    .duration_since(UNIX_EPOCH)
                    .map_or(0, |d| d.as_micros());
                Some(now.to_string().into_bytes())
            }
            "stop" => {
                s.since = None;
                None
            }
            _ => None,
        }
    }

    /// `B`: the blackboards named (`;` between names: the main tree's ID, a SubTree
    /// instance's path) as MessagePack, a map of each found one's entries; nil when none
    /// is found, an empty blackboard nil too (as BT.CPP's JSON export gives).
    fn blackboards(&self, names: &str) -> Vec<u8> {
        let bb = lock(&self.blackboard);
        let mut found: BTreeMap<&str, BTreeMap<&str, &Value>> = BTreeMap::new();
        for name in names.split(';') {
            let Some((name, prefix)) = self.scopes.iter().find(|(n, _)| n == name) else {
                continue;
            };
            let own = bb.entries().filter_map(|(key, value)| {
                let key = match prefix {
                    Some(p) => key.strip_prefix(p.as_str())?,
                    None if key.contains('#') => return None,
                    None => key,
                };
                Some((key, value))
            });
            found.insert(name, own.collect());
        }
        let mut out = Vec::new();
        write_msgpack(&mut out, &found);
        out
    }
}

/// Why a request got an error reply.
enum Refused {
    Unknown,
    Bad(String),
}

impl From<String> for Refused {
    fn from(message: String) -> Refused {
        Refused::Bad(message)
    }
}

/// Encodes the blackboards found (rmp writes into a Vec without failing).
fn write_msgpack(out: &mut Vec<u8>, found: &BTreeMap<&str, BTreeMap<&str, &Value>>) {
    use rmp::encode;
    if found.is_empty() {
        let _ = encode::write_nil(out);
        return;
    }
    let _ = encode::write_map_len(out, len(found.len()));
    for (name, entries) in found {
        let _ = encode::write_str(out, name);
        if entries.is_empty() {
            let _ = encode::write_nil(out);
            continue;
        }
        let _ = encode::write_map_len(out, len(entries.len()));
        for (key, value) in entries {
            let _ = encode::write_str(out, key);
            match value {
                Value::Int(i) => {
                    let _ = encode::write_sint(out, *i);
                }
                Value::Double(d) => {
                    let _ = encode::write_f64(out, *d);
                }
                Value::Str(s) => {
                    let _ = encode::write_str(out, s);
                }
            }
        }
    }
}

fn len(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}
