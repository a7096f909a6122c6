//! Sensor packets: the ids the driver uses ([`packet`]), sizes and groups ([`packet_len`],
//! [`group_members`]), and [`Sensors`], a store of every packet 7-58 with big-endian encoding and
//! decoding and typed accessors.

use std::ops::RangeInclusive;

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
