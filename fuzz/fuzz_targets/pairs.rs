//! The pairs reader of `brdfkit eval`: chunks of lines, each parsed; an accepted pair is two unit
//! vectors, and a chunk never holds a line over the limit.
#![no_main]
use brdfkit::pairs::{Chunk, ChunkReader, MAX_LINE_BYTES};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut r = ChunkReader::new(data);
    let mut c = Chunk::default();
    while let Ok(true) = r.next_chunk(&mut c, 7, 1 << 12) {
        for k in 0..c.len() {
            assert!(c.line(k).len() <= MAX_LINE_BYTES);
            if let Ok(Some((wo, wi))) = c.parse(k) {
                assert!((wo.length() - 1.0).abs() < 1e-9 && (wi.length() - 1.0).abs() < 1e-9);
            }
        }
    }
});
