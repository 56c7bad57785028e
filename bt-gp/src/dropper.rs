//! Freeing on another thread. GP's generation ends with dropping what left the population:
//! the traces (each episode's recording, with copies of rapier's world) and the members
//! not selected. On the breeding thread that was serial time while the batch threads
//! waited (2.6 s of a 30-s `solve` on cubes_and_bowl, docs/figures.md); handed to this
//! thread, it overlaps the next generation's breeding. Nothing is read back, so results
//! cannot depend on it.

use std::sync::mpsc::{Sender, channel};
use std::thread::JoinHandle;

/// Anything that can be freed elsewhere.
type Garbage = Box<dyn Send>;

/// A thread that drops what it is sent, started on first use; with `threaded` false (a run
/// asked for one thread), or when no thread can be started, values are dropped at once.
pub(crate) struct Dropper {
    threaded: bool,
    sender: Option<Sender<Garbage>>,
    thread: Option<JoinHandle<()>>,
}

impl Dropper {
    pub(crate) fn new(threaded: bool) -> Self {
        Dropper {
            threaded,
            sender: None,
            thread: None,
        }
    }

    /// Drops `value`, on the dropping thread where there is one.
    pub(crate) fn drop_later<T: Send + 'static>(&mut self, value: T) {
        if self.threaded && self.sender.is_none() {
            let (sender, receiver) = channel::<Garbage>();
            let started = std::thread::Builder::new()
                .name("betr-gp-free".into())
                .spawn(move || receiver.into_iter().for_each(drop));
            match started {
                Ok(thread) => {
                    self.sender = Some(sender);
                    self.thread = Some(thread);
                }
                Err(_) => self.threaded = false,
            }
        }
        if let Some(sender) = &self.sender {
            // A send fails only when the thread is gone; the value then comes back, dropped here.
            let _ = sender.send(Box::new(value));
        }
    }
}

impl Drop for Dropper {
    /// Closes the channel and waits until everything sent is freed.
    fn drop(&mut self) {
        self.sender = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Dropper;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// Counts its drops.
    struct Counted(Arc<AtomicUsize>);

    impl Drop for Counted {
        fn drop(&mut self) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }

    #[test]
    fn everything_sent_is_dropped_by_the_time_the_dropper_is() {
        for threaded in [false, true] {
            let dropped = Arc::new(AtomicUsize::new(0));
            let mut dropper = Dropper::new(threaded);
            for _ in 0..100 {
                dropper.drop_later(vec![Counted(dropped.clone()), Counted(dropped.clone())]);
            }
            if !threaded {
                assert_eq!(dropped.load(Ordering::SeqCst), 200, "dropped at once");
            }
            drop(dropper);
            assert_eq!(dropped.load(Ordering::SeqCst), 200, "threaded {threaded}");
        }
    }
}
