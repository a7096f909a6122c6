//! The pose-feed line parser never panics and only yields finite poses.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pamkit::robot::pose_feed::parse_line;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for line in text.split('\n') {
        if let Ok(Some(p)) = parse_line(line) {
            assert!(p.t.is_finite() && p.x.is_finite() && p.y.is_finite() && p.theta.is_finite());
        }
    }
});
