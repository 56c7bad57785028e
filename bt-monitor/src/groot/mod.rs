//! Groot2's live monitor, as BT.CPP 4.8's `Groot2Publisher` serves it: a ZeroMQ REP socket
//! on a port (1667 by default) and a PUB socket on the next one. A request is multipart, its
//! first part the 6-byte header (protocol 2, the request type, a 4-byte id); the reply
//! repeats the header and adds the tree's 16-byte UUID, then the payload: `T` the tree as
//! XML with node UIDs, `S` 3 bytes a node (UID, status; IDLE after a status is 10 plus that
//! status), `B` the named blackboards as MessagePack, `I`/`U`/`R`/`A`/`X`/`D` the hooks
//! (breakpoints and replacements, docs/monitor.md), `r`/`t` the recording of transitions.
//! A breakpoint reached is announced on the PUB socket (`N`). Requests it cannot answer
//! get BT.CPP's error reply, `["error", message]`.
//!
//! The publisher watches a run through [`Groot2Publisher::observer`], installed with
//! [`Executor::observe`](bt_core::tick::Executor::observe); a recorded run can be replayed
//! into it with [`Groot2Publisher::publish`]. [`client::request`] asks a publisher as
//! Groot2 does.

pub mod client;
mod hooks;
mod server;

use crate::MonitorError;
use bt_core::blackboard::Blackboard;
use bt_core::format::xml::{XmlOptions, instance_paths, to_string as to_xml};
use bt_core::prelude::*;
use bt_core::tick::{TickObserver, Transition, instance_prefix};
use rand::{Rng, RngExt, SeedableRng};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};
use zeromq::ZmqMessage;

/// Groot2's protocol version.
const PROTOCOL: u8 = 2;
/// Transitions kept while recording (BT.CPP keeps the last 1,000).
const RECORDED: usize = 1000;
/// Without a request for this long, Groot2 is gone and the hooks are disabled.
pub const HEARTBEAT: Duration = Duration::from_millis(5000);

/// The node statuses Groot2 reads, updated as the run goes.
#[derive(Debug)]
struct Statuses {
    /// 3 bytes a node: UID (little-endian), status.
    buffer: Vec<u8>,
    /// Per pre-order index: the offset of its status byte in `buffer`.
    offsets: Vec<usize>,
    /// Since when transitions are recorded (`r start`), if they are.
    since: Option<Instant>,
    /// The recorded transitions: 6 bytes of microseconds since `since`, UID, status.
    recorded: VecDeque<[u8; 9]>,
}

/// What the server thread and the ticking thread share.
#[derive(Debug)]
pub(crate) struct Shared {
    xml: String,
    uuid: [u8; 16],
    nodes: usize,
    statuses: Mutex<Statuses>,
    hooks: hooks::Hooks,
    stop: AtomicBool,
    /// Messages for the PUB socket, sent by the server thread.
    outbox: Mutex<Vec<ZmqMessage>>,
    ids: Mutex<rand::rngs::SmallRng>,
    blackboard: Mutex<Blackboard>,
    /// Each blackboard Groot2 can ask for: its name and where its own entries are stored
    /// (no prefix: the main tree's).
    scopes: Vec<(String, Option<String>)>,
    /// The last request and how long Groot2 may be silent.
    heartbeat: Mutex<(Instant, Duration)>,
}

