//! Create 2 Open Interface codec: command encoding (with the OI's clamping), an incremental decoder
//! of command bytes (what the emulator and the pty tests read), and sensor packets (sizes, groups,
//! big-endian values, a store of every packet 7-58 with typed accessors).
//!
//! Signed 16-bit values go high byte first. Byte examples from `CREATE2.md`:
//!
//! ```
//! use pamkit::robot::create2::oi::{Command, Radius};
//! assert_eq!(Command::drive(-200, 500).encode(), [137, 255, 56, 1, 244]);
//! assert_eq!(Command::drive(200, 32767).encode(), [137, 0, 200, 128, 0]);
//! assert_eq!(Command::drive_direct(200, -200).encode(), [145, 0, 200, 255, 56]);
//! assert_eq!(Command::drive_direct(600, -600).encode(), [145, 1, 244, 254, 12]);
//! assert_eq!(Command::Drive { velocity: 100, radius: Radius::SpinClockwise }.encode(), [137, 0, 100, 255, 255]);
//! ```

use std::ops::RangeInclusive;

/// Opcodes.
pub mod opcode {
    /// Reset: Off, prints a banner.
    pub const RESET: u8 = 7;
    /// Start: Passive.
    pub const START: u8 = 128;
    /// Baud `[code]`.
    pub const BAUD: u8 = 129;
    /// Safe mode.
    pub const SAFE: u8 = 131;
    /// Full mode.
    pub const FULL: u8 = 132;
    /// Drive `[vH vL rH rL]`.
    pub const DRIVE: u8 = 137;
    /// LEDs `[bits color intensity]`.
    pub const LEDS: u8 = 139;
    /// Song `[number length notes...]`.
    pub const SONG: u8 = 140;
    /// Play `[number]`.
    pub const PLAY: u8 = 141;
    /// Sensors `[id]`.
    pub const SENSORS: u8 = 142;
    /// Drive Direct `[rightH rightL leftH leftL]`.
    pub const DRIVE_DIRECT: u8 = 145;
    /// Drive PWM `[rightH rightL leftH leftL]`.
    pub const DRIVE_PWM: u8 = 146;
    /// Stream `[n ids...]`.
    pub const STREAM: u8 = 148;
    /// Query List `[n ids...]`.
    pub const QUERY_LIST: u8 = 149;
    /// Pause/Resume stream `[0|1]`.
    pub const PAUSE_RESUME: u8 = 150;
    /// Stop: Off.
    pub const STOP: u8 = 173;
}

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

/// Data bytes that follow an opcode with a fixed length, `None` for unknown opcodes (ignored by the
/// robot) and for the variable-length ones (Song, Stream, Query List).
fn fixed_data_len(op: u8) -> Option<usize> {
    Some(match op {
        7 | 128 | 131 | 132 | 133 | 134 | 135 | 136 | 143 | 173 => 0,
        129 | 138 | 141 | 142 | 150 | 165 => 1,
        162 => 2,
        139 | 144 | 168 => 3,
        137 | 145 | 146 | 163 | 164 => 4,
        167 => 15,
        _ => return None,
    })
}

/// Incremental decoder of the bytes a client sends: it waits for missing data bytes exactly as the
/// robot does (so a following opcode is eaten as data) and ignores unknown opcodes.
#[derive(Debug, Default, Clone)]
pub struct CommandDecoder {
    buf: Vec<u8>,
    ignored: u64,
}

impl CommandDecoder {
    /// A decoder waiting for an opcode.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether a command is partly received.
    pub fn is_partial(&self) -> bool {
        !self.buf.is_empty()
    }

    /// Unknown opcodes skipped so far.
    pub fn ignored(&self) -> u64 {
        self.ignored
    }

    /// Feed one byte; a complete command comes out.
    pub fn push(&mut self, b: u8) -> Option<Command> {
        if self.buf.is_empty() && fixed_data_len(b).is_none() && !matches!(b, 140 | 148 | 149) {
            self.ignored += 1;
            return None;
        }
        self.buf.push(b);
        let op = self.buf[0];
        let need = match op {
            opcode::SONG => match self.buf.get(2) {
                Some(&len) => 2 + 2 * len as usize,
                None => 2,
            },
            opcode::STREAM | opcode::QUERY_LIST => match self.buf.get(1) {
                Some(&n) => 1 + n as usize,
                None => 1,
            },
            _ => fixed_data_len(op).unwrap_or(0),
        };
        if self.buf.len() < need + 1 {
            return None;
        }
        let bytes = std::mem::take(&mut self.buf);
        Some(parse_complete(&bytes))
    }

