//! `eval --format f32`: records of six little-endian float32 in (wo_x wo_y wo_z wi_x wi_y wi_z,
//! 24 bytes), records of three (r g b) or, with `--pdf`, four (r g b pdf) out, evaluated by the
//! f32 batch path (`brdfkit::batch::f_rows_at`, `pdf_rows_at`) at the active SIMD level on all
//! cores. Directions are normalised. This is the format for millions of pairs: numpy writes it
//! with `np.hstack([wo, wi]).astype("<f4").tofile(path)` and reads the result with
//! `np.fromfile(path, "<f4").reshape(-1, 3)`.

use anyhow::{Result, anyhow};
use brdfkit::batch::{f_rows_at, pdf_rows_at};
use brdfkit::lanes::Level;
use brdfkit::{Bsdf, TransportMode};
use rayon::prelude::*;
use std::io::{Read, Write};

/// Bytes of an input record.
const IN_BYTES: usize = 24;
/// Records a chunk holds (3 MiB of input, at most 2 MiB of output).
const CHUNK_RECORDS: usize = 1 << 17;
/// Records a core evaluates at a time.
const PIECE_RECORDS: usize = 4096;

/// The complete records of one chunk (six numbers each), the number (from 0) of its first, and
/// the bytes of an incomplete record that ended the input (0 when it ended on a boundary).
#[derive(Default)]
struct Records {
    numbers: Vec<f32>,
    first: u64,
    partial: usize,
}

/// Fills `c` with the next chunk of records; Ok(false) at the end of the input.
fn fill(r: &mut dyn Read, c: &mut Records, next: &mut u64) -> Result<bool, String> {
    c.numbers.resize(CHUNK_RECORDS * 6, 0.0);
    let n = brdfkit::fileio::read_full(r, bytemuck::cast_slice_mut(&mut c.numbers))
        .map_err(|e| format!("cannot be read: {}", brdfkit::fileio::reason(&e)))?;
    c.partial = n % IN_BYTES;
    c.numbers.truncate(n / IN_BYTES * 6);
    c.first = *next;
    *next += (n / IN_BYTES) as u64;
    Ok(n > 0)
}

