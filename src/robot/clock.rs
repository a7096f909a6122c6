//! The time the robot layer runs on: the wall clock ([`Clock::Real`], hardware and the emulators'
//! default), or a simulated clock ([`Clock::Simulated`]) that only the control loop advances, for a
//! whole rig of emulators on one machine (`pamkit run --emulate`).
//!
//! On the simulated clock every emulator is a [`Participant`]: its thread waits until the clock lets it
//! run to a later time, does that much of its work (integrates the base, steps the world, sends its
//! stream frames, force lines or tracker frames) and reports done. [`SimClock::advance`] (what
//! [`Clock::sleep`] does) moves time on by the control period and lets the participants run one after
//! the other in rank order (the base first, then the world, then the devices that report it), waits
//! until each is done and until what they sent has been delivered ([`SimClock::on_delivery`]). So the
//! emulated physics never runs ahead of the control loop, however busy the machine: a run is the same
//! on two idle cores and on two loaded ones, and takes the CPU time it needs rather than real time. The
//! protocols still go over the real pseudo-terminals and UDP sockets; only the time is simulated.
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use std::time::Duration;
//! use pamkit::robot::clock::{Clock, SimClock};
//!
//! let sim = SimClock::new();
//! let clock = Clock::Simulated(sim.clone());
//! let part = sim.participant(0);
//! let stop = AtomicBool::new(false);
//! let t0 = clock.now();
//! let worker = std::thread::spawn(move || {
//!     let mut steps = 0;
//!     while let Some(_t) = part.next(&stop) {
//!         steps += 1;
//!         part.done();
//!         if steps == 3 {
//!             break;
//!         }
//!     }
//!     steps
//! });
//! for _ in 0..3 {
//!     clock.sleep(Duration::from_millis(10));
//! }
//! assert_eq!(worker.join().unwrap(), 3);
//! assert_eq!(clock.now() - t0, Duration::from_millis(30));
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// How long (wall time) [`SimClock::advance`] waits for one participant or one delivery before it
/// goes on without it (a participant that died or hangs must not hang the control loop; its device
/// then looks silent, which the watchdogs catch).
pub const STALL: Duration = Duration::from_secs(2);

/// A clock: the wall clock or a simulated one.
#[derive(Debug, Clone, Default)]
pub enum Clock {
    /// The wall clock: [`Instant::now`] and [`std::thread::sleep`].
    #[default]
    Real,
    /// A simulated clock that [`Clock::sleep`] advances.
    Simulated(Arc<SimClock>),
}

impl Clock {
    /// The time now.
    pub fn now(&self) -> Instant {
        match self {
            Clock::Real => Instant::now(),
            Clock::Simulated(c) => c.now(),
        }
    }

    /// Let `d` pass: sleep on the wall clock, or advance the simulated clock by `d`.
    pub fn sleep(&self, d: Duration) {
        match self {
            Clock::Real => std::thread::sleep(d),
            Clock::Simulated(c) => c.advance(d),
        }
    }

    /// Whether this is a simulated clock.
    pub fn is_simulated(&self) -> bool {
        matches!(self, Clock::Simulated(_))
    }
}

#[derive(Debug)]
struct Slot {
    rank: u32,
    allowed: Duration,
    done: Duration,
    open: bool,
}

/// Something a participant sent that must arrive before the control loop goes on (see
/// [`SimClock::on_delivery`]).
pub trait Delivery: Send + Sync {
    /// Whether everything sent so far has arrived.
    fn delivered(&self) -> bool;
    /// [`SimClock::advance`] waited [`STALL`] in vain: what is missing is lost, stop waiting for it.
    fn give_up(&self) {}
}

struct State {
    now: Duration,
    slots: Vec<Slot>,
    deliveries: Vec<Arc<dyn Delivery>>,
}

/// A simulated clock shared by the control loop and the emulators' threads.
pub struct SimClock {
    origin: Instant,
    state: Mutex<State>,
    cv: Condvar,
}

impl std::fmt::Debug for SimClock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimClock").field("now", &self.lock().now).finish()
    }
}

