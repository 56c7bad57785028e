//! Nothing lost in a crash: a session in a real child process writes checkpoints,
//! is killed with SIGKILL half-way, and a new session resumes its run: the evaluations go
//! on from the checkpoint's to the budget, the best is never worse, and a checkpoint of
//! another domain or a damaged one is refused by name.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Checkpoint, Config, Event, Session, Settings};
use bt_examples::gripper::domain as gripper;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const BUDGET: u64 = 6_000;
/// Set in the child process: the directory it checkpoints into.
const CHILD: &str = "BETR_RESUME_CHILD_DIR";

fn config() -> Config {
    Config {
        settings: Settings::default().evaluations(BUDGET).seed(4),
        ..Config::default()
    }
}

/// The child's session: FULL (GP and BO together) on the gripper, a checkpoint every 50 ms,
/// until killed.
#[test]
#[ignore = "run by the_run_of_a_killed_process_resumes as its child"]
fn child_session_writes_checkpoints() {
    let Ok(dir) = std::env::var(CHILD) else {
        return;
    };
    let path = Path::new(&dir).join("checkpoint.json");
    let s = Session::builder(gripper().unwrap())
        .config(config())
        .checkpoint_to(&path, Duration::from_millis(50))
        .start()
        .unwrap();
    let goals = s.domain().own_goals().cloned().unwrap();
    let run = s.set_goals(&goals).unwrap();
    bt_tests::until_finished(&s, Some(run));
}

fn checkpoint_after(path: &Path, evaluations: u64, child: &mut std::process::Child) -> Checkpoint {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if let Ok(c) = Checkpoint::load(path)
            && c.run.evaluations >= evaluations
        {
            return c;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the child ended before its checkpoint"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("no checkpoint with {evaluations} evaluations within 120 s");
}

#[test]
fn the_run_of_a_killed_process_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join("checkpoint.json");
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "resume::child_session_writes_checkpoints",
        ])
        .env(CHILD, dir.path())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    checkpoint_after(&path, 1_000, &mut child);
    child.kill().unwrap(); // SIGKILL: no chance to write anything more
    child.wait().unwrap();
    // The last checkpoint the child wrote is whole (written to a temporary name, renamed).
    let c = Checkpoint::load(&path).unwrap();
    assert_eq!(c.run.method, "gp+bo");
    assert!(
        c.run.evaluations >= 1_000 && c.run.evaluations < BUDGET,
        "{}",
        c.run.evaluations
    );
    let (_, best_before) = c.best.clone().unwrap();

    let s = Session::builder(gripper().unwrap())
        .config(c.config.clone())
        .start()
        .unwrap();
    let run = s.resume(&c).unwrap();
    let events = bt_tests::until_finished(&s, Some(run));
    let improved: Vec<(f64, u64)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Improved {
                score, evaluations, ..
            } => Some((*score, *evaluations)),
            _ => None,
        })
        .collect();
    assert!(
        !improved.is_empty(),
        "the resumed best is reported: {events:?}"
    );
    // The counts go on from the checkpoint's: nothing starts from zero again.
    assert!(
        improved.iter().all(|(_, e)| *e >= c.run.evaluations),
        "{improved:?}"
    );
    assert!(
        improved.iter().all(|(v, _)| *v >= best_before),
        "{improved:?} {best_before}"
    );
    let finished = events.iter().rev().find_map(|e| match e {
        Event::Finished {
            evaluations,
            reason,
            ..
        } => Some((*evaluations, *reason)),
        _ => None,
    });
    assert_eq!(
        finished,
        Some((
            BUDGET,
            bt_assistant::bt_core::prelude::StopReason::Evaluations
        ))
    );
    assert!(s.best().unwrap().score.value >= best_before);
    s.close();

    // A checkpoint of another domain, or damaged, is refused by name.
    let mut other = c.clone();
    other.domain = "cubes_and_bowl".into();
    let s = Session::builder(gripper().unwrap()).start().unwrap();
    let e = s.resume(&other).unwrap_err().to_string();
    assert!(e.contains("\"cubes_and_bowl\""), "{e}");
    std::fs::write(&path, "{\"version\": 1").unwrap();
    let e = Checkpoint::load(&path).unwrap_err().to_string();
    assert!(e.contains("checkpoint.json"), "{e}");
    s.close();
}
