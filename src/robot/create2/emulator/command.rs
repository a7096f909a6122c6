//! What the emulator does with each command it receives ([`apply`]): the mode machine, Drive, Drive
//! Direct and Drive PWM on the wheels, Stop and Reset (with the boot banner), the answers to Sensors
//! and Query List, and Stream and Pause/Resume.

use std::time::Instant;

use super::model::{sensors_of, Model};
use super::EmulatorState;
use crate::robot::create2::oi::{packet_len, Command, Radius};

const BANNER: &[u8] = b"bl-start\r\nSTR730\r\nbootloader id: #x47186549 82ECCFFF\r\nbootloader info rev: #xF000\r\nbootloader rev: #x0001\r\n2007-05-14-1715-L   \r\nRoomba by iRobot!\r\nstr730\r\n2012-03-22-1549-L   \r\nbattery-current-zero 252\r\n";

pub(super) fn apply(cmd: &Command, s: &mut EmulatorState, m: &Model, out: &mut Vec<u8>, now: Instant) {
    let before = s.mode;
    s.mode = s.mode.after(cmd);
    if !s.mode.drives() && before.drives() {
        s.wheels = [0.0; 2];
        s.requested = [0; 2];
    }
    let b = m.cfg.wheel_base * 1000.0;
    match cmd {
        Command::Stop | Command::Reset => {
            s.stream.clear();
            s.wheels = [0.0; 2];
            s.requested = [0; 2];
            if matches!(cmd, Command::Reset) {
                out.extend(BANNER);
            }
        }
        Command::Drive { velocity, radius } if s.mode.drives() => {
            let v = *velocity as f64;
            let (l, r) = match radius {
                Radius::Straight => (v, v),
                Radius::SpinClockwise => (v, -v),
                Radius::SpinCounterClockwise => (-v, v),
                Radius::Turn(rad) => {
                    let rad = *rad as f64;
                    (v * (rad - b / 2.0) / rad, v * (rad + b / 2.0) / rad)
                }
            };
            let clamp = |x: f64| x.clamp(-500.0, 500.0);
            s.requested = [clamp(l) as i16, clamp(r) as i16];
            s.wheels = [clamp(l) / 1000.0, clamp(r) / 1000.0];
        }
        Command::DriveDirect { right, left } if s.mode.drives() => {
            let (l, r) = ((*left).clamp(-500, 500), (*right).clamp(-500, 500));
            s.requested = [l, r];
            s.wheels = [l as f64 / 1000.0, r as f64 / 1000.0];
        }
        Command::DrivePwm { right, left } if s.mode.drives() => {
            let f = |p: i16| p.clamp(-255, 255) as f64 / 255.0 * 0.5;
            s.requested = [0, 0];
            s.wheels = [f(*left), f(*right)];
        }
        Command::Sensors(id) => {
            let sensors = sensors_of(s, m, now);
            sensors.encode_packet(*id, out);
        }
        Command::QueryList(ids) => {
            let sensors = sensors_of(s, m, now);
            for id in ids {
                sensors.encode_packet(*id, out);
            }
        }
        Command::Stream(ids) => {
            s.stream = ids.iter().copied().filter(|&i| packet_len(i).is_some()).collect();
            s.paused = false;
        }
        Command::PauseResume(resume) => s.paused = !resume,
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::StdRng;
    use rand::SeedableRng;

    use super::super::{Create2Emulator, EmulatorConfig};
    use super::*;
    use crate::robot::create2::mode::Mode;

    #[test]
    fn drive_radius_model() {
        let m = Model {
            cfg: EmulatorConfig::default(),
            rng: StdRng::seed_from_u64(0),
            metres_per_count: 1.0,
        };
        let mut s = Create2Emulator::spawn(EmulatorConfig::default()).unwrap().state();
        s.mode = Mode::Safe;
        let mut out = Vec::new();
        apply(&Command::drive(200, 500), &mut s, &m, &mut out, Instant::now());
        // left slower than right on a left turn
        assert!(s.wheels[0] < s.wheels[1] && s.wheels[0] > 0.0);
        apply(&Command::drive(-200, 32767), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [-0.2, -0.2]);
        apply(&Command::drive_pwm(255, -255), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [-0.5, 0.5]);
        apply(&Command::Start, &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [0.0, 0.0]);
        apply(&Command::drive_direct(100, 100), &mut s, &m, &mut out, Instant::now());
        assert_eq!(s.wheels, [0.0, 0.0], "Passive ignores motion");
        apply(&Command::Sensors(100), &mut s, &m, &mut out, Instant::now());
        assert_eq!(out.len(), 80);
    }
}
