//! Groot2's live monitor, as BT.CPP 4.8's `Groot2Publisher` serves it: a ZeroMQ REP socket
//! on a port (1667 by default) and a PUB socket on the next one. A request is multipart, its
//! first part the 6-byte header (protocol 2, the request type, a 4-byte id); the reply
//! repeats the header and adds the tree's 16-byte UUID, then the payload: for `T` the tree
//! as XML with node UIDs, for `S` 3 bytes a node (UID, status; IDLE after a status is 10
//! plus that status). Other requests (blackboard, hooks, breakpoints, recording) get
//! BT.CPP's error reply, `["error", message]` (docs/monitor.md).

use crate::MonitorError;
use bt_core::format::xml::{XmlOptions, to_string as to_xml};
use bt_core::prelude::*;
use bt_core::tick::Transition;
use rand::{Rng, SeedableRng};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;
use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

/// Groot2's protocol version.
const PROTOCOL: u8 = 2;

/// What the server answers from, updated after each tick.
#[derive(Debug)]
struct State {
    xml: String,
    /// 3 bytes a node: UID (little-endian), status.
    buffer: Vec<u8>,
    /// Per pre-order index: the offset of its status byte in `buffer`.
    offsets: Vec<usize>,
    uuid: [u8; 16],
}

/// A running monitor server; stops when dropped.
#[derive(Debug)]
pub struct Groot2Publisher {
    state: Arc<Mutex<State>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    port: u16,
}

/// The nodes in the order BT.CPP's status buffer lists them: each tree instance (the main
/// tree, then each SubTree in pre-order) with its own nodes in pre-order, a SubTree node in
/// its parent's list; pre-order indices.
fn buffer_order(root: &Node) -> Vec<usize> {
    fn walk<'a>(
        n: &'a Node,
        next: &mut usize,
        own: &mut Vec<usize>,
        later: &mut Vec<(usize, &'a Node)>,
    ) {
        own.push(*next);
        *next += 1;
        if matches!(n.kind(), NodeKind::SubTree(_)) {
            // Its tree is listed as an instance of its own, numbered where it stands.
            if let Some(child) = n.children().first() {
                later.push((*next, child));
                *next += count(child);
            }
            return;
        }
        for c in n.children() {
            walk(c, next, own, later);
        }
    }
    fn count(n: &Node) -> usize {
        1 + n.children().iter().map(count).sum::<usize>()
    }
    let mut order = Vec::new();
    let mut queue = vec![(0, root)];
    let mut k = 0;
    while k < queue.len() {
        let (start, n) = queue[k];
        let mut next = start;
        let mut later = Vec::new();
        walk(n, &mut next, &mut order, &mut later);
        // Nested instances come right after their parent instance, in pre-order.
        for (j, item) in later.into_iter().enumerate() {
            queue.insert(k + 1 + j, item);
        }
        k += 1;
    }
    order
}

impl Groot2Publisher {
    /// Serves `tree` on `port` (REP) and `port + 1` (PUB), every node IDLE. `seed` makes
    /// the tree's UUID (BT.CPP draws it at random).
    pub fn bind(
        tree: &BehaviorTree,
        library: &NodeLibrary,
        port: u16,
        seed: u64,
    ) -> Result<Groot2Publisher, MonitorError> {
        let opts = XmlOptions {
            uids: true,
            ..XmlOptions::default()
        };
        let order = buffer_order(tree.root());
        let mut buffer = Vec::with_capacity(3 * order.len());
        let mut offsets = vec![0; order.len()];
        for &i in &order {
            buffer.extend_from_slice(&u16::try_from(i + 1).unwrap_or(u16::MAX).to_le_bytes());
            offsets[i] = buffer.len();
            buffer.push(0);
        }
        let mut uuid = [0u8; 16];
        rand::rngs::SmallRng::seed_from_u64(seed).fill_bytes(&mut uuid);
        let state = Arc::new(Mutex::new(State {
            xml: to_xml(tree, library, &opts),
            buffer,
            offsets,
            uuid,
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = {
            let (state, stop) = (Arc::clone(&state), Arc::clone(&stop));
            std::thread::spawn(move || serve(port, state, stop, ready_tx))
        };
        match ready_rx.recv_timeout(Duration::from_secs(10)) {
            Ok(Ok(())) => Ok(Groot2Publisher {
                state,
                stop,
                thread: Some(thread),
                port,
            }),
            Ok(Err(e)) => Err(MonitorError::Server(format!("port {port}: {e}"))),
            Err(_) => Err(MonitorError::Server(format!(
                "port {port}: the server did not start within 10 s"
            ))),
        }
    }

    /// The REP port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Applies a tick's transitions ([`bt_core::tick::Executor::take_transitions`]) to
    /// the statuses Groot2 reads.
    pub fn publish(&self, transitions: &[Transition]) {
        let mut s = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        for t in transitions {
            let Some(&at) = s.offsets.get(t.index) else {
                continue;
            };
            let previous = s.buffer[at] % 10;
            s.buffer[at] = match t.status {
                Some(status) => crate::btlog::status_code(Some(status)),
                None => 10 + previous,
            };
        }
    }
}

impl Drop for Groot2Publisher {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The server thread: its own tokio runtime, one request at a time.
fn serve(
    port: u16,
    state: Arc<Mutex<State>>,
    stop: Arc<AtomicBool>,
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
        let _ = ready.send(Ok(()));
        while !stop.load(Ordering::Relaxed) {
            let Ok(request) = tokio::time::timeout(Duration::from_millis(100), rep.recv()).await
            else {
                continue;
            };
            let Ok(request) = request else { continue };
            let reply = answer(&request, &state);
            if rep.send(reply).await.is_err() {
                continue;
            }
        }
    });
}

/// The reply to one request.
fn answer(request: &ZmqMessage, state: &Mutex<State>) -> ZmqMessage {
    let error = |message: &str| {
        let mut m = ZmqMessage::from("error");
        m.push_back(message.as_bytes().to_vec().into());
        m
    };
    let Some(head) = request.get(0).filter(|h| h.len() == 6) else {
        return error("wrong request header");
    };
    let s = state.lock().unwrap_or_else(PoisonError::into_inner);
    let mut header = head.to_vec();
    header[0] = PROTOCOL;
    header.extend_from_slice(&s.uuid);
    let payload = match head[1] {
        b'T' => s.xml.as_bytes().to_vec(),
        b'S' => s.buffer.clone(),
        _ => return error("Request not recognized"),
    };
    let mut reply = ZmqMessage::from(header);
    reply.push_back(payload.into());
    reply
}
