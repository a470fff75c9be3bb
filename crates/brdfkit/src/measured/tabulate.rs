//! Tables from models and from raw measurements.
//!
//! [`tabulate_fn`] evaluates a BRDF at the centre of every bin (bins whose centre directions are
//! not both above the surface are marked missing). [`SampleTabulator`] bins raw samples
//! (wi, wo, rgb) by MERL's lookup and reduces each bin with a robust average, as in the MERL
//! acquisition (Matusik et al. 2003): per channel, the top and bottom 25% of the bin's values are
//! dropped and the rest averaged.
//!
//! # Empty bins
//! A bin that receives no sample and whose centre directions are both above the surface is
//! filled ([`fill_missing`], unless [`TabulateOptions::fill`] is off) from the nearest bins with
//! data in the half/difference domain: distance is counted in steps between neighbouring bins
//! along theta_h, theta_d or phi_d (phi_d periodic: bins 0 and 179 are neighbours), and the bins
//! at the smallest distance are reached by successive passes, each filling every still-empty bin
//! with the mean of its neighbours filled before that pass (measured or filled by an earlier
//! pass). So the bins at normal incidence (theta_h and theta_d near 0, which raw measurements
//! rarely hit, since the square-root theta_h bins there are tiny) take the values of the nearest
//! measured bins instead of reading as 0. Bins whose centre is below the horizon stay missing,
//! as in a table of a model.
//!
//! Memory is bounded, whatever the input size: samples are collected in runs of at most
//! `run_records` (bin, rgb) records, each run sorted by bin and, when more than one is needed,
//! spilled to a temporary file next to the output; the runs are then merged bin by bin. A bin
//! holds at most `MAX_PER_BIN` values (a uniform reservoir of them beyond that).
//!
//! # Raw sample files
//! - CSV: rows `wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b` (directions in the local frame, need not be
//!   unit length; linear RGB BRDF values in 1/sr); `#` comments, blank lines and a header line
//!   are allowed.
//! - Binary: the 8 bytes `BRDFSMP1`, then records of 9 little-endian float32 in the same order
//!   (36 bytes each).

use super::MeasuredError;
use super::merl::{BINS, Bin, MerlTable, SCALE, bin_of};
use crate::fileio::read_full;
use crate::geometry::{Vec3, try_normalize};
use crate::spectrum::Rgb;
use rayon::prelude::*;
use std::io::{BufReader, BufWriter, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The first bytes of a binary sample file.
pub const SAMPLES_MAGIC: &[u8; 8] = b"BRDFSMP1";
/// Bytes per binary record.
pub const RECORD_BYTES: usize = 36;
/// Values kept per bin.
pub const MAX_PER_BIN: usize = 1 << 20;

/// What tabulating a model did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ModelReport {
    /// Bins whose centre directions are not both above the surface (marked missing).
    pub below_horizon_bins: usize,
}

/// Evaluate `f(wo, wi)` (unit directions, f excluding the cosine) at every bin's centre.
pub fn tabulate_fn(f: &(dyn Fn(Vec3, Vec3) -> Rgb + Sync)) -> (MerlTable, ModelReport) {
    let table = MerlTable::from_fn(|bin| {
        let (th, td, pd) = bin.centre();
        let (wi, wo) = super::merl::directions(th, td, pd);
        if wi.z > 0.0 && wo.z > 0.0 {
            let v = f(wo, wi);
            Some(if v.is_finite() { v.map(|c| c.max(0.0)) } else { Rgb::ZERO })
        } else {
            None
        }
    });
    let below_horizon_bins = table.missing_bins();
    (table, ModelReport { below_horizon_bins })
}

/// One raw measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawSample {
    pub wi: Vec3,
    pub wo: Vec3,
    pub value: Rgb,
}

