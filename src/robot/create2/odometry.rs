//! Odometry from the wheel encoders (packets 43 and 44), which wrap around at 16 bits.
//!
//! Distance (19) and angle (20) are wrong on several firmware versions, so the pose is integrated
//! from encoder differences: 508.8 counts per wheel turn, 72 mm wheels, 235 mm between them (all taken
//! from the robot file). Encoders count in the commanded direction, so the tracker, not odometry, is
//! the truth for poses; odometry serves as a check and for the emulator.

use crate::describe::Base;

/// Encoder-based dead reckoning of a differential-drive base.
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    metres_per_count: f64,
    wheel_base: f64,
    last: Option<(u16, u16)>,
    /// Pose `[x, y, heading]` (m, m, rad) since the first reading.
    pub pose: [f64; 3],
    /// Path length of the left and right wheels (m, signed).
    pub wheel_travel: [f64; 2],
}

/// Signed counts between two wrapping encoder readings (the short way round).
pub fn encoder_delta(previous: u16, now: u16) -> i32 {
    now.wrapping_sub(previous) as i16 as i32
}

impl Odometry {
    /// From the robot file's base: wheel diameter, counts per turn and wheel base.
    pub fn from_base(base: &Base) -> Self {
        Self::new(base.wheel_diameter, base.counts_per_rev, base.wheel_base)
    }

    /// From wheel diameter (m), counts per wheel turn and wheel base (m).
    pub fn new(wheel_diameter: f64, counts_per_rev: f64, wheel_base: f64) -> Self {
        Self {
            metres_per_count: std::f64::consts::PI * wheel_diameter / counts_per_rev,
            wheel_base,
            last: None,
            pose: [0.0; 3],
            wheel_travel: [0.0; 2],
        }
    }

    /// The Create 2's geometry: 72 mm wheels, 508.8 counts per turn, 235 mm wheel base.
    pub fn create2() -> Self {
        Self::new(0.072, 508.8, 0.235)
    }

    /// Metres a wheel travels per encoder count.
    pub fn metres_per_count(&self) -> f64 {
        self.metres_per_count
    }

    /// Forget the last reading (after a reconnect the counts may have jumped).
    pub fn reset_reference(&mut self) {
        self.last = None;
    }

    /// Take a reading of the left and right encoders; returns the (left, right) wheel travel (m)
    /// since the previous one (zero for the first).
    pub fn update(&mut self, left: u16, right: u16) -> (f64, f64) {
        let Some((l0, r0)) = self.last.replace((left, right)) else {
            return (0.0, 0.0);
        };
        let dl = encoder_delta(l0, left) as f64 * self.metres_per_count;
        let dr = encoder_delta(r0, right) as f64 * self.metres_per_count;
        self.integrate(dl, dr);
        (dl, dr)
    }

    /// Advance the pose by a left and right wheel travel (m), midpoint heading.
    pub fn integrate(&mut self, dl: f64, dr: f64) {
        let ds = 0.5 * (dl + dr);
        let dth = (dr - dl) / self.wheel_base;
        let mid = self.pose[2] + 0.5 * dth;
        self.pose[0] += ds * mid.cos();
        self.pose[1] += ds * mid.sin();
        self.pose[2] = wrap_angle(self.pose[2] + dth);
        self.wheel_travel[0] += dl;
        self.wheel_travel[1] += dr;
    }
}

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut r = a % t;
    if r > std::f64::consts::PI {
        r -= t;
    } else if r <= -std::f64::consts::PI {
        r += t;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_around() {
        assert_eq!(encoder_delta(65530, 4), 10);
        assert_eq!(encoder_delta(4, 65530), -10);
        assert_eq!(encoder_delta(1000, 1000), 0);
        assert_eq!(encoder_delta(0, 32767), 32767);
    }

    #[test]
    fn one_wheel_turn_forward_across_the_wrap() {
        let mut o = Odometry::create2();
        o.update(65000, 65000);
        // 508.8 counts ~ one turn: 509 counts
        let (l, r) = o.update(65000u16.wrapping_add(509), 65000u16.wrapping_add(509));
        let turn = std::f64::consts::PI * 0.072 * 509.0 / 508.8;
        assert!((l - turn).abs() < 1e-12 && (r - turn).abs() < 1e-12);
        assert!((o.pose[0] - turn).abs() < 1e-12);
        assert!(o.pose[1].abs() < 1e-12 && o.pose[2].abs() < 1e-12);
    }

    #[test]
    fn spin_in_place() {
        let mut o = Odometry::create2();
        o.update(0, 0);
        // a half turn of the base: each wheel travels pi * b / 2
        let counts = (std::f64::consts::PI * 0.235 / 2.0 / o.metres_per_count()).round() as i32;
        let mut l = 0u16;
        let mut r = 0u16;
        for _ in 0..counts {
            l = l.wrapping_sub(1);
            r = r.wrapping_add(1);
            o.update(l, r);
        }
        assert!((o.pose[2].abs() - std::f64::consts::PI).abs() < 0.01, "{:?}", o.pose);
        assert!(o.pose[0].abs() < 1e-3 && o.pose[1].abs() < 1e-3);
    }

    #[test]
    fn angle_wrap() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
    }
}
