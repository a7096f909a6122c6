//! `pamkit emulate create2|gripper`: the binary prints a pseudo-terminal path that the drivers use.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pamkit::robot::{BaseDriver, Create2Config, Create2Driver, GraspState, GripperDriver, GripperRequest};

const WAIT: Duration = Duration::from_secs(20);

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Start the binary and return the child and a receiver of its stdout lines.
fn spawn(args: &[&str]) -> (Killed, mpsc::Receiver<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let out = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (Killed(child), rx)
}

fn path_from(rx: &mpsc::Receiver<String>) -> String {
    let line = rx.recv_timeout(WAIT).expect("the emulator printed its path");
    line.rsplit(' ').next().unwrap().to_string()
}

#[test]
fn create2_emulator_binary_is_driven_by_the_driver() {
    let (_child, rx) = spawn(&[
        "emulate",
        "create2",
        "--scene",
        "scenes/bedside.yaml",
        "--duration",
        "30",
    ]);
    let path = path_from(&rx);
    assert!(path.starts_with("/dev/"), "{path}");
    let mut cfg = Create2Config::new(path, 115_200);
    cfg.settle = Duration::from_millis(2);
    // not a link test: a loaded machine must not pass for a lost link
    cfg.link_timeout = Duration::from_secs(1);
    let mut d = Create2Driver::open(cfg).unwrap();
    let end = Instant::now() + WAIT;
    while !d.ready() {
        assert!(Instant::now() < end, "{:?}", d.state());
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    d.drive(0.1, 0.1).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    d.poll().unwrap();
    assert!(d.state().odometry[0] > 0.005, "{:?}", d.state().odometry);
    d.shutdown().unwrap();
}

#[test]
fn create2_emulator_binary_injects_faults() {
    let (_child, rx) = spawn(&[
        "emulate",
        "create2",
        "--fault",
        "passive",
        "--fault-every",
        "0.5",
        "--duration",
        "30",
    ]);
    let mut cfg = Create2Config::new(path_from(&rx), 115_200);
    cfg.settle = Duration::from_millis(2);
    // not a link test: a loaded machine must not pass for a lost link
    cfg.link_timeout = Duration::from_secs(1);
    let mut d = Create2Driver::open(cfg).unwrap();
    let end = Instant::now() + WAIT;
    while d.state().fault.is_none() {
        assert!(Instant::now() < end, "{:?}", d.state());
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(matches!(
        d.state().fault,
        Some(pamkit::robot::StopReason::FellBack { .. })
    ));
    let line = rx.recv_timeout(WAIT).unwrap();
    assert!(line.contains("FallToPassive"), "{line}");
}

#[test]
fn unknown_fault_is_an_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_pamkit"))
        .args(["emulate", "create2", "--fault", "gremlins", "--duration", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown fault `gremlins`"));
}

#[test]
fn gripper_emulator_binary() {
    let (_child, rx) = spawn(&["emulate", "gripper", "--load", "7.5", "--duration", "30"]);
    let mut g = GripperDriver::open(&path_from(&rx), 115_200, 2.0).unwrap();
    g.send(GripperRequest::Close).unwrap();
    g.wait_for_state(GraspState::Holding, WAIT).unwrap();
    assert_eq!(g.force.unwrap().0, 15.0, "scale 2 applied to 7.5");
}