/// What tabulating samples did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SampleReport {
    /// Records read.
    pub records: u64,
    /// Records binned.
    pub used: u64,
    /// Records with a direction at or below the surface, skipped.
    pub below_horizon: u64,
    /// Bins that received no sample.
    pub empty_bins: usize,
    /// Of those, bins whose centre directions are both above the surface.
    pub empty_bins_above_horizon: usize,
    /// Of those, bins filled from the nearest bins with data (the rest are marked missing).
    pub filled_bins: usize,
    /// Most samples in one bin.
    pub max_per_bin: u64,
    /// Sorted runs spilled to temporary files.
    pub spilled_runs: usize,
}

/// Settings of [`SampleTabulator`].
#[derive(Clone, Debug)]
pub struct TabulateOptions {
    /// Records per sorted run (16 bytes each).
    pub run_records: usize,
    /// Folder for spilled runs (normally the output's).
    pub spill_dir: PathBuf,
    /// Fill empty bins above the horizon from the nearest bins with data (see the module
    /// documentation); off: they stay missing.
    pub fill: bool,
}

impl Default for TabulateOptions {
    fn default() -> TabulateOptions {
        TabulateOptions { run_records: 1 << 23, spill_dir: PathBuf::from("."), fill: true }
    }
}

/// Whether a bin's centre directions are both above the surface.
fn above_horizon(i: usize) -> bool {
    let (th, td, pd) = Bin::from_index(i).centre();
    let (wi, wo) = super::merl::directions(th, td, pd);
    wi.z > 0.0 && wo.z > 0.0
}

/// The up to six neighbours of bin `i` along theta_h, theta_d and phi_d (phi_d periodic).
fn neighbours(i: usize) -> impl Iterator<Item = usize> {
    use super::merl::{PHI_D_RES, THETA_D_RES, THETA_H_RES};
    let b = Bin::from_index(i);
    let mut out = [usize::MAX; 6];
    if b.theta_h > 0 {
        out[0] = Bin { theta_h: b.theta_h - 1, ..b }.index();
    }
    if b.theta_h + 1 < THETA_H_RES {
        out[1] = Bin { theta_h: b.theta_h + 1, ..b }.index();
    }
    if b.theta_d > 0 {
        out[2] = Bin { theta_d: b.theta_d - 1, ..b }.index();
    }
    if b.theta_d + 1 < THETA_D_RES {
        out[3] = Bin { theta_d: b.theta_d + 1, ..b }.index();
    }
    out[4] = Bin { phi_d: (b.phi_d + PHI_D_RES - 1) % PHI_D_RES, ..b }.index();
    out[5] = Bin { phi_d: (b.phi_d + 1) % PHI_D_RES, ..b }.index();
    out.into_iter().filter(|&k| k != usize::MAX)
}

/// Fill the missing bins of `table` whose centre directions are both above the surface from the
/// nearest bins with data, by the passes described in the module documentation; returns the
/// number of bins filled (0 when the table has no bin with data).
pub fn fill_missing(table: &mut MerlTable) -> usize {
    let values = table.stored_values();
    let has = |v: &[f32; 3]| v.iter().all(|&c| c >= 0.0);
    // Bins to fill: missing, above the horizon.
    let mut todo: Vec<bool> = (0..BINS).into_par_iter().map(|i| !has(&values[i]) && above_horizon(i)).collect();
    let mut known: Vec<bool> = values.iter().map(has).collect();
    // The first front: empty bins next to a bin with data.
    let mut front: Vec<usize> =
        (0..BINS).into_par_iter().filter(|&i| todo[i] && neighbours(i).any(|k| known[k])).collect();
    let mut filled = 0;
    while !front.is_empty() {
        let vals: Vec<[f32; 3]> = front
            .par_iter()
            .map(|&i| {
                let (mut sum, mut n) = ([0f64; 3], 0u32);
                for k in neighbours(i).filter(|&k| known[k]) {
                    let v = table.stored_values()[k];
                    for c in 0..3 {
                        sum[c] += v[c] as f64;
                    }
                    n += 1;
                }
                sum.map(|x| (x / n.max(1) as f64) as f32)
            })
            .collect();
        for (&i, v) in front.iter().zip(&vals) {
            table.set_stored(i, *v);
            known[i] = true;
            todo[i] = false;
        }
        filled += front.len();
        let mut next: Vec<usize> = front.iter().flat_map(|&i| neighbours(i)).filter(|&k| todo[k]).collect();
        next.sort_unstable();
        next.dedup();
        front = next;
    }
    filled
}

