//! The real-robot layer: the Create 2 base (Open Interface codec, stream parser, serial driver and
//! emulator), the gripper and load-cell board (a documented line protocol, driver and emulator), a
//! line-based pose feed, and the safety watchdogs that stop the base on any fault and keep it stopped
//! until re-armed.
//!
//! Every device talks over a serial port named by the robot file; the emulators open real
//! pseudo-terminal pairs, so the drivers under test use exactly the code that talks to hardware.

pub mod create2;
mod error;
pub mod gripper;
pub mod gripper_emulator;
pub mod pose_feed;
pub mod pty;
pub mod safety;

pub use create2::driver::{BaseDriver, BaseState, Create2Config, Create2Driver, LinkState, SimBase};
pub use create2::emulator::{Create2Emulator, EmulatorConfig, Fault};
pub use create2::mode::{Mode, ModeReport, ModeTracker};
pub use create2::odometry::Odometry;
pub use create2::oi::{Command, CommandDecoder, Radius, Sensors};
pub use create2::stream::{Frame, StreamParser, StreamStats};
pub use error::{Result, RobotError};
pub use gripper::{GraspState, GripperDriver, GripperMessage, GripperRequest};
pub use gripper_emulator::{GripperEmulator, GripperEmulatorConfig};
pub use pose_feed::{PoseFeed, PoseSample};
pub use safety::{SafeBase, SafetyConfig, StopReason, Supervisor};
