//! `brdfkit eval MATERIAL --pairs FILE [--pdf]`: f(wo, wi) for each pair, one line each.

use crate::common::{self, Num};
use anyhow::{Result, anyhow};
use brdfkit::TransportMode;
use brdfkit::pairs::{Chunk, ChunkReader};
use clap::ValueEnum;
use rayon::prelude::*;
use std::io::{BufRead, Write};

#[derive(clap::Args)]
pub struct Args {
    /// Material: a .json/.toml file or inline JSON
    material: String,
    /// File of pairs `wo_x wo_y wo_z wi_x wi_y wi_z` (spaces or commas, # comments); - for stdin
    #[arg(long)]
    pairs: String,
    /// Also print the solid-angle pdf of sampling wi given wo
    #[arg(long)]
    pdf: bool,
    /// Transport mode (only transmission differs)
    #[arg(long, value_enum, default_value_t = Mode::Radiance)]
    mode: Mode,
    /// Accepted by every command; this one writes nothing on stderr but errors
    #[arg(long, short)]
    #[allow(dead_code)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Mode {
    Radiance,
    Importance,
}

impl From<Mode> for TransportMode {
    fn from(m: Mode) -> TransportMode {
        match m {
            Mode::Radiance => TransportMode::Radiance,
            Mode::Importance => TransportMode::Importance,
        }
    }
}

/// Lines a chunk holds at most, and bytes (so that memory stays bounded whatever the lines).
const CHUNK_LINES: usize = 1 << 16;
const CHUNK_BYTES: usize = 4 << 20;
/// Lines a core evaluates and prints at a time.
const PIECE_LINES: usize = 2048;

/// Reads, evaluates and prints in chunks (`brdfkit::pairs`): memory is bounded by two chunks, a
/// chunk is read while the one before is evaluated on all cores, and the output of each chunk is
/// written (and flushed) before the next, so that `| head -1` returns at once and a closed pipe
/// ends the command quietly. A bad line stops it with an error naming the line, after the output
/// of the lines before it.
pub fn run(a: Args) -> Result<()> {
    let (_, bsdf) = common::material(&a.material)?;
    let mode: TransportMode = a.mode.into();
    let reader: Box<dyn BufRead + Send> = if a.pairs == "-" {
        Box::new(std::io::BufReader::with_capacity(1 << 16, std::io::stdin()))
    } else {
        let f = std::fs::File::open(&a.pairs)
            .map_err(|e| anyhow!("cannot read pairs file '{}': {}", a.pairs, brdfkit::fileio::reason(&e)))?;
        if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
            return Err(anyhow!("pairs file '{}' is a folder, not a file", a.pairs));
        }
        Box::new(std::io::BufReader::with_capacity(1 << 16, f))
    };
    let name = if a.pairs == "-" { "stdin".to_string() } else { format!("'{}'", a.pairs) };
    let (to_eval, chunks) = std::sync::mpsc::sync_channel::<Result<Chunk, String>>(1);
    let (recycle, spare) = std::sync::mpsc::channel::<Chunk>();
    // The reader is not joined: on an error the command ends while it may still wait for input.
    std::thread::spawn(move || {
        let mut r = ChunkReader::new(reader);
        loop {
            let mut c = spare.try_recv().unwrap_or_default();
            match r.next_chunk(&mut c, CHUNK_LINES, CHUNK_BYTES) {
                Ok(true) => {
                    if to_eval.send(Ok(c)).is_err() {
                        return;
                    }
                }
                Ok(false) => return,
                Err(e) => {
                    let _ = to_eval.send(Err(e));
                    return;
                }
            }
        }
    });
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
                            let _ = if a.pdf {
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