    /// Feed many bytes; every complete command comes out in order.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Command> {
        bytes.iter().filter_map(|&b| self.push(b)).collect()
    }
}

fn i16_at(b: &[u8], i: usize) -> i16 {
    i16::from_be_bytes([b[i], b[i + 1]])
}

fn parse_complete(b: &[u8]) -> Command {
    use opcode::*;
    match b[0] {
        START => Command::Start,
        RESET => Command::Reset,
        STOP => Command::Stop,
        BAUD => Command::Baud(b[1]),
        SAFE => Command::Safe,
        FULL => Command::Full,
        DRIVE => Command::Drive {
            velocity: i16_at(b, 1),
            radius: Radius::from_raw(u16::from_be_bytes([b[3], b[4]])),
        },
        DRIVE_DIRECT => Command::DriveDirect {
            right: i16_at(b, 1),
            left: i16_at(b, 3),
        },
        DRIVE_PWM => Command::DrivePwm {
            right: i16_at(b, 1),
            left: i16_at(b, 3),
        },
        LEDS => Command::Leds {
            bits: b[1],
            color: b[2],
            intensity: b[3],
        },
        SONG => Command::Song {
            number: b[1],
            notes: b[3..].chunks_exact(2).map(|c| (c[0], c[1])).collect(),
        },
        PLAY => Command::Play(b[1]),
        SENSORS => Command::Sensors(b[1]),
        STREAM => Command::Stream(b[2..].to_vec()),
        QUERY_LIST => Command::QueryList(b[2..].to_vec()),
        PAUSE_RESUME => Command::PauseResume(b[1] != 0),
        op => Command::Other(op, b[1..].to_vec()),
    }
}

/// Sensor packet ids that matter to the driver.
pub mod packet {
    /// Bumps and wheel drops.
    pub const BUMPS_WHEEL_DROPS: u8 = 7;
    /// Cliff left.
    pub const CLIFF_LEFT: u8 = 9;
    /// Cliff front left.
    pub const CLIFF_FRONT_LEFT: u8 = 10;
    /// Cliff front right.
    pub const CLIFF_FRONT_RIGHT: u8 = 11;
    /// Cliff right.
    pub const CLIFF_RIGHT: u8 = 12;
    /// Charging sources available.
    pub const CHARGING_SOURCES: u8 = 34;
    /// OI mode.
    pub const OI_MODE: u8 = 35;
    /// Requested right velocity.
    pub const REQUESTED_RIGHT_VELOCITY: u8 = 41;
    /// Requested left velocity.
    pub const REQUESTED_LEFT_VELOCITY: u8 = 42;
    /// Left encoder counts.
    pub const LEFT_ENCODER: u8 = 43;
    /// Right encoder counts.
    pub const RIGHT_ENCODER: u8 = 44;
    /// Light bumper bits.
    pub const LIGHT_BUMPER: u8 = 45;
    /// Group of every packet 7-58 (80 bytes).
    pub const GROUP_ALL: u8 = 100;
}

/// Size in bytes of a single (non-group) packet 7-58.
fn single_len(id: u8) -> Option<usize> {
    Some(match id {
        7..=18 | 21 | 24 | 32 | 34..=38 | 45 | 52 | 53 | 58 => 1,
        19 | 20 | 22 | 23 | 25..=31 | 33 | 39..=44 | 46..=51 | 54..=57 => 2,
        _ => return None,
    })
}

/// Whether a single packet's 2-byte value is signed.
fn is_signed(id: u8) -> bool {
    matches!(id, 19 | 20 | 23 | 24 | 39..=42 | 54..=57)
}

/// The single packets a group id stands for.
pub fn group_members(id: u8) -> Option<RangeInclusive<u8>> {
    Some(match id {
        0 => 7..=26,
        1 => 7..=16,
        2 => 17..=20,
        3 => 21..=26,
        4 => 27..=34,
        5 => 35..=42,
        6 => 7..=42,
        100 => 7..=58,
        101 => 43..=58,
        106 => 46..=51,
        107 => 54..=58,
        _ => return None,
    })
}

