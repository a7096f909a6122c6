//! The iRobot Create 2 base over its Open Interface (`CREATE2.md`): codec ([`oi`]), stream-frame
//! parser ([`stream`]), mode machine and tracker ([`mode`]), encoder odometry ([`odometry`]), the
//! serial driver ([`driver`]) and an emulator on a pseudo-terminal ([`emulator`]).

pub mod driver;
pub mod emulator;
pub mod mode;
pub mod odometry;
pub mod oi;
pub mod stream;
