//! Incremental parser of Create 2 stream frames `[19][n][id][data]...[checksum]`.
//!
//! `n` counts the bytes between itself and the checksum, and the low byte of the sum of every byte of
//! the frame (header and checksum included) is 0. Bytes arrive in arbitrary pieces; the parser keeps
//! what it has not used yet and:
//! - resynchronises on header 19 + a plausible `n` (the `n` of the requested packets when known, else
//!   2..=[`MAX_FRAME_DATA`]) + a correct checksum + packet ids that tile the data exactly;
//! - after a failed candidate, rescans from the byte after that header (so a 19 inside data that was
//!   mistaken for a header costs nothing but a rescan);
//! - skips ASCII status lines (the robot prints them while charging) and any other garbage, counting
//!   them in [`StreamStats`].
//!
//! ```
//! use pamkit::robot::create2::stream::StreamParser;
//! let mut p = StreamParser::new();
//! let frames = p.feed(&[19, 8, 7, 3, 43, 3, 232, 44, 252, 24, 133]);
//! assert_eq!(frames.len(), 1);
//! assert_eq!(frames[0].packets, vec![(7, vec![3]), (43, vec![3, 232]), (44, vec![252, 24])]);
//! ```

use super::oi::{packet_len, Sensors};

/// Stream header byte.
pub const HEADER: u8 = 19;
/// Largest data length `n` a frame may have: about 172 bytes fit in 15 ms at 115200 baud, minus the
/// header, `n` and checksum.
pub const MAX_FRAME_DATA: usize = 169;
/// Bytes a whole frame may take in one 15 ms period at 115200 baud.
pub const BYTE_BUDGET: usize = 172;

/// Bytes a stream frame for `ids` takes on the wire (header, n, ids, data, checksum), `None` for an
/// unknown id.
pub fn frame_size(ids: &[u8]) -> Option<usize> {
    let mut n = 0;
    for &id in ids {
        n += 1 + packet_len(id)?;
    }
    Some(n + 3)
}

/// Build a stream frame for `ids` from `sensors` (the emulator's side); `None` for an unknown id or
/// a frame whose `n` would not fit a byte.
pub fn encode_frame(ids: &[u8], sensors: &Sensors) -> Option<Vec<u8>> {
    let size = frame_size(ids)?;
    if size - 3 > 255 {
        return None;
    }
    let mut out = Vec::with_capacity(size);
    out.push(HEADER);
    out.push((size - 3) as u8);
    for &id in ids {
        out.push(id);
        sensors.encode_packet(id, &mut out);
    }
    let sum = out.iter().fold(0u8, |a, &b| a.wrapping_add(b));
    out.push(0u8.wrapping_sub(sum));
    Some(out)
}

/// One checked frame: each packet id with its data bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// `(id, data)` in frame order.
    pub packets: Vec<(u8, Vec<u8>)>,
}

impl Frame {
    /// Store every packet of the frame into `sensors`.
    pub fn apply(&self, sensors: &mut Sensors) {
        for (id, data) in &self.packets {
            // the layout was checked when the frame was accepted
            let _ = sensors.decode_packet(*id, data);
        }
    }
}

/// What the parser has seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Frames accepted.
    pub frames: u64,
    /// Candidate headers rejected (bad checksum, implausible `n`, ids that do not tile the data).
    pub bad_frames: u64,
    /// Of those, rejected for their checksum.
    pub bad_checksums: u64,
    /// Bytes skipped outside frames (garbage, ASCII lines, rejected headers).
    pub skipped_bytes: u64,
    /// ASCII lines skipped (printable text ending in a newline).
    pub ascii_lines: u64,
}

/// The incremental stream-frame parser.
#[derive(Debug, Clone, Default)]
pub struct StreamParser {
    buf: Vec<u8>,
    expected_n: Option<usize>,
    stats: StreamStats,
    text_run: usize,
}

impl StreamParser {
    /// A parser that accepts any plausible frame.
    pub fn new() -> Self {
        Self::default()
    }

    /// A parser that accepts only frames of the requested packet ids' size (a stricter resync).
    pub fn expecting(ids: &[u8]) -> Self {
        let mut p = Self::new();
        p.expect(ids);
        p
    }

