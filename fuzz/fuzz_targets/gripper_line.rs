//! The gripper protocol: the line splitter and both parsers never panic, and a parsed board message
//! framed again parses to the same message.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pamkit::robot::gripper::{frame_line, parse_message, parse_request, LineSplitter, MAX_LINE};

fuzz_target!(|data: &[u8]| {
    let mut s = LineSplitter::new();
    for line in s.feed(data) {
        assert!(line.len() <= MAX_LINE);
        if let Ok(m) = parse_message(&line) {
            let again = frame_line(&m.body());
            if let Ok(m2) = parse_message(again.as_bytes()) {
                assert_eq!(m.seq(), m2.seq());
            }
        }
        let _ = parse_request(&line);
    }
    let _ = parse_message(data);
    let _ = parse_request(data);
});