type Record = (u32, [f32; 3]);

/// Spilled runs: files with no name (`tempfile::tempfile_in`: `O_TMPFILE` on Linux, unlinked at
/// once elsewhere), so that nothing is left behind however the process ends, SIGKILL included.
struct Spills(Vec<std::fs::File>);

/// Bins raw samples and reduces each bin with the robust average (see the module docs).
pub struct SampleTabulator {
    opts: TabulateOptions,
    run: Vec<Record>,
    spills: Spills,
    report: SampleReport,
    /// Names the input in errors.
    name: String,
}

impl SampleTabulator {
    pub fn new(opts: TabulateOptions, name: &str) -> SampleTabulator {
        let cap = opts.run_records.clamp(1, 1 << 28);
        SampleTabulator {
            opts: TabulateOptions { run_records: cap, ..opts },
            run: Vec::new(),
            spills: Spills(Vec::new()),
            report: SampleReport::default(),
            name: name.to_string(),
        }
    }

    /// Bin a batch of samples; `first` is the number (from 1) of the first one in the input,
    /// and `unit` its name in errors ("line" or "record").
    pub fn add(&mut self, samples: &[RawSample], first: u64, unit: &str) -> Result<(), MeasuredError> {
        let binned: Vec<Result<Option<Record>, String>> = samples
            .par_iter()
            .with_min_len(4096)
            .map(|s| {
                if !(s.wi.is_finite() && s.wo.is_finite()) {
                    return Err("a direction is not finite".to_string());
                }
                for (c, name) in super::merl::CHANNELS.iter().enumerate() {
                    super::check_value(s.value[c]).map_err(|p| format!("{name} value: {p}"))?;
                }
                let (Some(wi), Some(wo)) = (try_normalize(s.wi), try_normalize(s.wo)) else {
                    return Err("a direction has zero length".to_string());
                };
                if !(wi.z > 0.0 && wo.z > 0.0) {
                    return Ok(None);
                }
                let b = bin_of(wi, wo);
                let v = s.value;
                Ok(Some((
                    b.index() as u32,
                    [(v[0] / SCALE[0]) as f32, (v[1] / SCALE[1]) as f32, (v[2] / SCALE[2]) as f32],
                )))
            })
            .collect();
        for (k, r) in binned.into_iter().enumerate() {
            self.report.records += 1;
            match r {
                Ok(Some(rec)) => {
                    self.report.used += 1;
                    self.run.push(rec);
                    if self.run.len() >= self.opts.run_records {
                        self.spill()?;
                    }
                }
                Ok(None) => self.report.below_horizon += 1,
                Err(p) => return Err(MeasuredError::new(&self.name, format!("{unit} {}: {p}", first + k as u64))),
            }
        }
        Ok(())
    }

