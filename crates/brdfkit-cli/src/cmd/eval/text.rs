//! `eval --format text`: one pair a line in (`brdfkit::pairs`), `r g b [pdf]` out with 10
//! significant digits, evaluated in f64 by `Bsdf::f` and `Bsdf::pdf`.

use crate::common::{self, Num};
use anyhow::{Result, anyhow};
use brdfkit::pairs::{Chunk, ChunkReader};
use brdfkit::{Bsdf, TransportMode};
use rayon::prelude::*;
use std::io::{Read, Write};

/// Lines a chunk holds at most, and bytes (so that memory stays bounded whatever the lines).
const CHUNK_LINES: usize = 1 << 16;
const CHUNK_BYTES: usize = 4 << 20;
/// Lines a core evaluates and prints at a time.
const PIECE_LINES: usize = 2048;

/// Reads, evaluates and prints in chunks: memory is bounded by two chunks, a chunk is read while
/// the one before is evaluated on all cores, and the output of each chunk is written (and
/// flushed) before the next, so that `| head -1` returns at once and a closed pipe ends the
/// command quietly. A bad line stops it with an error naming the line, after the output of the
/// lines before it.
pub fn run(bsdf: &Bsdf, reader: Box<dyn Read + Send>, name: &str, mode: TransportMode, pdf: bool) -> Result<()> {
    let mut r = ChunkReader::new(std::io::BufReader::with_capacity(1 << 16, reader));
    let (chunks, recycle) = super::read_ahead(move |c: &mut Chunk| r.next_chunk(c, CHUNK_LINES, CHUNK_BYTES));
    let mut out = common::stdout();
    for chunk in chunks {
        let chunk = chunk.map_err(|e| anyhow!("pairs {name} {e}"))?;
        // Pieces of lines, each printed into one buffer (no allocation a line); a piece that
        // meets a bad line keeps the output before it and the error.
        let pieces: Vec<(Vec<u8>, Option<String>)> = (0..chunk.len())
            .into_par_iter()
            .step_by(PIECE_LINES)
            .map(|start| {
                let mut buf = Vec::with_capacity(PIECE_LINES * 48);
                for k in start..(start + PIECE_LINES).min(chunk.len()) {
                    match chunk.parse(k) {
                        Ok(None) => {}
                        Ok(Some((wo, wi))) => {
                            let f = bsdf.f(wo, wi, mode);
                            let (r, g, b) = (Num(f[0]), Num(f[1]), Num(f[2]));
                            let _ = if pdf {
                                writeln!(buf, "{r} {g} {b} {}", Num(bsdf.pdf(wo, wi)))
                            } else {
                                writeln!(buf, "{r} {g} {b}")
                            };
                        }
                        Err(e) => return (buf, Some(e)),
                    }
                }
                (buf, None)
            })
            .collect();
        for (buf, error) in pieces {
            out.write_all(&buf)?;
            if let Some(e) = error {
                out.flush()?;
                return Err(anyhow!("pairs {name} {e}"));
            }
        }
        out.flush()?;
        let _ = recycle.send(chunk);
    }
    common::flush(out)
}
