//! The faults the emulator injects on request ([`Fault`]), with their CLI names.

use std::time::Duration;

/// A fault to inject.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// Flip one random bit in each of the next `frames` stream frames.
    BitFlips {
        /// How many frames.
        frames: u32,
    },
    /// Drop one random byte from each of the next `frames` stream frames.
    DropBytes {
        /// How many frames.
        frames: u32,
    },
    /// Print `lines` ASCII status lines between frames, as a charging robot does.
    AsciiNoise {
        /// How many lines.
        lines: u32,
    },
    /// Go silent for `duration`: nothing sent, everything received discarded (a pulled cable).
    LinkLoss {
        /// How long.
        duration: Duration,
    },
    /// Fall back to Passive (motors stop) as Safe mode does on a cliff, wheel drop or charger.
    FallToPassive,
    /// Report the mode one too high (on) or correctly (off), like some firmware.
    ModeOneHigh(bool),
    /// Press the bumpers (left, right) for `duration`.
    Bump {
        /// Left.
        left: bool,
        /// Right.
        right: bool,
        /// How long.
        duration: Duration,
    },
    /// A cliff under the front left sensor for `duration` (Safe mode falls back if driving forward).
    Cliff {
        /// How long.
        duration: Duration,
    },
    /// Both wheels dropped for `duration` (Safe mode falls back).
    WheelDrop {
        /// How long.
        duration: Duration,
    },
    /// The charger connected (home base) for `duration` (Safe mode falls back; ASCII status lines).
    Charger {
        /// How long.
        duration: Duration,
    },
}

impl Fault {
    /// Parse a CLI name: `bit-flips`, `drop-bytes`, `ascii-noise`, `link-loss`, `passive`, `one-high`,
    /// `bump`, `cliff`, `wheel-drop`.
    pub fn from_name(name: &str) -> Option<Fault> {
        let short = Duration::from_millis(500);
        Some(match name {
            "bit-flips" => Fault::BitFlips { frames: 5 },
            "drop-bytes" => Fault::DropBytes { frames: 5 },
            "ascii-noise" => Fault::AsciiNoise { lines: 5 },
            "link-loss" => Fault::LinkLoss {
                duration: Duration::from_secs(1),
            },
            "passive" => Fault::FallToPassive,
            "one-high" => Fault::ModeOneHigh(true),
            "bump" => Fault::Bump {
                left: true,
                right: true,
                duration: short,
            },
            "cliff" => Fault::Cliff { duration: short },
            "wheel-drop" => Fault::WheelDrop { duration: short },
            "charger" => Fault::Charger { duration: short },
            _ => return None,
        })
    }

    /// The CLI names [`Fault::from_name`] knows.
    pub const NAMES: [&'static str; 10] = [
        "bit-flips",
        "drop-bytes",
        "ascii-noise",
        "link-loss",
        "passive",
        "one-high",
        "bump",
        "cliff",
        "wheel-drop",
        "charger",
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_names_parse() {
        for n in Fault::NAMES {
            assert!(Fault::from_name(n).is_some(), "{n}");
        }
        assert!(Fault::from_name("nope").is_none());
    }
}