    fn spill(&mut self) -> Result<(), MeasuredError> {
        self.run.par_sort_unstable_by_key(|r| r.0);
        let dir = &self.opts.spill_dir;
        let io = |e: std::io::Error| MeasuredError::io(dir, "cannot write a temporary run in the folder", &e);
        let f = tempfile::tempfile_in(dir).map_err(io)?;
        let mut w = BufWriter::with_capacity(1 << 20, f.try_clone().map_err(io)?);
        let mut buf = Vec::with_capacity(16 * 4096);
        for chunk in self.run.chunks(4096) {
            buf.clear();
            for (b, v) in chunk {
                buf.extend_from_slice(&b.to_le_bytes());
                for c in v {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
            w.write_all(&buf).map_err(io)?;
        }
        w.flush().map_err(io)?;
        self.spills.0.push(f);
        self.run.clear();
        self.report.spilled_runs += 1;
        Ok(())
    }

    /// The table and the report.
    pub fn finish(mut self) -> Result<(MerlTable, SampleReport), MeasuredError> {
        let mut table = MerlTable::empty();
        let mut counts = vec![0u32; BINS];
        if self.spills.0.is_empty() {
            self.run.par_sort_unstable_by_key(|r| r.0);
            // Reduce in parallel over slices that start at bin boundaries.
            let run = std::mem::take(&mut self.run);
            let parts = split_at_bins(&run, 64);
            let results: Vec<Vec<(u32, [f32; 3], u32)>> = parts
                .par_iter()
                .map(|part| {
                    let mut out = Vec::new();
                    let mut scratch = Scratch::default();
                    for group in part.chunk_by(|a, b| a.0 == b.0) {
                        scratch.clear();
                        for (_, v) in group {
                            scratch.push(v);
                        }
                        out.push((group[0].0, scratch.robust_mean(), group.len() as u32));
                    }
                    out
                })
                .collect();
            for (bin, v, n) in results.into_iter().flatten() {
                table.set_stored(bin as usize, v);
                counts[bin as usize] = n;
            }
        } else {
            if !self.run.is_empty() {
                self.spill()?;
            }
            self.merge(&mut table, &mut counts)?;
        }
        if self.report.used == 0 {
            let problem = if self.report.records == 0 {
                format!(
                    "no records: a sample file holds CSV rows wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b or starts \
                     with the {} bytes '{}' of the binary format",
                    SAMPLES_MAGIC.len(),
                    String::from_utf8_lossy(SAMPLES_MAGIC)
                )
            } else {
                format!(
                    "no valid record: none of the {} records has both directions above the surface",
                    self.report.records
                )
            };
            return Err(MeasuredError::new(&self.name, problem));
        }
        let mut empty = 0;
        let mut empty_above = 0;
        for (i, &n) in counts.iter().enumerate() {
            self.report.max_per_bin = self.report.max_per_bin.max(n as u64);
            if n == 0 {
                empty += 1;
                if above_horizon(i) {
                    empty_above += 1;
                }
            }
        }
        self.report.empty_bins = empty;
        self.report.empty_bins_above_horizon = empty_above;
        if self.opts.fill {
            self.report.filled_bins = fill_missing(&mut table);
        }
        Ok((table, self.report.clone()))
    }

    fn merge(&mut self, table: &mut MerlTable, counts: &mut [u32]) -> Result<(), MeasuredError> {
        struct RunReader<'a> {
            r: BufReader<&'a std::fs::File>,
            head: Option<Record>,
            dir: &'a Path,
        }
        impl RunReader<'_> {
            fn advance(&mut self) -> Result<(), MeasuredError> {
                let mut b = [0u8; 16];
                match self.r.read_exact(&mut b) {
                    Ok(()) => {
                        let f = |k: usize| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
                        self.head = Some((u32::from_le_bytes([b[0], b[1], b[2], b[3]]), [f(4), f(8), f(12)]));
                        Ok(())
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                        self.head = None;
                        Ok(())
                    }
                    Err(e) => Err(MeasuredError::io(self.dir, "cannot read a temporary run in the folder", &e)),
                }
            }
        }
        let mut readers = Vec::new();
        // 64 MiB of read buffers in all, at most 1 MiB a run.
        let buffer = ((64usize << 20) / self.spills.0.len().max(1)).clamp(1 << 12, 1 << 20);
        let dir = self.opts.spill_dir.as_path();
        for mut f in &self.spills.0 {
            f.seek(std::io::SeekFrom::Start(0))
                .map_err(|e| MeasuredError::io(dir, "cannot read a temporary run in the folder", &e))?;
            let mut r = RunReader { r: BufReader::with_capacity(buffer, f), head: None, dir };
            r.advance()?;
            readers.push(r);
        }
        let mut scratch = Scratch::default();
        let mut rng = crate::sampling::Sampler::new(0x7ab, 1);
        while let Some(bin) = readers.iter().filter_map(|r| r.head.map(|h| h.0)).min() {
            scratch.clear();
            let mut n = 0u64;
            for r in readers.iter_mut() {
                while let Some((b, v)) = r.head {
                    if b != bin {
                        break;
                    }
                    n += 1;
                    if scratch.len() < MAX_PER_BIN {
                        scratch.push(&v);
                    } else {
                        // Reservoir sampling keeps a uniform subset of the bin's values.
                        let j = (rng.next_u64() % n) as usize;
                        if j < MAX_PER_BIN {
                            scratch.replace(j, &v);
                        }
                    }
                    r.advance()?;
                }
            }
            table.set_stored(bin as usize, scratch.robust_mean());
            counts[bin as usize] = n.min(u32::MAX as u64) as u32;
        }
        Ok(())
    }
}

