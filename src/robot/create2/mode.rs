//! The OI mode machine: how commands and events move the robot between Off, Passive, Safe and Full
//! (the emulator's side), and a tracker that reads packet 35 back (the driver's side), copes with
//! firmware that reports the mode one too high, and notices the automatic fall back from Safe to
//! Passive.

use super::oi::Command;

/// OI mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Off: only Start is heard.
    #[default]
    Off,
    /// Passive: sensors only, actuator commands ignored.
    Passive,
    /// Safe: actuators on, stops itself on cliff (driving forward), wheel drop, charger.
    Safe,
    /// Full: actuators on, no built-in stops.
    Full,
}

impl Mode {
    /// The value of packet 35 (0 Off, 1 Passive, 2 Safe, 3 Full).
    pub fn code(self) -> u8 {
        match self {
            Mode::Off => 0,
            Mode::Passive => 1,
            Mode::Safe => 2,
            Mode::Full => 3,
        }
    }

    /// The mode with this packet-35 value.
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => Mode::Off,
            1 => Mode::Passive,
            2 => Mode::Safe,
            3 => Mode::Full,
            _ => return None,
        })
    }

    /// Whether the robot acts on motion commands in this mode.
    pub fn drives(self) -> bool {
        matches!(self, Mode::Safe | Mode::Full)
    }

    /// The mode after the robot receives `cmd` in mode `self`.
    pub fn after(self, cmd: &Command) -> Mode {
        match (self, cmd) {
            (_, Command::Start) => Mode::Passive,
            (_, Command::Stop | Command::Reset) => Mode::Off,
            (Mode::Off, _) => Mode::Off,
            (_, Command::Safe) => Mode::Safe,
            (_, Command::Full) => Mode::Full,
            (m, _) => m,
        }
    }

    /// The mode after a safety event in mode `self`: Safe falls back to Passive on a cliff while
    /// driving forward, a wheel drop, or the charger; Full and the others do not change.
    pub fn after_event(self, cliff_while_forward: bool, wheel_drop: bool, charger: bool) -> Mode {
        if self == Mode::Safe && (cliff_while_forward || wheel_drop || charger) {
            Mode::Passive
        } else {
            self
        }
    }
}

/// What a mode report means to the driver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeReport {
    /// The robot is in the mode the driver put it in.
    AsExpected(Mode),
    /// The robot fell back from Safe or Full (to Passive or Off) by itself.
    FellBack {
        /// Where the driver put it.
        expected: Mode,
        /// Where it is.
        actual: Mode,
    },
    /// Another mode than expected (still settling after a command, or out of range).
    Unexpected {
        /// Raw packet-35 value.
        raw: u8,
    },
}

/// Reads packet 35 back against the mode the driver last commanded.
///
/// Some firmware reports the mode one too high (1 Off ... 4 Full). The tracker learns the offset:
/// a report of 4 proves it, and so do two reports in a row one above the commanded mode (a driver
/// never commands two modes apart). Once learned as one high it never goes back, so a fall back to
/// Passive reported as 2 cannot pass for Safe. Right after a mode command the first reports may still
/// show the old mode: a fall back is only reported once the commanded mode has been seen
/// ([`ModeTracker::settled`]).
#[derive(Debug, Clone, Default)]
pub struct ModeTracker {
    expected: Mode,
    offset: Option<u8>,
    one_high_seen: u8,
    settled: bool,
    /// The last mode decoded.
    pub last: Option<Mode>,
}

impl ModeTracker {
    /// A tracker expecting Off.
    pub fn new() -> Self {
        Self::default()
    }

    /// The mode the driver last commanded.
    pub fn expected(&self) -> Mode {
        self.expected
    }

    /// Whether the commanded mode has been reported since it was commanded.
    pub fn settled(&self) -> bool {
        self.settled
    }

    /// Record a command sent.
    pub fn commanded(&mut self, cmd: &Command) {
        let next = self.expected.after(cmd);
        if next != self.expected || matches!(cmd, Command::Start | Command::Safe | Command::Full) {
            self.settled = false;
        }
        self.expected = next;
    }

    /// Whether the firmware has been found to report one too high.
    pub fn reports_one_high(&self) -> Option<bool> {
        self.offset.map(|o| o == 1)
    }

