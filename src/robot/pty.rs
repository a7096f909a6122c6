//! Pseudo-terminal pairs for the emulators, from `serialport`'s own `TTYPort::pair()`.
//!
//! The emulator keeps the master end (set non-blocking, so a full buffer drops bytes the way a wire
//! with nobody listening does, instead of stalling the emulator) and also holds the slave end open,
//! so the path stays usable across a client's disconnects and reconnects (no hang-up on the master).

use std::io::{Read, Write};
use std::os::unix::io::AsRawFd;
use std::time::Duration;

use serialport::{SerialPort, TTYPort};

use super::error::{Result, RobotError};

/// A pseudo-terminal pair: the emulator's end and the path a client opens.
pub struct PtyPair {
    master: TTYPort,
    _slave: TTYPort,
    path: String,
}

impl std::fmt::Debug for PtyPair {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PtyPair").field("path", &self.path).finish()
    }
}

impl PtyPair {
    /// Open a new pair; reads on the master end wait at most `read_timeout`.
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
            master,
            _slave: slave,
            path,
        })
    }

    /// The path a client opens (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Read what the client sent, waiting at most the read timeout; an empty result means nothing came.
    pub fn read_some(&mut self, buf: &mut [u8]) -> Result<usize> {
        match self.master.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if matches!(e.kind(), std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock) => Ok(0),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(0),
            Err(e) => Err(RobotError::io("read pty master", self.path.clone(), e)),
        }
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
