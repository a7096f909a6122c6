//! The emulator thread's loop ([`run`]): read what the client sent (on a simulated clock: wait for the
//! turn, then read all it sent), decode and apply each command, step the robot, and send a stream
//! frame every [`STREAM_PERIOD`], corrupted over the byte budget or by an injected fault, with the
//! injected ASCII noise and link losses.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::command::apply;
use super::model::{sensors_of, step, Model};
use super::{EmulatorConfig, EmulatorState, STREAM_PERIOD};
use crate::robot::clock::Participant;
use crate::robot::create2::mode::Mode;
use crate::robot::create2::oi::CommandDecoder;
use crate::robot::create2::stream::{encode_frame, frame_size};
use crate::robot::pty::PtyPair;

fn corrupt(frame: &mut Vec<u8>, s: &mut EmulatorState, rng: &mut StdRng) {
    if s.bit_flips > 0 && !frame.is_empty() {
        s.bit_flips -= 1;
        let i = rng.random_range(0..frame.len());
        frame[i] ^= 1 << rng.random_range(0..8);
    }
    if s.drop_bytes > 0 && !frame.is_empty() {
        s.drop_bytes -= 1;
        let i = rng.random_range(0..frame.len());
        frame.remove(i);
    }
}

pub(super) fn run(
    mut pty: PtyPair,
    cfg: EmulatorConfig,
    part: Option<Participant>,
    shared: Arc<Mutex<EmulatorState>>,
    stop: Arc<AtomicBool>,
) {
    let clock = part.as_ref().map(|p| p.clock()).unwrap_or_default();
    let mut m = Model {
        metres_per_count: std::f64::consts::PI * cfg.wheel_diameter / cfg.counts_per_rev,
        rng: StdRng::seed_from_u64(cfg.seed),
        cfg,
    };
    let budget = (m.cfg.baud as usize * 15) / 10_000;
    let mut decoder = CommandDecoder::new();
    let mut buf = [0u8; 512];
    let mut last = clock.now();
    let mut next_frame = clock.now() + STREAM_PERIOD;
    while !stop.load(Ordering::SeqCst) {
        // on a simulated clock: wait for the turn, then run up to the time it gives
        let Some((tick, read)) = pty.turn(part.as_ref(), &stop, &mut buf) else {
            break;
        };
        let n = match read {
            Ok(n) => n,
            Err(_) => {
                std::thread::sleep(Duration::from_millis(2));
                0
            }
        };
        let arrived = tick.unwrap_or_else(Instant::now);
        let mut out = Vec::new();
        {
            let mut s = shared.lock().unwrap_or_else(|p| p.into_inner());
            let silent = s.silent_until.is_some_and(|t| arrived < t);
            if !silent {
                for &b in &buf[..n] {
                    if let Some(cmd) = decoder.push(b) {
                        apply(&cmd, &mut s, &m, &mut out, arrived);
                        if s.received.len() >= 100_000 {
                            s.received.drain(..10_000);
                        }
                        s.received.push((arrived, cmd));
                    }
                }
            }
            let now = tick.unwrap_or_else(Instant::now);
            let dt = now.duration_since(last).as_secs_f64().min(0.1);
            last = now;
            step(&mut s, &m, dt, now);
            if now >= next_frame {
                next_frame += STREAM_PERIOD;
                if next_frame < now {
                    next_frame = now + STREAM_PERIOD;
                }
                if !silent && !s.stream.is_empty() && !s.paused && s.mode != Mode::Off {
                    if s.ascii_lines > 0 {
                        s.ascii_lines -= 1;
                        out.extend(b"bat:   min 0  sec 12  mV 15996  mA -204  tenths-deg-C 272  mAH 2512  state 5\r\n");
                    }
                    let sensors = sensors_of(&s, &m, now);
                    if let Some(mut frame) = encode_frame(&s.stream, &sensors) {
                        if frame_size(&s.stream).unwrap_or(0) > budget {
                            // over the byte budget the real stream corrupts
                            let i = m.rng.random_range(0..frame.len());
                            frame[i] = frame[i].wrapping_add(1);
                        }
                        corrupt(&mut frame, &mut s, &mut m.rng);
                        out.extend(frame);
                        s.frames_sent += 1;
                    }
                }
            }
            if silent {
                out.clear();
            }
        }
        if let Some(p) = &part {
            if !out.is_empty() {
                pty.write_delivered(&out);
            }
            p.done();
            continue;
        }
        if !out.is_empty() {
            pty.write_lossy(&out);
        }
        if n == 0 {
            // read_some waited up to 2 ms already
            continue;
        }
    }
}
