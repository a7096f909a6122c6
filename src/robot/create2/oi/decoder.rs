//! [`CommandDecoder`]: an incremental decoder of the command bytes a client sends, which waits for
//! missing data bytes as the robot does (what the emulator and the pty tests read).

use super::command::{Command, Radius};
use super::opcode;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::create2::oi::BAUD_19200;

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
}
