//! The tracker on loopback UDP: a synthetic NatNet server sends real frame-of-data datagrams (the
//! `natnet` crate's encoder), the NatNet source decodes them, the robot file maps rigid-body ids to
//! robot and object, and a stale feed (the server falls silent, or the object drops out) trips the
//! safety watchdog and stops the emulated Create 2 on the wire. The line feed goes through the same
//! `PoseSource` trait.

use std::time::{Duration, Instant};

use pamkit::describe::{RobotDesc, UpAxis};
use pamkit::robot::pose_feed::PoseFeed;
use pamkit::robot::tracker::natnet_version;
use pamkit::robot::{BodyMap, Command, NatNetServer, NatNetSource, StopReason, Tracker};

mod common;
use common::emulated::{emulated_base, robot, WAIT};

fn natnet_pair(up: UpAxis) -> (NatNetSource, NatNetServer) {
    let v = natnet_version(Some("4.1")).unwrap();
    let src = NatNetSource::bind("127.0.0.1:0".parse().unwrap(), v, up).unwrap();
    let server = NatNetServer::spawn(src.local_addr(), v, up, 120.0).unwrap();
    (src, server)
}

fn wait_both(t: &mut Tracker) {
    let end = Instant::now() + WAIT;
    while t.fresh_since().is_none() {
        assert!(Instant::now() < end, "no poses arrived");
        t.poll();
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn natnet_poses_arrive_and_map_to_robot_and_object() {
    for (version, up) in [("4.1", UpAxis::Y), ("3.0", UpAxis::Z)] {
        let v = natnet_version(Some(version)).unwrap();
        let src = NatNetSource::bind("127.0.0.1:0".parse().unwrap(), v, up).unwrap();
        let server = NatNetServer::spawn(src.local_addr(), v, up, 120.0).unwrap();
        server.set_pose(1, Some([4.5, 5.5, 3.0]));
        server.set_pose(2, Some([2.0, 4.0, 0.7]));
        server.set_pose(7, Some([9.0, 9.0, 0.0])); // another body in the room
        let map = BodyMap::from_robot(&robot().file, "walker").unwrap();
        assert_eq!(map, BodyMap { robot: 1, object: 2 });
        let mut t = Tracker::new(Box::new(src), map);
        wait_both(&mut t);
        let (r, _) = t.robot().unwrap();
        let (o, _) = t.object().unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-5;
        assert!(
            close(r.x, 4.5) && close(r.y, 5.5) && close(r.theta, 3.0),
            "{version}: {r:?}"
        );
        assert!(
            close(o.x, 2.0) && close(o.y, 4.0) && close(o.theta, 0.7),
            "{version}: {o:?}"
        );
        // the object moves east at 0.5 m/s: its velocity comes from the tracker's time stamps. It keeps
        // moving, as a pose that moved once and then stood still gives the velocity 0 to a poll that
        // takes in two frames of the new pose (this thread held up for longer than a frame, as on a
        // busy machine; a fresh-clone CI run failed so)
        let start = Instant::now();
        let end = start + WAIT;
        loop {
            let x = 2.0 + 0.5 * start.elapsed().as_secs_f64();
            server.set_pose(2, Some([x, 4.0, 0.7]));
            t.poll();
            let s = t.state(2).unwrap();
            if s[0] > 2.005 && s[3] > 0.0 {
                assert!(
                    s[3].is_finite() && s[4].abs() < 1e-6 && s[5].abs() < 1e-6,
                    "{version}: {s:?}"
                );
                break;
            }
            assert!(
                Instant::now() < end,
                "{version}: the moving object's velocity never arrived: {s:?}"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(server.state().frames_sent > 0);
    }
}

#[test]
fn the_robot_file_maps_each_object_to_its_body() {
    let text = std::fs::read_to_string("robots/pam.yaml").unwrap().replace(
        "object_body: 2}\n",
        "object_body: 2}\n  bodies: {robot: 3, objects: {walker: 5, bedside_table: 6}}\n",
    );
    assert!(text.contains("bodies"));
    let r = RobotDesc::from_yaml_str(&text, "pam_bodies.yaml").unwrap();
    assert_eq!(
        BodyMap::from_robot(&r.file, "walker").unwrap(),
        BodyMap { robot: 3, object: 5 }
    );
    assert_eq!(
        BodyMap::from_robot(&r.file, "cart").unwrap().object,
        2,
        "falls back to natnet"
    );
    // an object on the robot's body is refused, naming the key
    let bad = text.replace("walker: 5", "walker: 3");
    let e = RobotDesc::from_yaml_str(&bad, "bad.yaml").unwrap_err().to_string();
    assert!(e.contains("tracker.bodies.objects.walker"), "{e}");
    let bad = text.replace("port: 1511", "port: 1511, version: '2.0'");
    let e = RobotDesc::from_yaml_str(&bad, "bad.yaml").unwrap_err().to_string();
    assert!(e.contains("tracker.natnet.version"), "{e}");
}

/// Drive on a fresh feed, break the feed with `fault`, and check that the watchdog stops the base:
/// the fault is due `feed_timeout_ms` after the older of the last robot and object poses arrived.
fn stale_feed_stops(fault: impl FnOnce(&NatNetServer)) {
    let (emu, mut sb) = emulated_base();
    let (src, server) = natnet_pair(UpAxis::Y);
    server.set_pose(1, Some([1.0, 1.0, 0.0]));
    server.set_pose(2, Some([1.5, 1.0, 0.0]));
    let mut t = Tracker::new(Box::new(src), BodyMap::from_robot(&robot().file, "walker").unwrap());
    let start = Instant::now();
    let mut faulted = false;
    let mut fault = Some(fault);
    let event = loop {
        assert!(start.elapsed() < WAIT, "no stop");
        t.feed(&mut sb);
        if sb.latched().is_none() && t.is_fresh(Instant::now(), Duration::from_millis(200)) {
            let _ = sb.command(0.05, 0.05, Instant::now());
        }
        if !faulted && start.elapsed() > Duration::from_millis(400) {
            (fault.take().unwrap())(&server);
            faulted = true;
        }
        if let Some(ev) = sb.tick(Instant::now()).unwrap() {
            break ev;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    assert!(faulted, "stopped before the fault: {:?}", event.reason);
    assert!(
        matches!(event.reason, StopReason::StalePose { limit_ms: 200, .. }),
        "{:?}",
        event.reason
    );
    let due = t.fresh_since().unwrap() + Duration::from_millis(200);
    assert_eq!(event.fault_at, due);
    let wire = emu
        .wait_for(due, WAIT, |c| *c == Command::stop_wheels())
        .expect("a stop on the wire")
        .0;
    println!(
        "stale NatNet feed: stop on the wire {:.1} ms after the feed went stale",
        wire.saturating_duration_since(due).as_secs_f64() * 1e3
    );
    assert!(emu.wait_until(WAIT, |s| s.wheels == [0.0, 0.0]));
    assert!(sb.command(0.05, 0.05, Instant::now()).is_err(), "latched");
}

#[test]
fn a_silent_natnet_server_stops_the_base() {
    stale_feed_stops(|s| s.go_silent(Duration::from_secs(30)));
}

#[test]
fn an_untracked_object_stops_the_base() {
    // the robot's pose keeps coming: the object's alone going stale is enough
    stale_feed_stops(|s| s.set_pose(2, None));
}

#[test]
fn the_line_feed_is_a_pose_source_too() {
    let text = "0.00 1 1.0 1.0 0.0\n0.00 2 1.5 1.0 0.0\n0.10 2 1.6 1.0 0.0\n";
    let feed = PoseFeed::from_reader(std::io::Cursor::new(text.as_bytes().to_vec()));
    let mut t = Tracker::new(Box::new(feed), BodyMap { robot: 1, object: 2 });
    let end = Instant::now() + WAIT;
    while t.ended().is_none() {
        assert!(Instant::now() < end);
        t.poll();
        std::thread::sleep(Duration::from_millis(1));
    }
    t.poll();
    let s = t.state(2).unwrap();
    assert!((s[0] - 1.6).abs() < 1e-12 && (s[3] - 1.0).abs() < 1e-9, "{s:?}");
    assert!(t.fresh_since().is_some());
    assert_eq!(t.ended().unwrap(), "end of the pose feed");
}
