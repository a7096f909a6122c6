//! Encoding of OI commands: [`Command`] with its constructors (which clamp as the OI does), the turn
//! [`Radius`], the limits and baud codes, and the bytes on the wire.

use super::opcode;

/// Fastest wheel or drive speed (mm/s).
pub const MAX_SPEED_MM_S: i16 = 500;
/// Largest turn radius (mm).
pub const MAX_RADIUS_MM: i16 = 2000;
/// Largest PWM magnitude.
pub const MAX_PWM: i16 = 255;
/// Baud code for 19200 baud.
pub const BAUD_19200: u8 = 7;
/// Baud code for 115200 baud.
pub const BAUD_115200: u8 = 11;

/// Turn radius of a Drive command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Radius {
    /// Straight (sent as 32768 = `128 0`; 32767 is accepted too).
    Straight,
    /// Turn in place clockwise (-1).
    SpinClockwise,
    /// Turn in place counter-clockwise (1).
    SpinCounterClockwise,
    /// A turn of this radius (mm, -2000..2000, positive turns left).
    Turn(i16),
}

impl Radius {
    /// The radius as sent.
    pub fn raw(self) -> u16 {
        match self {
            Radius::Straight => 0x8000,
            Radius::SpinClockwise => 0xFFFF,
            Radius::SpinCounterClockwise => 1,
            Radius::Turn(r) => r as u16,
        }
    }

    /// The radius as received.
    pub fn from_raw(raw: u16) -> Self {
        match raw {
            0x8000 | 0x7FFF => Radius::Straight,
            0xFFFF => Radius::SpinClockwise,
            1 => Radius::SpinCounterClockwise,
            r => Radius::Turn(r as i16),
        }
    }
}

/// One OI command.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Command {
    /// `128`: to Passive.
    Start,
    /// `7`: to Off, with an ASCII banner.
    Reset,
    /// `173`: to Off.
    Stop,
    /// `129 code`.
    Baud(u8),
    /// `131`.
    Safe,
    /// `132`.
    Full,
    /// `137`: velocity (mm/s) and radius.
    Drive {
        /// Velocity (mm/s).
        velocity: i16,
        /// Radius.
        radius: Radius,
    },
    /// `145`: right wheel first (mm/s).
    DriveDirect {
        /// Right wheel (mm/s).
        right: i16,
        /// Left wheel (mm/s).
        left: i16,
    },
    /// `146`: right wheel first (-255..255).
    DrivePwm {
        /// Right wheel PWM.
        right: i16,
        /// Left wheel PWM.
        left: i16,
    },
    /// `139`.
    Leds {
        /// LED bits.
        bits: u8,
        /// Power LED colour.
        color: u8,
        /// Power LED intensity.
        intensity: u8,
    },
    /// `140`: song number and (note, duration) pairs.
    Song {
        /// Song slot 0-3.
        number: u8,
        /// (MIDI note, duration in 1/64 s).
        notes: Vec<(u8, u8)>,
    },
    /// `141`.
    Play(u8),
    /// `142 id`: one packet, raw.
    Sensors(u8),
    /// `149 n ids`: raw data of each, no header or checksum.
    QueryList(Vec<u8>),
    /// `148 n ids`: a frame every 15 ms.
    Stream(Vec<u8>),
    /// `150 0|1`.
    PauseResume(bool),
    /// Any other opcode with its data bytes (accepted, not acted on).
    Other(u8, Vec<u8>),
}

fn clamp16(v: i32, lim: i16) -> i16 {
    v.clamp(-(lim as i32), lim as i32) as i16
}

fn be(v: i16) -> [u8; 2] {
    v.to_be_bytes()
}

impl Command {
    /// Drive at `velocity` mm/s on `radius` mm, clamped to ±500 mm/s and ±2000 mm; 32767, 32768 and 0
    /// mean straight, -1 and 1 spin in place.
    pub fn drive(velocity: i32, radius: i32) -> Self {
        let radius = match radius {
            32767 | 32768 | 0 => Radius::Straight,
            -1 => Radius::SpinClockwise,
            1 => Radius::SpinCounterClockwise,
            r => Radius::Turn(clamp16(r, MAX_RADIUS_MM)),
        };
        Command::Drive {
            velocity: clamp16(velocity, MAX_SPEED_MM_S),
            radius,
        }
    }

    /// Drive Direct, right wheel first, each clamped to ±500 mm/s.
    pub fn drive_direct(right: i32, left: i32) -> Self {
        Command::DriveDirect {
            right: clamp16(right, MAX_SPEED_MM_S),
            left: clamp16(left, MAX_SPEED_MM_S),
        }
    }

    /// Drive PWM, right wheel first, each clamped to ±255.
    pub fn drive_pwm(right: i32, left: i32) -> Self {
        Command::DrivePwm {
            right: clamp16(right, MAX_PWM),
            left: clamp16(left, MAX_PWM),
        }
    }