/// Split a bin-sorted run into about `parts` slices, each starting at a new bin.
fn split_at_bins(run: &[Record], parts: usize) -> Vec<&[Record]> {
    let mut out = Vec::new();
    let step = run.len().div_ceil(parts.max(1)).max(1);
    let mut start = 0;
    while start < run.len() {
        let mut end = (start + step).min(run.len());
        while end < run.len() && run[end].0 == run[end - 1].0 {
            end += 1;
        }
        out.push(&run[start..end]);
        start = end;
    }
    out
}

/// Per-channel values of one bin.
#[derive(Default)]
struct Scratch {
    c: [Vec<f32>; 3],
}

impl Scratch {
    fn clear(&mut self) {
        self.c.iter_mut().for_each(|v| v.clear());
    }
    fn len(&self) -> usize {
        self.c[0].len()
    }
    fn push(&mut self, v: &[f32; 3]) {
        for (c, &x) in self.c.iter_mut().zip(v) {
            c.push(x);
        }
    }
    fn replace(&mut self, j: usize, v: &[f32; 3]) {
        for (c, &x) in self.c.iter_mut().zip(v) {
            c[j] = x;
        }
    }
    /// Per channel: drop the lowest and highest quarter, average the rest; clamped at 0.
    fn robust_mean(&mut self) -> [f32; 3] {
        let mut out = [0f32; 3];
        for (o, c) in out.iter_mut().zip(self.c.iter_mut()) {
            *o = trimmed_mean(c).max(0.0) as f32;
        }
        out
    }
}

/// Mean of the values after dropping floor(n/4) from each end of their sorted order.
pub fn trimmed_mean(v: &mut [f32]) -> f64 {
    let n = v.len();
    if n == 0 {
        return 0.0;
    }
    let k = n / 4;
    v.sort_unstable_by(|a, b| a.total_cmp(b));
    let kept = &v[k..n - k];
    kept.iter().map(|&x| x as f64).sum::<f64>() / kept.len() as f64
}

// ---------------------------------------------------------------------------------------------
// Reading sample files

/// Bytes per read block of a sample file.
const BLOCK_BYTES: usize = 8 << 20;

/// The longest line of a CSV sample file (nine numbers need under 300 bytes).
const MAX_CSV_LINE: usize = 64 << 10;

/// Feed a sample file (CSV or binary, told apart by the magic bytes) to `tab`; `progress`
/// receives the number of bytes read so far.
pub fn read_samples(
    path: &Path,
    tab: &mut SampleTabulator,
    progress: &mut dyn FnMut(u64),
) -> Result<(), MeasuredError> {
    let name = path.display().to_string();
    let mut f = std::fs::File::open(path).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    let meta = f.metadata().map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    if meta.is_dir() {
        return Err(MeasuredError::new(name, "is a folder, not a sample file"));
    }
    if !meta.is_file() {
        // A device or a pipe has no size: the binary format's record count and the progress need
        // one, and `/dev/zero` would never end.
        return Err(MeasuredError::new(
            name,
            "is not a regular file (a pipe or a device); a sample file is read from disk: save the stream to a file first",
        ));
    }
    read_samples_from(&mut f, meta.len(), path, tab, progress)
}

