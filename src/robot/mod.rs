//! The real-robot layer: the Create 2 base (Open Interface codec, stream parser, serial driver and
//! emulator), the gripper and load-cell board (a documented line protocol, driver and emulator), a
//! line-based pose feed and OptiTrack NatNet behind one [`PoseSource`] trait, and the safety watchdogs that stop the base on any fault and keep it stopped
//! until re-armed.
//!
//! Every device talks over a serial port named by the robot file; the emulators open real
//! pseudo-terminal pairs, so the drivers under test use exactly the code that talks to hardware.
//!
//! ```
//! use std::time::{Duration, Instant};
//! use pamkit::robot::{BaseDriver, Create2Config, Create2Driver, Create2Emulator, EmulatorConfig, Mode};
//! use pamkit::robot::{SafeBase, SafetyConfig};
//!
//! let emu = Create2Emulator::spawn(EmulatorConfig::default()).unwrap();
//! let mut driver = Create2Driver::open(Create2Config::new(emu.path(), 115_200)).unwrap();
//! let end = Instant::now() + Duration::from_secs(10);
//! while !driver.ready() && Instant::now() < end {
//!     driver.poll().unwrap();
//!     std::thread::sleep(Duration::from_millis(2));
//! }
//! let limits = SafetyConfig {
//!     feed_timeout: Duration::from_millis(200),
//!     command_timeout: Duration::from_millis(300),
//!     max_force: 60.0,
//!     max_speed: 0.3,
//! };
//! let mut base = SafeBase::new(driver, limits);
//! base.pose_received(Instant::now()); // from the tracker
//! base.command(0.1, 0.1, Instant::now()).unwrap(); // left, right wheel (m/s)
//! assert!(emu.wait_until(Duration::from_secs(10), |s| s.wheels == [0.1, 0.1] && s.mode == Mode::Safe));
//! base.shutdown().unwrap(); // stop, and leave the robot Passive
//! assert!(emu.wait_until(Duration::from_secs(10), |s| s.mode == Mode::Passive));
//! ```

pub mod clock;
pub mod collect;
pub mod create2;
pub mod emulated;
pub mod emulator_handle;
mod error;
pub mod force_law;
pub mod gripper;
pub mod gripper_emulator;
pub mod natnet_server;
pub mod pose_feed;
pub mod pty;
pub mod run;
pub mod safety;
pub mod session;
pub mod tracker;
pub mod world;

pub use create2::driver::{BaseDriver, BaseState, Create2Config, Create2Driver, LinkState, SimBase};
pub use create2::emulator::{Create2Emulator, EmulatorConfig, Fault};
pub use create2::mode::{Mode, ModeReport, ModeTracker};
pub use create2::odometry::Odometry;
pub use create2::oi::{Command, CommandDecoder, Radius, Sensors};
pub use create2::stream::{Frame, StreamParser, StreamStats};
pub use emulator_handle::EmulatorHandle;
pub use error::{Result, RobotError};
pub use gripper::{GraspState, GripperDriver, GripperMessage, GripperRequest};
pub use gripper_emulator::{GripperEmulator, GripperEmulatorConfig};
pub use natnet_server::{NatNetServer, NatNetServerState};
pub use pose_feed::{PoseFeed, PoseSample};
pub use safety::{SafeBase, SafetyConfig, StopReason, Supervisor};
pub use session::Pam;
pub use tracker::{BodyMap, NatNetSource, PoseSource, Tracker};
pub use world::{World, WorldConfig, WorldState};