    /// Both wheels stopped: `145 0 0 0 0`.
    pub fn stop_wheels() -> Self {
        Command::DriveDirect { right: 0, left: 0 }
    }

    /// Whether this command moves the wheels (with non-zero speed).
    pub fn is_motion(&self) -> bool {
        match self {
            Command::Drive { velocity, .. } => *velocity != 0,
            Command::DriveDirect { right, left } | Command::DrivePwm { right, left } => *right != 0 || *left != 0,
            _ => false,
        }
    }

    /// The bytes on the wire.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(5);
        self.encode_into(&mut out);
        out
    }

    /// Append the bytes on the wire to `out`.
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        use opcode::*;
        match self {
            Command::Start => out.push(START),
            Command::Reset => out.push(RESET),
            Command::Stop => out.push(STOP),
            Command::Baud(c) => out.extend([BAUD, *c]),
            Command::Safe => out.push(SAFE),
            Command::Full => out.push(FULL),
            Command::Drive { velocity, radius } => {
                out.push(DRIVE);
                out.extend(be(*velocity));
                out.extend(radius.raw().to_be_bytes());
            }
            Command::DriveDirect { right, left } => {
                out.push(DRIVE_DIRECT);
                out.extend(be(*right));
                out.extend(be(*left));
            }
            Command::DrivePwm { right, left } => {
                out.push(DRIVE_PWM);
                out.extend(be(*right));
                out.extend(be(*left));
            }
            Command::Leds { bits, color, intensity } => out.extend([LEDS, *bits, *color, *intensity]),
            Command::Song { number, notes } => {
                let notes = &notes[..notes.len().min(16)];
                out.extend([SONG, *number, notes.len() as u8]);
                for (n, d) in notes {
                    out.extend([*n, *d]);
                }
            }
            Command::Play(n) => out.extend([PLAY, *n]),
            Command::Sensors(id) => out.extend([SENSORS, *id]),
            Command::QueryList(ids) | Command::Stream(ids) => {
                let ids = &ids[..ids.len().min(255)];
                out.push(if matches!(self, Command::Stream(_)) {
                    STREAM
                } else {
                    QUERY_LIST
                });
                out.push(ids.len() as u8);
                out.extend(ids);
            }
            Command::PauseResume(r) => out.extend([PAUSE_RESUME, u8::from(*r)]),
            Command::Other(op, data) => {
                out.push(*op);
                out.extend(data);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_examples() {
        assert_eq!(Command::drive(-200, 500).encode(), [137, 255, 56, 1, 244]);
        assert_eq!(Command::drive(200, 32767).encode(), [137, 0, 200, 128, 0]);
        assert_eq!(Command::drive(200, 32768).encode(), [137, 0, 200, 128, 0]);
        assert_eq!(Command::drive_direct(200, -200).encode(), [145, 0, 200, 255, 56]);
        assert_eq!(Command::stop_wheels().encode(), [145, 0, 0, 0, 0]);
        assert_eq!(Command::drive_direct(600, -600).encode(), [145, 1, 244, 254, 12]);
        assert_eq!(Command::drive(100, -1).encode(), [137, 0, 100, 255, 255]);
        assert_eq!(Command::drive(100, 1).encode(), [137, 0, 100, 0, 1]);
        assert_eq!(Command::drive(900, 5000).encode(), Command::drive(500, 2000).encode());
        assert_eq!(Command::drive(-900, -5000).encode(), [137, 254, 12, 248, 48]);
        assert_eq!(Command::drive_pwm(300, -300).encode(), [146, 0, 255, 255, 1]);
        assert_eq!(Command::Stream(vec![29, 13]).encode(), [148, 2, 29, 13]);
        assert_eq!(Command::QueryList(vec![7, 35]).encode(), [149, 2, 7, 35]);
        assert_eq!(Command::PauseResume(false).encode(), [150, 0]);
        assert_eq!(Command::Sensors(100).encode(), [142, 100]);
        for (c, b) in [
            (Command::Start, 128),
            (Command::Safe, 131),
            (Command::Full, 132),
            (Command::Stop, 173),
            (Command::Reset, 7),
        ] {
            assert_eq!(c.encode(), [b]);
        }
        assert_eq!(Command::Baud(BAUD_115200).encode(), [129, 11]);
        assert_eq!(
            Command::Leds {
                bits: 2,
                color: 0,
                intensity: 255
            }
            .encode(),
            [139, 2, 0, 255]
        );
        assert_eq!(
            Command::Song {
                number: 1,
                notes: vec![(70, 0)]
            }
            .encode(),
            [140, 1, 1, 70, 0]
        );
        assert_eq!(Command::Play(3).encode(), [141, 3]);
    }
}