/// Feed samples from a reader of `len` bytes (CSV or binary) to `tab`; `path` names the input.
pub fn read_samples_from(
    f: &mut dyn Read,
    len: u64,
    path: &Path,
    tab: &mut SampleTabulator,
    progress: &mut dyn FnMut(u64),
) -> Result<(), MeasuredError> {
    let name = path.display().to_string();
    let mut head = Vec::with_capacity(8);
    f.take(8).read_to_end(&mut head).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
    if head.as_slice() == SAMPLES_MAGIC {
        let body = len.saturating_sub(8);
        if !body.is_multiple_of(RECORD_BYTES as u64) {
            return Err(MeasuredError::new(
                name,
                format!(
                    "{body} bytes of records do not divide into {RECORD_BYTES}-byte records ({} left over)",
                    body % RECORD_BYTES as u64
                ),
            ));
        }
        read_binary(f, len, path, tab, progress)
    } else {
        read_csv(head, f, len, path, tab, progress)
    }
}

fn read_binary(
    f: &mut dyn Read,
    len: u64,
    path: &Path,
    tab: &mut SampleTabulator,
    progress: &mut dyn FnMut(u64),
) -> Result<(), MeasuredError> {
    let per_block = (BLOCK_BYTES / RECORD_BYTES).min((len / RECORD_BYTES as u64) as usize + 1);
    let mut buf = vec![0u8; per_block * RECORD_BYTES];
    let mut done = 8u64;
    let mut first = 1u64;
    let mut samples = Vec::with_capacity(per_block);
    loop {
        let got = read_full(f, &mut buf).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        if got % RECORD_BYTES != 0 {
            return Err(MeasuredError::new(
                path.display().to_string(),
                "the file ends inside a record (it changed while being read?)",
            ));
        }
        samples.clear();
        samples.par_extend(buf[..got].par_chunks_exact(RECORD_BYTES).map(|r| {
            let g = |k: usize| f32::from_le_bytes([r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]]) as f64;
            RawSample {
                wi: Vec3::new(g(0), g(1), g(2)),
                wo: Vec3::new(g(3), g(4), g(5)),
                value: Rgb::new(g(6), g(7), g(8)),
            }
        }));
        tab.add(&samples, first, "record")?;
        first += samples.len() as u64;
        done += got as u64;
        progress(done);
        if got < buf.len() {
            return Ok(());
        }
    }
}

fn parse_csv_line(line: &str) -> Result<Option<RawSample>, String> {
    let line = line.split('#').next().unwrap_or("").trim();
    if line.is_empty() {
        return Ok(None);
    }
    let mut v = [0f64; 9];
    let mut n = 0;
    for field in line.split(',') {
        let field = field.trim();
        if n == 9 {
            return Err("more than 9 fields; each row has wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b".to_string());
        }
        v[n] = field
            .parse::<f64>()
            .map_err(|_| format!("'{}' is not a number", field.chars().take(40).collect::<String>()))?;
        n += 1;
    }
    if n != 9 {
        return Err(format!("{n} fields; each row has 9: wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,r,g,b"));
    }
    Ok(Some(RawSample {
        wi: Vec3::new(v[0], v[1], v[2]),
        wo: Vec3::new(v[3], v[4], v[5]),
        value: Rgb::new(v[6], v[7], v[8]),
    }))
}

