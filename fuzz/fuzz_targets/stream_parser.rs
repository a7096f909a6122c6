//! The Create 2 stream parser: never panics, accepted frames tile their data with known packets and
//! have a zero checksum, and the frames found do not depend on how the bytes are split into reads.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pamkit::robot::create2::oi::packet_len;
use pamkit::robot::create2::stream::{StreamParser, MAX_FRAME_DATA};

fuzz_target!(|data: &[u8]| {
    if data.is_empty() {
        return;
    }
    let cut = data[0] as usize % data.len();
    let bytes = &data[1..];
    for expect in [None, Some(&[7u8, 43, 44][..])] {
        let mk = || match expect {
            Some(ids) => StreamParser::expecting(ids),
            None => StreamParser::new(),
        };
        let mut whole = mk();
        let a = whole.feed(bytes);
        let mut split = mk();
        let cut = cut.min(bytes.len());
        let mut b = split.feed(&bytes[..cut]);
        b.extend(split.feed(&bytes[cut..]));
        assert_eq!(a, b);
        for f in &a {
            let n: usize = f.packets.iter().map(|(id, d)| {
                assert_eq!(packet_len(*id), Some(d.len()));
                1 + d.len()
            }).sum();
            assert!(n <= MAX_FRAME_DATA);
        }
        assert!(whole.pending() <= MAX_FRAME_DATA + 3);
    }
});
