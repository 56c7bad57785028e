//! BT.CPP 4's SQLite logger files (`.db3`, also `.btdb`), which Groot2 replays too: the
//! tables `Definitions` (one row a session: its id, date and the tree as XML with UIDs),
//! `Nodes` (each node's full path and UID, per session) and `Transitions` (per session,
//! each status change with a timestamp in microseconds, unique and increasing, the time a
//! RUNNING node ran when it stops running, and the status; docs/monitor.md). A file may
//! hold many sessions: writing appends one, or replaces them all.

use crate::MonitorError;
use crate::btlog::{BtLog, LoggedTransition, status_code, status_of};
use bt_core::format::xml::{XmlOptions, node_paths};
use bt_core::prelude::*;
use rusqlite::{Connection, params};
use std::path::Path;

/// The tables as BT.CPP's logger creates them.
const SCHEMA: &str = "CREATE TABLE IF NOT EXISTS Transitions (timestamp INTEGER PRIMARY KEY \
    NOT NULL, session_id INTEGER NOT NULL, node_uid INTEGER NOT NULL, duration INTEGER, \
    state INTEGER NOT NULL,extra_data VARCHAR ); CREATE TABLE IF NOT EXISTS Nodes (session_id \
    INTEGER NOT NULL, fullpath VARCHAR, node_uid INTEGER NOT NULL ); CREATE TABLE IF NOT \
    EXISTS Definitions (session_id INTEGER PRIMARY KEY AUTOINCREMENT, date TEXT NOT NULL,\
    xml_tree TEXT NOT NULL);";

/// One session of a `.db3` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Db3Session {
    /// Its id (from 1, in the order written).
    pub id: i64,
    /// When it was written (SQLite's local `datetime`).
    pub date: String,
    /// Each node's UID and full path, as the file lists them.
    pub nodes: Vec<(u16, String)>,
    /// The tree and the transitions as a log; its start is the first transition's time.
    pub log: BtLog,
    /// Per transition: how long the node had run when it stopped running (else 0), µs.
    pub durations: Vec<i64>,
}

fn sql(path: &Path) -> impl Fn(rusqlite::Error) -> MonitorError + '_ {
    move |e| MonitorError::Db3(format!("{}: {e}", path.display()))
}

fn check_extension(path: &Path) -> Result<(), MonitorError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("db3" | "btdb") => Ok(()),
        _ => Err(MonitorError::Db3(format!(
            "{}: the file extension must be .db3 or .btdb (as BT.CPP's logger requires)",
            path.display()
        ))),
    }
}

/// Writes `log`, a run of `tree`, as a new session of the SQLite file at `path` (created
/// if missing; with `append` false its sessions are replaced). Its id.
pub fn write_db3(
    path: &Path,
    log: &BtLog,
    tree: &BehaviorTree,
    library: &NodeLibrary,
    append: bool,
) -> Result<i64, MonitorError> {
    check_extension(path)?;
    let e = sql(path);
    let mut db = Connection::open(path).map_err(&e)?;
    let tx = db.transaction().map_err(&e)?;
    tx.execute_batch(SCHEMA).map_err(&e)?;
    if !append {
        tx.execute_batch("DELETE from Transitions; DELETE from Definitions; DELETE from Nodes;")
            .map_err(&e)?;
    }
    tx.execute(
        "INSERT into Definitions (date, xml_tree) VALUES (datetime('now','localtime'),?)",
        params![log.xml],
    )
    .map_err(&e)?;
    let session = tx.last_insert_rowid();
    let paths = node_paths(tree, library, &XmlOptions::default());
    for i in crate::uids::buffer_order(tree.root()) {
        tx.execute(
            "INSERT INTO Nodes VALUES (?, ?, ?)",
            params![
                session,
                paths.get(i).cloned().unwrap_or_default(),
                i64::try_from(i + 1).unwrap_or(i64::MAX)
            ],
        )
        .map_err(&e)?;
    }
    // Timestamps are the table's key: after every earlier session's, one µs apart at least.
    let mut last: i64 = tx
        .query_row(
            "SELECT COALESCE(MAX(timestamp), -1) FROM Transitions",
            [],
            |r| r.get(0),
        )
        .map_err(&e)?;
    let mut running_since = vec![None; paths.len() + 1];
    let mut status = vec![None; paths.len() + 1];
    {
        let mut insert = tx
            .prepare("INSERT INTO Transitions VALUES (?, ?, ?, ?, ?, ?)")
            .map_err(&e)?;
        for t in &log.transitions {
            let at = log
                .start_us
                .saturating_add(i64::try_from(t.time_us).unwrap_or(i64::MAX));
            last = at.max(last + 1);
            let uid = usize::from(t.uid);
            let Some(previous) = status.get_mut(uid) else {
                return Err(MonitorError::Db3(format!(
                    "{}: the log names UID {uid}, the tree has {} nodes",
                    path.display(),
                    paths.len()
                )));
            };
            let mut duration = 0;
            if previous.is_none() && t.status == Some(Status::Running) {
                running_since[uid] = Some(last);
            }
            if *previous == Some(Status::Running) && t.status != Some(Status::Running) {
                duration = last - running_since[uid].unwrap_or(last);
            }
            *previous = t.status;
            insert
                .execute(params![
                    last,
                    session,
                    t.uid,
                    duration,
                    status_code(t.status),
                    ""
                ])
                .map_err(&e)?;
        }
    }
    tx.commit().map_err(&e)?;
    Ok(session)
}