/// Evaluates, writes and flushes chunk by chunk (as the text format does), so that memory is
/// bounded and `| head -c 12` returns at once. A regular file is read by the cores themselves,
/// each its own piece (`pread`), which it then evaluates while the piece is in its cache; any
/// other input (a pipe, stdin) is read ahead by a thread. A bad record (a direction that is zero
/// or not finite) or an incomplete last record stops the command with an error naming the
/// record, after the output of the records before it.
pub fn run(bsdf: &Bsdf, reader: Input, name: &str, mode: TransportMode, pdf: bool) -> Result<()> {
    let level = Level::active();
    let width = if pdf { 4 } else { 3 };
    let mut stdout = raw_stdout()?;
    let mut out: Vec<f32> = Vec::new();
    let mut emit = |first: u64, n: usize, out: &[f32], errors: Vec<Option<(usize, String)>>| -> Result<()> {
        if let Some((p, (k, what))) = errors.into_iter().enumerate().find_map(|(p, e)| e.map(|e| (p, e))) {
            let good = p * PIECE_RECORDS + k;
            stdout.write_all(bytemuck::cast_slice(&out[..good * width]))?;
            return Err(anyhow!("pairs {name} record {}: {what}", first + good as u64 + 1));
        }
        stdout.write_all(bytemuck::cast_slice(&out[..n * width]))?;
        Ok(())
    };
    let (total, partial) = match reader {
        #[cfg(unix)]
        Input::File { file, start: base, end } => {
            use std::os::unix::fs::FileExt;
            let size = end - base;
            let total = size / IN_BYTES as u64;
            let mut first = 0;
            while first < total {
                let n = (total - first).min(CHUNK_RECORDS as u64) as usize;
                out.resize(n * width, 0.0);
                let errors: Vec<Option<(usize, String)>> = out
                    .par_chunks_mut(PIECE_RECORDS * width)
                    .enumerate()
                    .map(|(p, output)| {
                        let start = first + (p * PIECE_RECORDS) as u64;
                        let m = output.len() / width;
                        SCRATCH.with_borrow_mut(|s| {
                            let mut records = std::mem::take(&mut s.records);
                            records.resize(m * 6, 0.0);
                            let at = base + start * IN_BYTES as u64;
                            let r = match file.read_exact_at(bytemuck::cast_slice_mut(&mut records), at) {
                                Ok(()) => piece(bsdf, level, mode, pdf, &mut records, output, s),
                                Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                                    Some((0, "the file shrank while it was read".to_string()))
                                }
                                Err(e) => Some((0, format!("cannot be read: {}", brdfkit::fileio::reason(&e)))),
                            };
                            s.records = records;
                            r
                        })
                    })
                    .collect();
                emit(first, n, &out, errors)?;
                first += n as u64;
            }
            (total, (size % IN_BYTES as u64) as usize)
        }
        Input::Stream(mut reader) => {
            let mut next = 0u64;
            let (chunks, recycle) = super::read_ahead(move |c: &mut Records| fill(&mut *reader, c, &mut next));
            let (mut total, mut partial) = (0, 0);
            for chunk in chunks {
                let mut chunk = chunk.map_err(|e| anyhow!("pairs {name} {e}"))?;
                let n = chunk.numbers.len() / 6;
                out.resize(n * width, 0.0);
                let errors: Vec<Option<(usize, String)>> = chunk
                    .numbers
                    .par_chunks_mut(PIECE_RECORDS * 6)
                    .zip(out.par_chunks_mut(PIECE_RECORDS * width))
                    .map(|(records, output)| {
                        SCRATCH.with_borrow_mut(|s| piece(bsdf, level, mode, pdf, records, output, s))
                    })
                    .collect();
                emit(chunk.first, n, &out, errors)?;
                (total, partial) = (chunk.first + n as u64, chunk.partial);
                let _ = recycle.send(chunk);
            }
            (total, partial)
        }
    };
    if partial > 0 {
        return Err(anyhow!(
            "pairs {name} ends inside record {}: {partial} of its {IN_BYTES} bytes (six float32)",
            total + 1
        ));
    }
    Ok(())
}

/// Where the records come from: a regular file, or a stream.
pub enum Input {
    /// The records lie in `file` from byte `start` to `end`.
    #[cfg(unix)]
    File {
        file: std::fs::File,
        start: u64,
        end: u64,
    },
    Stream(Box<dyn Read + Send>),
}

impl Input {
    /// The input as a stream (from where a file stands), for the text format.
    pub fn into_reader(self) -> Box<dyn Read + Send> {
        match self {
            #[cfg(unix)]
            Input::File { file, .. } => Box::new(file),
            Input::Stream(r) => r,
        }
    }
}

/// Standard output without its buffer: the records are written a chunk at a time, and stdout's
/// line buffering would search the binary output for newlines.
fn raw_stdout() -> std::io::Result<Box<dyn Write>> {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        Ok(Box::new(std::fs::File::from(std::io::stdout().as_fd().try_clone_to_owned()?)))
    }
    #[cfg(not(unix))]
    {
        Ok(Box::new(std::io::stdout()))
    }
}