/// Size in bytes of a packet or group, `None` for an unknown id.
pub fn packet_len(id: u8) -> Option<usize> {
    match group_members(id) {
        Some(r) => Some(r.map(|i| single_len(i).unwrap_or(0)).sum()),
        None => single_len(id),
    }
}

/// Every sensor value the OI reports (packets 7-58), as raw 16-bit values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sensors {
    raw: [u16; 59],
}

impl Default for Sensors {
    fn default() -> Self {
        Self { raw: [0; 59] }
    }
}

impl Sensors {
    /// All zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Raw value of a single packet (0 for unknown ids).
    pub fn get(&self, id: u8) -> u16 {
        self.raw.get(id as usize).copied().unwrap_or(0)
    }

    /// Signed value of a single packet.
    pub fn get_i16(&self, id: u8) -> i16 {
        self.get(id) as i16
    }

    /// Set a single packet's raw value (truncated to one byte for 1-byte packets).
    pub fn set(&mut self, id: u8, value: u16) {
        if let (Some(len), Some(slot)) = (single_len(id), self.raw.get_mut(id as usize)) {
            *slot = if len == 1 { value & 0xFF } else { value };
        }
    }

    /// Append the packet (or group) `id`'s data bytes; false for an unknown id.
    pub fn encode_packet(&self, id: u8, out: &mut Vec<u8>) -> bool {
        if let Some(r) = group_members(id) {
            for i in r {
                self.encode_packet(i, out);
            }
            return true;
        }
        match single_len(id) {
            Some(1) => out.push(self.get(id) as u8),
            Some(_) => out.extend(self.get(id).to_be_bytes()),
            None => return false,
        }
        true
    }

    /// Store the data of packet (or group) `id`; `data` must have exactly its size.
    pub fn decode_packet(&mut self, id: u8, data: &[u8]) -> Result<(), String> {
        let len = packet_len(id).ok_or_else(|| format!("unknown sensor packet id {id}"))?;
        if data.len() != len {
            return Err(format!("packet {id} has {len} bytes, got {}", data.len()));
        }
        let members: Vec<u8> = match group_members(id) {
            Some(r) => r.collect(),
            None => vec![id],
        };
        let mut at = 0;
        for i in members {
            let n = single_len(i).unwrap_or(0);
            let v = match n {
                1 => data[at] as u16,
                _ => u16::from_be_bytes([data[at], data[at + 1]]),
            };
            self.raw[i as usize] = v;
            at += n;
        }
        Ok(())
    }