    /// Accept only frames of the size `ids` make (`None` ids: any plausible size).
    pub fn expect(&mut self, ids: &[u8]) {
        self.expected_n = frame_size(ids).map(|s| s - 3);
    }

    /// Counters so far.
    pub fn stats(&self) -> StreamStats {
        self.stats
    }

    /// Bytes kept, waiting for the rest of a frame.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Forget any partial frame (after a reconnect).
    pub fn reset(&mut self) {
        self.buf.clear();
        self.text_run = 0;
    }

    fn plausible(&self, n: usize) -> bool {
        match self.expected_n {
            Some(e) => n == e,
            None => (2..=MAX_FRAME_DATA).contains(&n),
        }
    }

    fn skip(&mut self, k: usize) {
        for &b in &self.buf[..k] {
            if b == b'\n' || b == b'\r' {
                if self.text_run > 0 {
                    self.stats.ascii_lines += 1;
                }
                self.text_run = 0;
            } else if (0x20..0x7F).contains(&b) || b == b'\t' {
                self.text_run += 1;
            } else {
                self.text_run = 0;
            }
        }
        self.stats.skipped_bytes += k as u64;
        self.buf.drain(..k);
    }

    /// Feed bytes as they arrive; every complete, checked frame comes out in order.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Frame> {
        self.buf.extend_from_slice(bytes);
        let mut out = Vec::new();
        loop {
            let Some(start) = self.buf.iter().position(|&b| b == HEADER) else {
                let k = self.buf.len();
                self.skip(k);
                break;
            };
            self.skip(start);
            let Some(&n) = self.buf.get(1) else { break };
            let n = n as usize;
            if !self.plausible(n) {
                self.stats.bad_frames += 1;
                self.skip(1);
                continue;
            }
            if self.buf.len() < n + 3 {
                break;
            }
            let frame = &self.buf[..n + 3];
            let sum = frame.iter().fold(0u8, |a, &b| a.wrapping_add(b));
            if sum != 0 {
                self.stats.bad_frames += 1;
                self.stats.bad_checksums += 1;
                self.skip(1);
                continue;
            }
            match split_packets(&frame[2..n + 2]) {
                Some(packets) => {
                    self.stats.frames += 1;
                    self.text_run = 0;
                    self.buf.drain(..n + 3);
                    out.push(Frame { packets });
                }
                None => {
                    self.stats.bad_frames += 1;
                    self.skip(1);
                }
            }
        }
        out
    }
}