/// A core's buffers for one piece, kept between pieces.
#[derive(Default)]
struct Scratch {
    records: Vec<f32>,
    wo: Vec<f32>,
    wi: Vec<f32>,
    f: Vec<f32>,
    p: Vec<f32>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// One piece: its records' directions as rows, f (and the pdf) by the batch path, the results
/// as records. `records` holds six numbers a record and `output` three or four, as the file's
/// little-endian bits. On a bad record, returns its index in the piece and what is wrong, with
/// the output of the records before it written.
fn piece(
    bsdf: &Bsdf,
    level: Level,
    mode: TransportMode,
    pdf: bool,
    records: &mut [f32],
    output: &mut [f32],
    s: &mut Scratch,
) -> Option<(usize, String)> {
    from_le(records);
    let n = records.len() / 6;
    let Scratch { wo, wi, f: fbuf, p: pbuf, .. } = s;
    wo.resize(3 * n, 0.0);
    wi.resize(3 * n, 0.0);
    for ((rec, o), i) in records.chunks_exact(6).zip(wo.chunks_exact_mut(3)).zip(wi.chunks_exact_mut(3)) {
        o.copy_from_slice(&rec[..3]);
        i.copy_from_slice(&rec[3..]);
    }
    pbuf.resize(if pdf { n } else { 0 }, 0.0);
    let (good, bad) = {
        // Without the pdf, f's rows are the output records themselves.
        let f: &mut [f32] = if pdf {
            fbuf.resize(3 * n, 0.0);
            fbuf
        } else {
            &mut output[..]
        };
        let p = &mut pbuf[..];
        let mut good = n;
        let mut bad = None;
        if !evaluate(bsdf, level, mode, pdf, wo, wi, f, p) {
            // Rows the batch path leaves to its caller: those whose square is not a normal f32
            // (over about 1.8e19 or under about 1e-19) are normalised in f64; zero or non-finite
            // directions are errors.
            for k in 0..n {
                let what = fix(&mut wo[3 * k..3 * k + 3], "wo").or_else(|| fix(&mut wi[3 * k..3 * k + 3], "wi"));
                if let Some(what) = what {
                    (good, bad) = (k, Some((k, what)));
                    break;
                }
            }
            let (wo, wi) = (&wo[..3 * good], &wi[..3 * good]);
            let p = &mut p[..if pdf { good } else { 0 }];
            if !evaluate(bsdf, level, mode, pdf, wo, wi, &mut f[..3 * good], p) {
                return Some((0, "a direction the batch path cannot normalise".to_string()));
            }
        }
        (good, bad)
    };
    if pdf {
        for ((rec, f), p) in output.chunks_exact_mut(4).zip(fbuf.chunks_exact(3)).zip(pbuf.iter()).take(good) {
            rec[..3].copy_from_slice(f);
            rec[3] = *p;
        }
    }
    to_le(&mut output[..good * if pdf { 4 } else { 3 }]);
    bad
}

/// The file's little-endian numbers as this CPU's (nothing to do on a little-endian one).
fn from_le(v: &mut [f32]) {
    if cfg!(target_endian = "big") {
        v.iter_mut().for_each(|x| *x = f32::from_bits(u32::from_le(x.to_bits())));
    }
}

fn to_le(v: &mut [f32]) {
    if cfg!(target_endian = "big") {
        v.iter_mut().for_each(|x| *x = f32::from_bits(x.to_bits().to_le()));
    }
}

#[allow(clippy::too_many_arguments)]
fn evaluate(
    bsdf: &Bsdf,
    level: Level,
    mode: TransportMode,
    pdf: bool,
    wo: &[f32],
    wi: &[f32],
    f: &mut [f32],
    p: &mut [f32],
) -> bool {
    f_rows_at(bsdf, level, wo, wi, mode, f) && (!pdf || pdf_rows_at(bsdf, level, wo, wi, p))
}

/// Normalises a row in f64 when its square is out of f32's normal range; what is wrong with it
/// when it is zero or not finite.
fn fix(v: &mut [f32], which: &str) -> Option<String> {
    if v.iter().any(|x| !x.is_finite()) {
        return Some(format!("{which} is not finite"));
    }
    let (x, y, z) = (v[0] as f64, v[1] as f64, v[2] as f64);
    let len = (x * x + y * y + z * z).sqrt();
    if len == 0.0 {
        return Some(format!("{which} has zero length"));
    }
    let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if !(l2.is_normal() && l2.is_finite()) {
        v.copy_from_slice(&[(x / len) as f32, (y / len) as f32, (z / len) as f32]);
    }
    None
}
