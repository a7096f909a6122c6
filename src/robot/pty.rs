//! Pseudo-terminal pairs for the emulators, from `serialport`'s own `TTYPort::pair()`.
//!
//! The emulator keeps the master end (set non-blocking, so a full buffer drops bytes the way a wire
//! with nobody listening does, instead of stalling the emulator) and also holds the slave end open,
//! so the path stays usable across a client's disconnects and reconnects (no hang-up on the master).

use std::io::{Read, Write};
use std::os::unix::io::AsRawFd;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serialport::{SerialPort, TTYPort};

use super::clock::Participant;
use super::error::{Result, RobotError};

/// Counts of the bytes a client sent an emulator: `written` by the client (a driver on a simulated
/// clock adds what it writes, from a baseline of `read` when it starts counting), `read` by the
/// emulator.
#[derive(Debug, Clone, Default)]
pub struct ClientBytes {
    /// Bytes the client wrote.
    pub written: Arc<AtomicU64>,
    /// Bytes the emulator read.
    pub read: Arc<AtomicU64>,
}

impl ClientBytes {
    /// Start counting the client's writes from what has been read so far; returns the counter the
    /// client adds to.
    pub fn start_counting(&self) -> Arc<AtomicU64> {
        self.written.store(self.read.load(Ordering::SeqCst), Ordering::SeqCst);
        self.written.clone()
    }
}

/// A pseudo-terminal pair: the emulator's end and the path a client opens.
pub struct PtyPair {
    master: TTYPort,
    no_wait: bool,
    bytes: ClientBytes,
    slave: TTYPort,
    path: String,
}

impl std::fmt::Debug for PtyPair {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PtyPair").field("path", &self.path).finish()
    }
}

impl PtyPair {
    /// Open a new pair; reads on the master end wait at most `read_timeout` (zero: never wait).
    pub fn open(read_timeout: Duration) -> Result<Self> {
        let (mut master, slave) = TTYPort::pair().map_err(|e| RobotError::Pty {
            reason: format!("cannot open a pseudo-terminal pair: {e}"),
        })?;
        let path = slave.name().ok_or_else(|| RobotError::Pty {
            reason: "the pseudo-terminal has no slave path".into(),
        })?;
        master.set_timeout(read_timeout).map_err(|e| RobotError::Pty {
            reason: format!("cannot set the master's timeout: {e}"),
        })?;
        let fd = master.as_raw_fd();
        // SAFETY: fcntl on a file descriptor this struct owns, with flags read from it.
        let ok = unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFL);
            flags >= 0 && libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) >= 0
        };
        if !ok {
            return Err(RobotError::Pty {
                reason: format!(
                    "cannot make the master non-blocking: {}",
                    std::io::Error::last_os_error()
                ),
            });
        }
        Ok(Self {
            no_wait: read_timeout.is_zero(),
            bytes: ClientBytes::default(),
            master,
            slave,
            path,
        })
    }

    /// The counts of the client's bytes (see [`PtyPair::read_sent`]).
    pub fn client_bytes(&self) -> ClientBytes {
        self.bytes.clone()
    }

    /// [`PtyPair::read_some`], then read on (at most 50 ms) until every byte the client counted in
    /// [`ClientBytes::written`] has been read: on a simulated clock ([`crate::robot::clock`]) the
    /// emulator's turn must see what the client wrote before the clock moved on, even if the kernel
    /// has not yet passed it along. Giving up (bytes lost) forgets the missing ones.
    pub fn read_sent(&mut self, buf: &mut [u8]) -> Result<usize> {
        let mut n = self.read_some(buf)?;
        let give_up = Instant::now() + Duration::from_millis(50);
        while n < buf.len() && self.bytes.read.load(Ordering::SeqCst) < self.bytes.written.load(Ordering::SeqCst) {
            if Instant::now() >= give_up {
                self.bytes
                    .written
                    .store(self.bytes.read.load(Ordering::SeqCst), Ordering::SeqCst);
                break;
            }
            std::thread::yield_now();
            n += self.read_some(&mut buf[n..])?;
        }
        Ok(n)
    }

    /// One turn of an emulator thread's loop. On a simulated clock (`part`): wait for the
    /// participant's turn ([`Participant::next`]), then read what the client sent before it
    /// ([`PtyPair::read_sent`]); on the wall clock, read what is there ([`PtyPair::read_some`]).
    /// Returns the time the turn runs to (`None` on the wall clock) and what the read gave, or `None`
    /// once `stop` is raised while waiting for the turn.
    pub(crate) fn turn(
        &mut self,
        part: Option<&Participant>,
        stop: &AtomicBool,
        buf: &mut [u8],
    ) -> Option<(Option<Instant>, Result<usize>)> {
        match part {
            Some(p) => {
                let tick = p.next(stop)?;
                Some((Some(tick), self.read_sent(buf)))
            }
            None => Some((None, self.read_some(buf))),
        }
    }

    /// The path a client opens (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Read what the client sent, waiting at most the read timeout; an empty result means nothing came.
    pub fn read_some(&mut self, buf: &mut [u8]) -> Result<usize> {
        if self.no_wait {
            // a read straight away: the kernel's read moves what the client wrote into the buffer
            // first, where a poll with no timeout may not yet see it
            // SAFETY: reading into a buffer this call owns, at most its length, from an fd this struct owns.
            let n = unsafe { libc::read(self.master.as_raw_fd(), buf.as_mut_ptr().cast(), buf.len()) };
            if n >= 0 {
                self.bytes.read.fetch_add(n as u64, Ordering::SeqCst);
                return Ok(n as usize);
            }
            let e = std::io::Error::last_os_error();
            return match e.kind() {
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted => Ok(0),
                _ => Err(RobotError::io("read pty master", self.path.clone(), e)),
            };
        }
        match self.master.read(buf) {
            Ok(n) => {
                self.bytes.read.fetch_add(n as u64, Ordering::SeqCst);
                Ok(n)
            }
            Err(e) if matches!(e.kind(), std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock) => Ok(0),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(0),
            Err(e) => Err(RobotError::io("read pty master", self.path.clone(), e)),
        }
    }

    /// [`PtyPair::write_lossy`], then wait (at most 50 ms) until the bytes can be read at the client's
    /// end: on a simulated clock ([`crate::robot::clock`]) the client reads only after the emulator's
    /// turn, and must find what the turn sent.
    pub fn write_delivered(&mut self, bytes: &[u8]) -> usize {
        let before = self.slave.bytes_to_read().unwrap_or(0) as usize;
        let done = self.write_lossy(bytes);
        let want = before + done;
        // a full buffer (a client that does not read) is not waited for
        if want < 4000 {
            let give_up = Instant::now() + Duration::from_millis(50);
            while (self.slave.bytes_to_read().unwrap_or(0) as usize) < want && Instant::now() < give_up {
                std::thread::yield_now();
            }
        }
        done
    }

    /// Write to the client without ever blocking for long; returns the bytes that went out (the rest
    /// is dropped, as on a wire nobody reads).
    pub fn write_lossy(&mut self, bytes: &[u8]) -> usize {
        let mut done = 0;
        while done < bytes.len() {
            match self.master.write(&bytes[done..]) {
                Ok(0) => break,
                Ok(n) => done += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(_) => break,
            }
        }
        done
    }
}