/// Split a frame's data into `(id, data)` packets; `None` unless the ids tile it exactly.
fn split_packets(mut data: &[u8]) -> Option<Vec<(u8, Vec<u8>)>> {
    let mut out = Vec::new();
    while let Some((&id, rest)) = data.split_first() {
        let len = packet_len(id)?;
        if rest.len() < len {
            return None;
        }
        out.push((id, rest[..len].to_vec()));
        data = &rest[len..];
    }
    (!out.is_empty()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const EX1: [u8; 8] = [19, 5, 29, 2, 25, 13, 0, 163];
    const EX2: [u8; 11] = [19, 8, 7, 3, 43, 3, 232, 44, 252, 24, 133];

    fn ex2_sensors() -> Sensors {
        let mut s = Sensors::new();
        s.set(7, 3);
        s.set(43, 1000);
        s.set(44, (-1000i16) as u16);
        s
    }

    #[test]
    fn encodes_the_examples() {
        let mut s = Sensors::new();
        s.set(29, 2 * 256 + 25);
        s.set(13, 0);
        assert_eq!(encode_frame(&[29, 13], &s).unwrap(), EX1);
        assert_eq!(encode_frame(&[7, 43, 44], &ex2_sensors()).unwrap(), EX2);
        assert_eq!(frame_size(&[100]), Some(84));
        assert_eq!(frame_size(&[250]), None);
    }

    #[test]
    fn parses_the_examples() {
        let mut p = StreamParser::new();
        let f = p.feed(&EX1);
        assert_eq!(
            f,
            vec![Frame {
                packets: vec![(29, vec![2, 25]), (13, vec![0])]
            }]
        );
        let f = p.feed(&EX2);
        let mut s = Sensors::new();
        f[0].apply(&mut s);
        assert_eq!(s, ex2_sensors());
        assert_eq!(p.stats().frames, 2);
        assert_eq!(p.stats().bad_frames, 0);
    }

    #[test]
    fn every_split_point_gives_the_same_frames() {
        let mut bytes = Vec::new();
        for _ in 0..3 {
            bytes.extend(EX2);
            bytes.extend(EX1);
        }
        for cut in 0..=bytes.len() {
            let mut p = StreamParser::new();
            let mut f = p.feed(&bytes[..cut]);
            f.extend(p.feed(&bytes[cut..]));
            assert_eq!(f.len(), 6, "cut {cut}");
        }
        let mut p = StreamParser::new();
        let n: usize = bytes.iter().map(|&b| p.feed(&[b]).len()).sum();
        assert_eq!(n, 6);
        assert_eq!(p.stats().skipped_bytes, 0);
    }

    #[test]
    fn resyncs_after_garbage_and_inside_data() {
        // garbage containing 19s, then a frame whose data holds 19s, starting mid-frame
        let mut s = Sensors::new();
        s.set(7, 19);
        s.set(43, 19 * 256 + 19);
        s.set(44, 19);
        let f = encode_frame(&[7, 43, 44], &s).unwrap();
        let mut bytes = vec![0xFF, 19, 19, 3, 19, 200, 1];
        bytes.extend(&f[3..]); // tail of a frame: 19s inside data
        bytes.extend(&f);
        bytes.extend(&f);
        let mut p = StreamParser::expecting(&[7, 43, 44]);
        let frames = p.feed(&bytes);
        assert_eq!(frames.len(), 2);
        let mut got = Sensors::new();
        frames[1].apply(&mut got);
        assert_eq!(got, s);
        assert!(p.stats().skipped_bytes > 0);
        assert!(p.stats().bad_frames > 0);
        // without the expected size a false header (a 19 in the data) may make the parser wait for up
        // to 169 more bytes, but a failed candidate costs only one byte: no real frame is lost
        for _ in 0..10 {
            bytes.extend(&f);
        }
        let mut p = StreamParser::new();
        let frames = p.feed(&bytes);
        let want = Frame {
            packets: vec![(7, vec![19]), (43, vec![19, 19]), (44, vec![0, 19])],
        };
        assert_eq!(frames.len(), 12);
        assert!(frames.iter().all(|fr| *fr == want));
    }

    #[test]
    fn bad_checksum_is_dropped_and_counted() {
        let mut bad = EX2;
        bad[4] ^= 0x10;
        let mut bytes = bad.to_vec();
        bytes.extend(EX2);
        let mut p = StreamParser::expecting(&[7, 43, 44]);
        let f = p.feed(&bytes);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].packets[1], (43, vec![3, 232]));
        assert_eq!(p.stats().bad_checksums, 1);
    }

    #[test]
    fn ascii_lines_between_frames_are_skipped() {
        let mut bytes = EX2.to_vec();
        bytes.extend(b"bat:   min 0  sec 12  mV 15996  mA -204  tenths-deg-C 272  mAH 2512  state 5\r\n");
        bytes.extend(EX2);
        bytes.extend(b"Charging\n");
        bytes.extend(EX2);
        let mut p = StreamParser::expecting(&[7, 43, 44]);
        assert_eq!(p.feed(&bytes).len(), 3);
        assert_eq!(p.stats().ascii_lines, 2);
        assert_eq!(p.stats().bad_frames, 0);
    }

    #[test]
    fn truncated_frame_then_good_frame() {
        // a frame cut short by dropped bytes: the next header must still be found
        let mut bytes = EX2[..6].to_vec();
        bytes.extend(EX2);
        bytes.extend(EX2);
        let mut p = StreamParser::expecting(&[7, 43, 44]);
        let f = p.feed(&bytes);
        assert!(f.len() >= 2, "got {}", f.len());
    }

    #[test]
    fn never_panics_on_random_bytes() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut p = StreamParser::new();
        for _ in 0..2000 {
            let len = rng.random_range(0..64);
            let chunk: Vec<u8> = (0..len)
                .map(|_| if rng.random_bool(0.2) { 19 } else { rng.random() })
                .collect();
            for fr in p.feed(&chunk) {
                let size: usize = fr.packets.iter().map(|(_, d)| d.len() + 1).sum();
                assert!(size <= MAX_FRAME_DATA);
            }
            assert!(p.pending() <= MAX_FRAME_DATA + 3);
        }
    }
}