    /// Bump right (bit 0 of packet 7).
    pub fn bump_right(&self) -> bool {
        self.get(7) & 1 != 0
    }
    /// Bump left (bit 1).
    pub fn bump_left(&self) -> bool {
        self.get(7) & 2 != 0
    }
    /// Wheel drop right (bit 2).
    pub fn wheel_drop_right(&self) -> bool {
        self.get(7) & 4 != 0
    }
    /// Wheel drop left (bit 3).
    pub fn wheel_drop_left(&self) -> bool {
        self.get(7) & 8 != 0
    }
    /// Any bump.
    pub fn any_bump(&self) -> bool {
        self.get(7) & 3 != 0
    }
    /// Any wheel drop.
    pub fn any_wheel_drop(&self) -> bool {
        self.get(7) & 12 != 0
    }
    /// Cliffs left, front left, front right, right (packets 9-12).
    pub fn cliffs(&self) -> [bool; 4] {
        [9, 10, 11, 12].map(|i| self.get(i) != 0)
    }
    /// Any cliff.
    pub fn any_cliff(&self) -> bool {
        self.cliffs().iter().any(|&c| c)
    }
    /// Raw OI mode (packet 35), as reported.
    pub fn oi_mode_raw(&self) -> u8 {
        self.get(35) as u8
    }
    /// Requested right velocity (mm/s, packet 41).
    pub fn requested_right(&self) -> i16 {
        self.get_i16(41)
    }
    /// Requested left velocity (mm/s, packet 42).
    pub fn requested_left(&self) -> i16 {
        self.get_i16(42)
    }
    /// Left encoder counts (packet 43, wraps).
    pub fn left_encoder(&self) -> u16 {
        self.get(43)
    }
    /// Right encoder counts (packet 44, wraps).
    pub fn right_encoder(&self) -> u16 {
        self.get(44)
    }
    /// Light bumper bits (packet 45).
    pub fn light_bumper(&self) -> u8 {
        self.get(45) as u8
    }
    /// Charging sources available (packet 34): bit 0 internal charger, bit 1 home base.
    pub fn charging_sources(&self) -> u8 {
        self.get(34) as u8
    }
    /// A signed value in SI-friendly form: the packet's value as i32, honouring signedness.
    pub fn value(&self, id: u8) -> i32 {
        if is_signed(id) {
            self.get_i16(id) as i32
        } else {
            self.get(id) as i32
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

    #[test]
    fn decoder_round_trips_and_waits_for_data() {
        let cmds = vec![
            Command::Start,
            Command::Safe,
            Command::Song {
                number: 0,
                notes: vec![(70, 0)],
            },
            Command::Play(0),
            Command::drive(-200, 500),
            Command::drive(200, 32767),
            Command::drive(10, -1),
            Command::drive_direct(200, -200),
            Command::drive_pwm(-255, 255),
            Command::Stream(vec![7, 43, 44]),
            Command::QueryList(vec![]),
            Command::PauseResume(true),
            Command::Sensors(100),
            Command::Leds {
                bits: 1,
                color: 2,
                intensity: 3,
            },
            Command::Baud(BAUD_19200),
            Command::Stop,
        ];
        let bytes: Vec<u8> = cmds.iter().flat_map(|c| c.encode()).collect();
        let mut d = CommandDecoder::new();
        assert_eq!(d.feed(&bytes), cmds);
        // split at every boundary
        for cut in 0..bytes.len() {
            let mut d = CommandDecoder::new();
            let mut out = d.feed(&bytes[..cut]);
            out.extend(d.feed(&bytes[cut..]));
            assert_eq!(out, cmds, "cut at {cut}");
        }
        // a partial Drive Direct eats the next opcode as data
        let mut d = CommandDecoder::new();
        assert!(d.feed(&[145, 0, 200]).is_empty());
        assert!(d.is_partial());
        assert_eq!(
            d.feed(&[128, 131]),
            vec![Command::DriveDirect {
                right: 200,
                left: -32637
            }]
        );
        // unknown opcodes and zeros are ignored
        let mut d = CommandDecoder::new();
        assert_eq!(d.feed(&[0, 0, 1, 128]), vec![Command::Start]);
        assert_eq!(d.ignored(), 3);
    }

    #[test]
    fn packet_sizes_and_groups() {
        assert_eq!(packet_len(100), Some(80));
        assert_eq!(packet_len(0), Some(26));
        assert_eq!(packet_len(6), Some(52));
        assert_eq!(packet_len(101), Some(28));
        assert_eq!(packet_len(7), Some(1));
        assert_eq!(packet_len(43), Some(2));
        assert_eq!(packet_len(59), None);
        assert_eq!(packet_len(1), Some(10));
        assert_eq!(packet_len(107), Some(9));
        let mut s = Sensors::new();
        s.set(7, 3);
        s.set(43, 1000);
        s.set(44, (-1000i16) as u16);
        s.set(35, 2);
        let mut out = Vec::new();
        assert!(s.encode_packet(100, &mut out));
        assert_eq!(out.len(), 80);
        assert_eq!(out[0], 3);
        // packet 43 sits after 7..=42 (52 bytes)
        assert_eq!(&out[52..56], &[3, 232, 252, 24]);
        let mut t = Sensors::new();
        t.decode_packet(100, &out).unwrap();
        assert_eq!(t, s);
        assert!(t.bump_left() && t.bump_right() && !t.any_wheel_drop());
        assert_eq!(t.left_encoder(), 1000);
        assert_eq!(t.right_encoder() as i16, -1000);
        assert!(t.decode_packet(100, &out[..79]).is_err());
        assert!(t.decode_packet(200, &[]).is_err());
        s.set(7, 0x1FF);
        assert_eq!(s.get(7), 0xFF);
    }
}
