//! The emulated robot's body: the differential-drive model with its encoders ([`step`]), the bumpers
//! against the scene's obstacles and walls ([`Model`]), and what its sensors read ([`sensors_of`]).

use std::time::Instant;

use rand::rngs::StdRng;

use super::{fall_back, EmulatorConfig, EmulatorState};
use crate::robot::create2::odometry::Odometry;
use crate::robot::create2::oi::Sensors;

pub(super) struct Model {
    pub(super) cfg: EmulatorConfig,
    pub(super) rng: StdRng,
    pub(super) metres_per_count: f64,
}

impl Model {
    fn free(&self, p: [f64; 2]) -> bool {
        match &self.cfg.scene {
            Some(sc) => sc.is_free(p),
            None => true,
        }
    }

    /// Bumper contact at a pose: probes at the footprint's rim, 30 degrees left and right of ahead.
    fn contact(&self, pose: [f64; 3]) -> [bool; 2] {
        let r = self.cfg.radius + 0.005;
        let probe = |a: f64| [pose[0] + r * (pose[2] + a).cos(), pose[1] + r * (pose[2] + a).sin()];
        let ahead = !self.free(probe(0.0));
        [!self.free(probe(0.5)) || ahead, !self.free(probe(-0.5)) || ahead]
    }
}

pub(super) fn sensors_of(s: &EmulatorState, m: &Model, now: Instant) -> Sensors {
    let mut x = Sensors::new();
    let (mut bl, mut br) = (s.contact[0], s.contact[1]);
    if let Some((until, l, r)) = s.bump_until {
        if now < until {
            bl |= l;
            br |= r;
        }
    }
    let dropped = s.drop_until.is_some_and(|t| now < t);
    let bits = u16::from(br) | u16::from(bl) << 1 | if dropped { 12 } else { 0 };
    x.set(7, bits);
    if s.cliff_until.is_some_and(|t| now < t) {
        x.set(10, 1);
    }
    if s.charger_until.is_some_and(|t| now < t) {
        x.set(34, 2);
        x.set(21, 2);
    }
    x.set(35, (s.mode.code() + u8::from(s.mode_one_high)) as u16);
    x.set(41, s.requested[1] as u16);
    x.set(42, s.requested[0] as u16);
    x.set(43, (s.encoders[0].round() as i64).rem_euclid(65536) as u16);
    x.set(44, (s.encoders[1].round() as i64).rem_euclid(65536) as u16);
    x.set(22, 16_000);
    x.set(25, 2_500);
    x.set(26, 2_700);
    x.set(24, 25);
    let _ = m;
    x
}

pub(super) fn step(s: &mut EmulatorState, m: &Model, dt: f64, now: Instant) {
    // Safe mode falls back on a wheel drop, or a cliff while driving forward
    let dropped = s.drop_until.is_some_and(|t| now < t);
    let cliff = s.cliff_until.is_some_and(|t| now < t);
    let forward = s.wheels[0] + s.wheels[1] > 0.0;
    let charger = s.charger_until.is_some_and(|t| now < t);
    let next = s.mode.after_event(cliff && forward, dropped, charger);
    if next != s.mode {
        fall_back(s);
    }
    if dropped {
        s.wheels = [0.0; 2];
    }
    let [l, r] = s.wheels;
    s.encoders[0] += l * dt / m.metres_per_count;
    s.encoders[1] += r * dt / m.metres_per_count;
    let mut o = Odometry::new(1.0, 1.0, m.cfg.wheel_base);
    o.pose = s.pose;
    o.integrate(l * dt, r * dt);
    let blocked = |p: [f64; 3]| {
        let c = m.contact(p);
        c[0] || c[1]
    };
    // moving into an obstacle is blocked (the encoders still count)
    let toward = (o.pose[0] - s.pose[0]) * s.pose[2].cos() + (o.pose[1] - s.pose[1]) * s.pose[2].sin() > 0.0;
    if blocked(o.pose) && toward {
        // the bumper is pressed by the attempt; the robot stays where it was
        s.pose[2] = o.pose[2];
        s.contact = m.contact(o.pose);
    } else {
        s.pose = o.pose;
        s.contact = m.contact(s.pose);
    }
}