impl SimClock {
    /// A clock at time zero (its [`Instant`]s start at the wall time of its creation).
    pub fn new() -> Arc<Self> {
        Arc::new(Self {
            origin: Instant::now(),
            state: Mutex::new(State {
                now: Duration::ZERO,
                slots: Vec::new(),
                deliveries: Vec::new(),
            }),
            cv: Condvar::new(),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The simulated time now.
    pub fn now(&self) -> Instant {
        self.origin + self.lock().now
    }

    /// The simulated time since the clock started.
    pub fn elapsed(&self) -> Duration {
        self.lock().now
    }

    /// Register a participant; lower ranks run first in each [`SimClock::advance`].
    pub fn participant(self: &Arc<Self>, rank: u32) -> Participant {
        let mut s = self.lock();
        let now = s.now;
        s.slots.push(Slot {
            rank,
            allowed: now,
            done: now,
            open: true,
        });
        Participant {
            clock: self.clone(),
            id: s.slots.len() - 1,
        }
    }

    /// After the participants' turns, [`SimClock::advance`] also waits until `d` is delivered (what
    /// they sent has arrived at the other end: a datagram at its receiving thread, say).
    pub fn on_delivery(&self, d: Arc<dyn Delivery>) {
        self.lock().deliveries.push(d);
    }

    /// Move time on by `d`: each open participant in rank order runs up to the new time (the next one
    /// starts when the one before is done), then the deliveries are waited for. Waits at most
    /// [`STALL`] of wall time for each.
    pub fn advance(&self, d: Duration) {
        let mut s = self.lock();
        let target = s.now + d;
        let mut order: Vec<usize> = (0..s.slots.len()).collect();
        order.sort_by_key(|&i| (s.slots[i].rank, i));
        for i in order {
            if !s.slots[i].open {
                continue;
            }
            s.slots[i].allowed = target;
            self.cv.notify_all();
            let give_up = Instant::now() + STALL;
            while s.slots[i].open && s.slots[i].done < target {
                let left = give_up.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    break;
                }
                s = self.cv.wait_timeout(s, left).unwrap_or_else(|p| p.into_inner()).0;
            }
        }
        s.now = target;
        let deliveries = s.deliveries.clone();
        drop(s);
        for d in deliveries {
            let give_up = Instant::now() + STALL;
            let mut spins = 0u32;
            while !d.delivered() {
                if Instant::now() >= give_up {
                    d.give_up();
                    break;
                }
                spins += 1;
                if spins < 100 {
                    std::thread::yield_now();
                } else {
                    std::thread::sleep(Duration::from_micros(50));
                }
            }
        }
    }
}

/// One emulator's place on a [`SimClock`]; dropping it takes the emulator off the clock.
#[derive(Debug)]
pub struct Participant {
    clock: Arc<SimClock>,
    id: usize,
}

impl Participant {
    /// Wait until the clock lets this participant run beyond what it has done; returns the time to
    /// run to, or `None` once `stop` is raised (checked every 20 ms).
    pub fn next(&self, stop: &AtomicBool) -> Option<Instant> {
        let mut s = self.clock.lock();
        loop {
            if stop.load(Ordering::SeqCst) {
                return None;
            }
            let slot = &s.slots[self.id];
            if slot.allowed > slot.done {
                return Some(self.clock.origin + slot.allowed);
            }
            s = self
                .clock
                .cv
                .wait_timeout(s, Duration::from_millis(20))
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }

    /// Report the time [`Participant::next`] gave as done.
    pub fn done(&self) {
        let mut s = self.clock.lock();
        let slot = &mut s.slots[self.id];
        slot.done = slot.allowed;
        self.clock.cv.notify_all();
    }

    /// The clock this participant is on.
    pub fn clock(&self) -> Clock {
        Clock::Simulated(self.clock.clone())
    }
}

impl Drop for Participant {
    fn drop(&mut self) {
        let mut s = self.clock.lock();
        s.slots[self.id].open = false;
        self.clock.cv.notify_all();
    }
}

/// Ranks of the emulated rig's participants: the base moves first, the world follows it, then the
/// devices that report the world.
pub mod rank {
    /// The Create 2 emulator.
    pub const BASE: u32 = 0;
    /// The emulated world.
    pub const WORLD: u32 = 1;
    /// The gripper and load-cell board.
    pub const GRIPPER: u32 = 2;
    /// The NatNet server.
    pub const TRACKER: u32 = 3;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn participants_run_in_rank_order_up_to_each_new_time() {
        let sim = SimClock::new();
        let log = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        // registered out of rank order on purpose
        for rank in [2u32, 0, 1] {
            let p = sim.participant(rank);
            let (log, stop) = (log.clone(), stop.clone());
            let origin = sim.now();
            threads.push(std::thread::spawn(move || {
                while let Some(t) = p.next(&stop) {
                    log.lock().unwrap().push((rank, (t - origin).as_millis()));
                    p.done();
                }
            }));
        }
        let clock = Clock::Simulated(sim.clone());
        clock.sleep(Duration::from_millis(10));
        clock.sleep(Duration::from_millis(5));
        stop.store(true, Ordering::SeqCst);
        for t in threads {
            t.join().unwrap();
        }
        assert_eq!(
            *log.lock().unwrap(),
            vec![(0, 10), (1, 10), (2, 10), (0, 15), (1, 15), (2, 15)]
        );
        assert_eq!(sim.elapsed(), Duration::from_millis(15));
    }

    #[test]
    fn a_dropped_participant_does_not_hold_the_clock() {
        let sim = SimClock::new();
        let p = sim.participant(0);
        drop(p);
        sim.advance(Duration::from_secs(1));
        assert_eq!(sim.elapsed(), Duration::from_secs(1));
    }

    struct Flag(Arc<AtomicBool>);
    impl Delivery for Flag {
        fn delivered(&self) -> bool {
            self.0.load(Ordering::SeqCst)
        }
    }

    #[test]
    fn deliveries_are_waited_for() {
        let sim = SimClock::new();
        let flag = Arc::new(AtomicBool::new(false));
        sim.on_delivery(Arc::new(Flag(flag.clone())));
        let f3 = flag.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(20));
            f3.store(true, Ordering::SeqCst);
        });
        sim.advance(Duration::from_millis(1));
        assert!(flag.load(Ordering::SeqCst));
        t.join().unwrap();
    }
}
