//! The handle every emulator is: a device loop on a thread of its own, the state it shares with
//! the handle behind a lock, the address to connect to (a pseudo-terminal path, a UDP address), and
//! a stop flag raised (and the thread joined) when the handle is dropped.
//!
//! ```
//! use std::time::Duration;
//! use pamkit::robot::EmulatorHandle;
//!
//! let h = EmulatorHandle::start("counter", "nowhere".into(), 0u64, |state, stop| {
//!     while !stop.load(std::sync::atomic::Ordering::SeqCst) {
//!         *state.lock().unwrap() += 1;
//!         std::thread::sleep(Duration::from_millis(1));
//!     }
//! })
//! .unwrap();
//! assert!(h.wait_until(Duration::from_secs(10), |n| *n >= 3));
//! assert_eq!(h.path(), "nowhere");
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::error::{Result, RobotError};

/// A running emulator with shared state `S`.
pub struct EmulatorHandle<S> {
    path: String,
    shared: Arc<Mutex<S>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl<S> std::fmt::Debug for EmulatorHandle<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EmulatorHandle").field("path", &self.path).finish()
    }
}

impl<S: Send + 'static> EmulatorHandle<S> {
    /// Run `body(shared state, stop flag)` on a thread named `name`; `path` is what clients connect to.
    /// The body must return soon after the stop flag is raised.
    pub fn start(
        name: &str,
        path: String,
        state: S,
        body: impl FnOnce(Arc<Mutex<S>>, Arc<AtomicBool>) + Send + 'static,
    ) -> Result<Self> {
        let shared = Arc::new(Mutex::new(state));
        let stop = Arc::new(AtomicBool::new(false));
        let (s2, st2) = (shared.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || body(s2, st2))
            .map_err(|e| RobotError::Pty {
                reason: format!("cannot start the {name} thread: {e}"),
            })?;
        Ok(Self {
            path,
            shared,
            stop,
            thread: Some(thread),
        })
    }

    /// The path (or address) to connect to.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The shared state, locked (a poisoned lock is taken over: the state is plain data).
    pub fn lock(&self) -> MutexGuard<'_, S> {
        self.shared.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The shared state itself, for another emulator that reads or drives this one (the emulated
    /// world moves the object and feeds the load cell and the tracker).
    pub fn shared(&self) -> Arc<Mutex<S>> {
        self.shared.clone()
    }

    /// Wait (at most `timeout`) until `pred` holds for the state.
    pub fn wait_until(&self, timeout: Duration, pred: impl Fn(&S) -> bool) -> bool {
        let end = Instant::now() + timeout;
        loop {
            if pred(&self.lock()) {
                return true;
            }
            if Instant::now() >= end {
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

impl<S: Clone + Send + 'static> EmulatorHandle<S> {
    /// A copy of the state.
    pub fn state(&self) -> S {
        self.lock().clone()
    }
}

impl<S> Drop for EmulatorHandle<S> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