/// The XML Groot2 is sent: BT.CPP's, with each node's UID.
fn uid_options() -> XmlOptions {
    XmlOptions {
        uids: true,
        ..XmlOptions::default()
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A running monitor server; stops when dropped.
#[derive(Debug)]
pub struct Groot2Publisher {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
    port: u16,
}

impl Groot2Publisher {
    /// Serves `tree` on `port` (REP) and `port + 1` (PUB), every node IDLE. `seed` makes
    /// the tree's UUID and the ids of the publisher's own messages (BT.CPP draws them at
    /// random).
    pub fn bind(
        tree: &BehaviorTree,
        library: &NodeLibrary,
        port: u16,
        seed: u64,
    ) -> Result<Groot2Publisher, MonitorError> {
        let opts = uid_options();
        let order = crate::uids::buffer_order(tree.root());
        let mut buffer = Vec::with_capacity(3 * order.len());
        let mut offsets = vec![0; order.len()];
        for &i in &order {
            buffer.extend_from_slice(&u16::try_from(i + 1).unwrap_or(u16::MAX).to_le_bytes());
            offsets[i] = buffer.len();
            buffer.push(0);
        }
        let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
        let mut uuid = [0u8; 16];
        rng.fill_bytes(&mut uuid);
        // A version-4 UUID, as BT.CPP makes.
        uuid[6] = (uuid[6] & 0x4F) | 0x40;
        uuid[8] = (uuid[8] & 0xBF) | 0x80;
        let main = tree.id().unwrap_or(&opts.tree_id).to_string();
        let mut scopes = vec![(main, None)];
        for (id, path) in instance_paths(tree, &opts) {
            scopes.push((path, tree.find(id).and_then(instance_prefix)));
        }
        let shared = Arc::new(Shared {
            xml: to_xml(tree, library, &opts),
            uuid,
            nodes: order.len(),
            statuses: Mutex::new(Statuses {
                buffer,
                offsets,
                since: None,
                recorded: VecDeque::new(),
            }),
            hooks: hooks::Hooks::default(),
            stop: AtomicBool::new(false),
            outbox: Mutex::new(Vec::new()),
            ids: Mutex::new(rng),
            blackboard: Mutex::new(Blackboard::new()),
            scopes,
            heartbeat: Mutex::new((Instant::now(), HEARTBEAT)),
        });
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = {
            let shared = Arc::clone(&shared);
            std::thread::spawn(move || server::serve(port, shared, ready_tx))
        };
        match ready_rx.recv_timeout(Duration::from_secs(10)) {
            Ok(Ok(())) => Ok(Groot2Publisher {
                shared,
                thread: Some(thread),
                port,
            }),
            Ok(Err(e)) => Err(MonitorError::Server(format!("port {port}: {e}"))),
            Err(_) => Err(MonitorError::Server(format!(
                "port {port}: the server did not start within 10 s"
            ))),
        }
    }

    /// Whether this publisher was bound for `tree` in `library` (the XML it sends Groot2
    /// is the one `tree` makes).
    pub fn serves(&self, tree: &BehaviorTree, library: &NodeLibrary) -> bool {
        self.shared.xml == to_xml(tree, library, &uid_options())
    }

    /// The REP port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// What to give [`Executor::observe`](bt_core::tick::Executor::observe) so the
    /// publisher sees the run live and its hooks act on it.
    pub fn observer(&self) -> Arc<dyn TickObserver> {
        Arc::clone(&self.shared) as Arc<dyn TickObserver>
    }

    /// How long Groot2 may send nothing before the hooks are disabled (default
    /// [`HEARTBEAT`]); they are enabled again by its next request.
    pub fn set_max_heartbeat_delay(&self, delay: Duration) {
        lock(&self.shared.heartbeat).1 = delay;
    }

    /// Applies transitions recorded elsewhere (a replay, or
    /// [`Executor::take_transitions`](bt_core::tick::Executor::take_transitions)) to the
    /// statuses Groot2 reads.
    pub fn publish(&self, transitions: &[Transition]) {
        for &t in transitions {
            self.shared.transition(t);
        }
    }

    /// Shows `blackboard` as the run's (what `B` answers from); an observed run updates it
    /// after every tick.
    pub fn publish_blackboard(&self, blackboard: &Blackboard) {
        self.shared.snapshot(blackboard);
    }
}

impl Drop for Groot2Publisher {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Shared {
    fn snapshot(&self, blackboard: &Blackboard) {
        lock(&self.blackboard).clone_from(blackboard);
    }

    /// Tells Groot2 the run stopped at a breakpoint on node `uid`.
    fn announce(&self, uid: u16) {
        let id: u32 = lock(&self.ids).random();
        let mut header = vec![PROTOCOL, b'N'];
        header.extend_from_slice(&id.to_le_bytes());
        let mut m = ZmqMessage::from(header);
        m.push_back(uid.to_string().into_bytes().into());
        lock(&self.outbox).push(m);
    }
}

impl TickObserver for Shared {
    fn transition(&self, t: Transition) {
        let mut s = lock(&self.statuses);
        let Some(&at) = s.offsets.get(t.index) else {
            return;
        };
        let previous = s.buffer[at] % 10;
        s.buffer[at] = match t.status {
            Some(status) => crate::btlog::status_code(Some(status)),
            None => 10 + previous,
        };
        if let Some(since) = s.since {
            let mut entry = [0u8; 9];
            let us = u64::try_from(since.elapsed().as_micros()).unwrap_or(u64::MAX);
            entry[..6].copy_from_slice(&us.to_le_bytes()[..6]);
            let uid = u16::try_from(t.index + 1).unwrap_or(u16::MAX);
            entry[6..8].copy_from_slice(&uid.to_le_bytes());
            entry[8] = crate::btlog::status_code(t.status);
            s.recorded.push_back(entry);
            while s.recorded.len() > RECORDED {
                s.recorded.pop_front();
            }
        }
    }

    fn pre_tick(&self, index: usize, blackboard: &Blackboard) -> Option<Status> {
        self.hit(index, blackboard)
    }

    fn tick_done(&self, blackboard: &Blackboard) {
        self.snapshot(blackboard);
    }
}