fn read_csv(
    head: Vec<u8>,
    f: &mut dyn Read,
    len: u64,
    path: &Path,
    tab: &mut SampleTabulator,
    progress: &mut dyn FnMut(u64),
) -> Result<(), MeasuredError> {
    let name = path.display().to_string();
    let mut pending = head;
    let mut buf = vec![0u8; BLOCK_BYTES.min(len as usize + 1)];
    let mut done = pending.len() as u64;
    let mut line_no = 1u64; // number of the first line in `pending`
    let mut first_data = true;
    let mut eof = false;
    while !eof {
        let got = read_full(f, &mut buf).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        done += got as u64;
        eof = got < buf.len();
        pending.extend_from_slice(&buf[..got]);
        let cut = if eof {
            pending.len()
        } else {
            match pending.iter().rposition(|&b| b == b'\n') {
                Some(p) => p + 1,
                None if pending.len() > MAX_CSV_LINE => {
                    return Err(MeasuredError::new(
                        name,
                        format!("line {line_no} is longer than {MAX_CSV_LINE} bytes"),
                    ));
                }
                None => continue,
            }
        };
        let block = std::str::from_utf8(&pending[..cut])
            .map_err(|e| MeasuredError::new(&name, format!("near line {line_no}: not UTF-8 text: {e}")))?;
        let mut lines: Vec<&str> = block.lines().collect();
        // A header line of names before any data.
        let mut skip = 0;
        if first_data && let Some(k) = lines.iter().position(|l| !l.split('#').next().unwrap_or("").trim().is_empty()) {
            let l = lines[k].split('#').next().unwrap_or("");
            if l.split(',').all(|t| t.trim().parse::<f64>().is_err()) {
                skip = k + 1;
            }
            first_data = false;
        }
        let parsed: Vec<Result<Option<RawSample>, String>> =
            lines[skip..].par_iter().with_min_len(4096).map(|l| parse_csv_line(l)).collect();
        let mut samples = Vec::with_capacity(parsed.len());
        let mut numbers = Vec::with_capacity(parsed.len());
        for (k, p) in parsed.into_iter().enumerate() {
            let this_line = line_no + (skip + k) as u64;
            match p {
                Ok(Some(s)) => {
                    samples.push(s);
                    numbers.push(this_line);
                }
                Ok(None) => {}
                Err(e) => return Err(MeasuredError::new(&name, format!("line {this_line}: {e}"))),
            }
        }
        // Report errors by line: add in runs of consecutive lines.
        let mut start = 0;
        while start < samples.len() {
            let mut end = start + 1;
            while end < samples.len() && numbers[end] == numbers[end - 1] + 1 {
                end += 1;
            }
            tab.add(&samples[start..end], numbers[start], "line")?;
            start = end;
        }
        line_no += lines.len() as u64;
        lines.clear();
        pending.drain(..cut);
        progress(done);
    }
    Ok(())
}

/// Write samples in the binary format (through a temporary file renamed into place).
pub fn write_binary_samples(path: &Path, samples: impl Iterator<Item = RawSample>) -> Result<u64, MeasuredError> {
    let mut n = 0u64;
    super::write_atomically(path, |w| {
        w.write_all(SAMPLES_MAGIC)?;
        let mut buf = Vec::with_capacity(RECORD_BYTES * 4096);
        for s in samples {
            for x in [s.wi.x, s.wi.y, s.wi.z, s.wo.x, s.wo.y, s.wo.z, s.value[0], s.value[1], s.value[2]] {
                buf.extend_from_slice(&(x as f32).to_le_bytes());
            }
            n += 1;
            if buf.len() >= RECORD_BYTES * 4096 {
                w.write_all(&buf)?;
                buf.clear();
            }
        }
        w.write_all(&buf)
    })?;
    Ok(n)
}

/// Tabulate a sample file into a table (see [`SampleTabulator`]); spilled runs go next to
/// `spill_dir`.
pub fn tabulate_file(
    path: &Path,
    opts: TabulateOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<(MerlTable, SampleReport), MeasuredError> {
    let mut tab = SampleTabulator::new(opts, &path.display().to_string());
    read_samples(path, &mut tab, progress)?;
    tab.finish()
}