    /// Interpret a packet-35 value.
    pub fn report(&mut self, raw: u8) -> ModeReport {
        let e = self.expected.code();
        if raw == 4 {
            self.offset = Some(1);
        }
        let mut provisional = false;
        if raw == e + 1 && self.offset != Some(1) {
            self.one_high_seen = self.one_high_seen.saturating_add(1);
            if self.one_high_seen >= 2 {
                self.offset = Some(1);
            } else {
                provisional = true;
            }
        } else {
            self.one_high_seen = 0;
            if raw == e && self.offset.is_none() && self.expected != Mode::Off {
                self.offset = Some(0);
            }
        }
        let decoded = if provisional {
            Some(self.expected)
        } else {
            raw.checked_sub(self.offset.unwrap_or(0)).and_then(Mode::from_code)
        };
        let Some(mode) = decoded else {
            return ModeReport::Unexpected { raw };
        };
        self.last = Some(mode);
        if mode == self.expected {
            self.settled = true;
            ModeReport::AsExpected(mode)
        } else if self.settled && self.expected.drives() && !mode.drives() {
            ModeReport::FellBack {
                expected: self.expected,
                actual: mode,
            }
        } else {
            ModeReport::Unexpected { raw }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn machine() {
        let m = Mode::Off;
        assert_eq!(m.after(&Command::Safe), Mode::Off);
        let m = m.after(&Command::Start);
        assert_eq!(m, Mode::Passive);
        let m = m.after(&Command::Safe);
        assert_eq!(m, Mode::Safe);
        assert!(m.drives());
        assert_eq!(m.after(&Command::Full), Mode::Full);
        assert_eq!(m.after(&Command::Start), Mode::Passive);
        assert_eq!(m.after(&Command::Stop), Mode::Off);
        assert_eq!(m.after(&Command::Reset), Mode::Off);
        assert_eq!(m.after(&Command::stop_wheels()), Mode::Safe);
        assert_eq!(Mode::Safe.after_event(true, false, false), Mode::Passive);
        assert_eq!(Mode::Safe.after_event(false, true, false), Mode::Passive);
        assert_eq!(Mode::Safe.after_event(false, false, true), Mode::Passive);
        assert_eq!(Mode::Full.after_event(true, true, true), Mode::Full);
        assert_eq!(Mode::Safe.after_event(false, false, false), Mode::Safe);
        for c in 0..4 {
            assert_eq!(Mode::from_code(c).unwrap().code(), c);
        }
        assert_eq!(Mode::from_code(4), None);
    }

    #[test]
    fn tracker_plain_firmware() {
        let mut t = ModeTracker::new();
        t.commanded(&Command::Start);
        t.commanded(&Command::Safe);
        assert_eq!(t.report(2), ModeReport::AsExpected(Mode::Safe));
        assert_eq!(t.reports_one_high(), Some(false));
        assert_eq!(
            t.report(1),
            ModeReport::FellBack {
                expected: Mode::Safe,
                actual: Mode::Passive
            }
        );
    }

    #[test]
    fn tracker_one_high_firmware() {
        let mut t = ModeTracker::new();
        t.commanded(&Command::Start);
        t.commanded(&Command::Safe);
        assert_eq!(t.report(3), ModeReport::AsExpected(Mode::Safe));
        assert_eq!(t.report(3), ModeReport::AsExpected(Mode::Safe));
        assert_eq!(t.reports_one_high(), Some(true));
        // the fall back to Passive is reported as 2 by this firmware
        assert_eq!(
            t.report(2),
            ModeReport::FellBack {
                expected: Mode::Safe,
                actual: Mode::Passive
            }
        );
        let mut t = ModeTracker::new();
        t.commanded(&Command::Start);
        t.commanded(&Command::Full);
        assert_eq!(t.report(4), ModeReport::AsExpected(Mode::Full));
        assert_eq!(t.reports_one_high(), Some(true));
    }

    #[test]
    fn tracker_garbage_values() {
        let mut t = ModeTracker::new();
        t.commanded(&Command::Start);
        t.commanded(&Command::Safe);
        assert_eq!(t.report(200), ModeReport::Unexpected { raw: 200 });
    }

    #[test]
    fn no_false_fall_back_while_settling() {
        let mut t = ModeTracker::new();
        t.commanded(&Command::Start);
        assert_eq!(t.report(1), ModeReport::AsExpected(Mode::Passive));
        t.commanded(&Command::Safe);
        // a frame still in flight shows Passive: not a fall back yet
        assert_eq!(t.report(1), ModeReport::Unexpected { raw: 1 });
        assert!(!t.settled());
        assert_eq!(t.report(2), ModeReport::AsExpected(Mode::Safe));
        assert!(t.settled());
        assert!(matches!(t.report(1), ModeReport::FellBack { .. }));
    }
}
