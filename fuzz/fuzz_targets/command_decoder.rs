//! The emulator's OI command decoder never panics, and every command it decodes encodes back to
//! bytes it decodes the same way.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pamkit::robot::CommandDecoder;

fuzz_target!(|data: &[u8]| {
    let cmds = CommandDecoder::new().feed(data);
    for c in cmds {
        let bytes = c.encode();
        let back = CommandDecoder::new().feed(&bytes);
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].encode(), bytes);
    }
});