/// Every session of the SQLite file at `path`, BT.CPP's or betr's, in order.
pub fn read_db3(path: &Path) -> Result<Vec<Db3Session>, MonitorError> {
    let e = sql(path);
    if !path.exists() {
        return Err(MonitorError::Db3(format!(
            "{}: no such file",
            path.display()
        )));
    }
    let db = Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(&e)?;
    let mut defs = db
        .prepare("SELECT session_id, date, xml_tree FROM Definitions ORDER BY session_id")
        .map_err(&e)?;
    let heads = defs
        .query_map([], |r| Ok((r.get::<_, i64>(0)?, r.get(1)?, r.get(2)?)))
        .map_err(&e)?
        .collect::<Result<Vec<(i64, String, String)>, _>>()
        .map_err(&e)?;
    let mut nodes = db
        .prepare("SELECT node_uid, fullpath FROM Nodes WHERE session_id = ? ORDER BY rowid")
        .map_err(&e)?;
    let mut trans = db
        .prepare(
            "SELECT timestamp, node_uid, duration, state FROM Transitions \
             WHERE session_id = ? ORDER BY timestamp",
        )
        .map_err(&e)?;
    let mut sessions = Vec::new();
    for (id, date, xml) in heads {
        let nodes = nodes
            .query_map([id], |r| {
                Ok((r.get::<_, u16>(0)?, r.get::<_, Option<String>>(1)?))
            })
            .map_err(&e)?
            .map(|n| n.map(|(uid, p)| (uid, p.unwrap_or_default())))
            .collect::<Result<Vec<_>, _>>()
            .map_err(&e)?;
        let rows = trans
            .query_map([id], |r| {
                Ok((
                    r.get::<_, i64>(0)?,
                    r.get::<_, u16>(1)?,
                    r.get::<_, Option<i64>>(2)?,
                    r.get::<_, i64>(3)?,
                ))
            })
            .map_err(&e)?
            .collect::<Result<Vec<_>, _>>()
            .map_err(&e)?;
        let start = rows.first().map_or(0, |r| r.0);
        let mut log = BtLog {
            xml,
            start_us: start,
            transitions: Vec::with_capacity(rows.len()),
        };
        let mut durations = Vec::with_capacity(rows.len());
        for (time, uid, duration, state) in rows {
            let status = u8::try_from(state)
                .ok()
                .and_then(status_of)
                .ok_or_else(|| {
                    MonitorError::Db3(format!(
                        "{}: session {id}, UID {uid} at {time}: {state} is not a node status",
                        path.display()
                    ))
                })?;
            log.transitions.push(LoggedTransition {
                time_us: u64::try_from(time - start).unwrap_or(0),
                uid,
                status,
            });
            durations.push(duration.unwrap_or(0));
        }
        sessions.push(Db3Session {
            id,
            date,
            nodes,
            log,
            durations,
        });
    }
    Ok(sessions)
}
