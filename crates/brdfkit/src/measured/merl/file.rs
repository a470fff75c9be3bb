//! Reading and writing MERL `.binary` files.

use super::{BINS, Bin, CHANNELS, FILE_BYTES, MISSING, MerlTable, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES};
use crate::measured::{MeasuredError, write_atomically};
use std::path::Path;

impl MerlTable {
    /// Parse a `.binary` file's bytes; `name` names it in errors.
    pub fn from_bytes(bytes: &[u8], name: &str) -> Result<MerlTable, MeasuredError> {
        let n = check_header(bytes.get(..12.min(bytes.len())).unwrap_or(&[]), bytes.len() as u64, name)?;
        let body = &bytes[12..];
        let mut values = vec![[0f32; 3]; n];
        for (c, block) in body.chunks_exact(8 * n).enumerate().take(3) {
            for (k, (slot, raw)) in values.iter_mut().zip(block.chunks_exact(8)).enumerate() {
                slot[c] = convert(raw, c, k, name)?;
            }
        }
        valid_table(values, name)
    }

    /// Read a `.binary` file.
    pub fn read(path: &Path) -> Result<MerlTable, MeasuredError> {
        use std::io::Read;
        let name = path.display().to_string();
        let mut f = std::fs::File::open(path).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        let meta = f.metadata().map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        if meta.is_dir() {
            return Err(MeasuredError::new(name, "is a folder, not a MERL table"));
        }
        if !meta.is_file() {
            // A pipe or a device: no size to check first; read it as a stream, at most one byte
            // more than a table.
            let mut bytes = Vec::new();
            (&mut f)
                .take(FILE_BYTES + 1)
                .read_to_end(&mut bytes)
                .map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
            return MerlTable::from_bytes(&bytes, &name);
        }
        let mut header = [0u8; 12];
        let got =
            crate::fileio::read_full(&mut f, &mut header).map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        let n = check_header(&header[..got], meta.len(), &name)?;
        // The file's size is now known to be exactly the table's.
        let mut body = Vec::with_capacity(24 * n);
        (&mut f)
            .take(24 * n as u64 + 1)
            .read_to_end(&mut body)
            .map_err(|e| MeasuredError::io(path, "cannot read", &e))?;
        if body.len() != 24 * n {
            return Err(MeasuredError::new(
                name,
                format!("the file changed while being read ({} bytes of table data, {} expected)", body.len(), 24 * n),
            ));
        }
        let mut values = vec![[0f32; 3]; n];
        // In parallel, with the checks' fast path; a value that fails them sends the table to
        // the serial pass, which names the first bad value in file order.
        use rayon::prelude::*;
        const PART: usize = 1 << 14;
        let ok = values.par_chunks_mut(PART).enumerate().all(|(p, part)| {
            (0..3).all(|c| {
                let raw = &body[8 * (c * n + p * PART)..];
                part.iter_mut().zip(raw.chunks_exact(8)).all(|(slot, raw)| match convert_fast(raw, c) {
                    Some(v) => {
                        slot[c] = v;
                        true
                    }
                    None => false,
                })
            })
        });
        if !ok {
            for (c, block) in body.chunks_exact(8 * n).enumerate() {
                for (k, (slot, raw)) in values.iter_mut().zip(block.chunks_exact(8)).enumerate() {
                    slot[c] = convert(raw, c, k, &name)?;
                }
            }
        }
        valid_table(values, &name)
    }

    /// The `.binary` encoding of the table: three int32 dimensions, then each channel's values
    /// as float64 in bin order (missing bins as -1), converted in parallel.
    pub fn to_bytes(&self) -> Vec<u8> {
        use rayon::prelude::*;
        let mut out = vec![0u8; FILE_BYTES as usize];
        let (header, body) = out.split_at_mut(12);
        for (d, h) in [THETA_H_RES, THETA_D_RES, PHI_D_RES].into_iter().zip(header.chunks_exact_mut(4)) {
            h.copy_from_slice(&(d as i32).to_le_bytes());
        }
        for (c, channel) in body.chunks_exact_mut(8 * self.values.len()).enumerate() {
            channel.par_chunks_mut(8 * 4096).enumerate().for_each(|(ci, chunk)| {
                for (b, v) in chunk.chunks_exact_mut(8).zip(&self.values[ci * 4096..]) {
                    let x = if v[c] < 0.0 { -1.0 } else { v[c] as f64 };
                    b.copy_from_slice(&x.to_le_bytes());
                }
            });
        }
        out
    }

    /// Write a `.binary` file (through a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<(), MeasuredError> {
        write_atomically(path, |w| w.write_all(&self.to_bytes()))
    }
}

/// The table of `values`, refused when no bin has data (no valid record).
fn valid_table(values: Vec<[f32; 3]>, name: &str) -> Result<MerlTable, MeasuredError> {
    if !values.iter().any(|v| v.iter().all(|&c| c >= 0.0)) {
        return Err(MeasuredError::new(name, "no valid bin: every bin of the table is missing (negative)"));
    }
    Ok(MerlTable { values })
}

/// Validate the header (`header` holds up to its first 12 bytes) against the file's size;
/// returns the number of bins.
fn check_header(header: &[u8], file_len: u64, name: &str) -> Result<usize, MeasuredError> {
    let bad = |p: String| MeasuredError::new(name, p);
    if header.len() < 12 {
        return Err(bad(format!(
            "truncated: {file_len} bytes, shorter than the 12-byte header of three int32 dimensions"
        )));
    }
    let d: Vec<i32> = header.chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if let Some(k) = d.iter().position(|&x| x <= 0) {
        return Err(bad(format!(
            "dimension {} is {} (dimensions {} x {} x {}; a MERL table has 90 x 90 x 180)",
            k + 1,
            d[k],
            d[0],
            d[1],
            d[2]
        )));
    }
    let n = (d[0] as u64).checked_mul(d[1] as u64).and_then(|x| x.checked_mul(d[2] as u64));
    let bytes = n.and_then(|n| n.checked_mul(24)).and_then(|b| b.checked_add(12));
    let Some(bytes) = bytes else {
        return Err(bad(format!(
            "dimensions {} x {} x {} overflow: their product times 24 bytes does not fit in 64 bits",
            d[0], d[1], d[2]
        )));
    };
    if (d[0] as usize, d[1] as usize, d[2] as usize) != (THETA_H_RES, THETA_D_RES, PHI_D_RES) {
        return Err(bad(format!(
            "dimensions {} x {} x {} ({bytes} bytes of data); a MERL table has 90 x 90 x 180",
            d[0], d[1], d[2]
        )));
    }
    if file_len < FILE_BYTES {
        return Err(bad(format!("truncated: {file_len} bytes, a 90 x 90 x 180 table needs {FILE_BYTES}")));
    }
    if file_len > FILE_BYTES {
        return Err(bad(format!(
            "oversized: {file_len} bytes, a 90 x 90 x 180 table has {FILE_BYTES} ({} trailing bytes)",
            file_len - FILE_BYTES
        )));
    }
    Ok(BINS)
}

/// `convert` for a value that passes its checks, None for one that does not (`convert` then
/// says why): the same rule without building a message.
#[inline]
fn convert_fast(raw: &[u8], channel: usize) -> Option<f32> {
    let v = f64::from_le_bytes([raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6], raw[7]]);
    (crate::measured::is_valid_value(v * SCALE[channel]) && v.abs() <= f32::MAX as f64).then_some(if v < 0.0 {
        MISSING
    } else {
        v as f32
    })
}

#[inline]
fn convert(raw: &[u8], channel: usize, k: usize, name: &str) -> Result<f32, MeasuredError> {
    let v = f64::from_le_bytes([raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6], raw[7]]);
    // The validity rule on the BRDF value (stored value times the channel's scale); a negative
    // stored value marks a missing bin.
    match crate::measured::check_value(v * SCALE[channel]) {
        Ok(_) if v.abs() <= f32::MAX as f64 => Ok(if v < 0.0 { MISSING } else { v as f32 }),
        r => {
            let b = Bin::from_index(k);
            let what = match r {
                Err(p) => p,
                Ok(_) => format!("stored value {}, beyond the range of f32", crate::text::number(v)),
            };
            Err(MeasuredError::new(
                name,
                format!(
                    "{} value #{k} (theta_h bin {}, theta_d bin {}, phi_d bin {}): {what}",
                    CHANNELS[channel], b.theta_h, b.theta_d, b.phi_d
                ),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_checked() {
        let mut bytes = Vec::new();
        for d in [90i32, 90, 180] {
            bytes.extend_from_slice(&d.to_le_bytes());
        }
        let e = MerlTable::from_bytes(&bytes, "x.binary").unwrap_err();
        assert!(e.problem.contains("truncated"), "{e}");
        let e = MerlTable::from_bytes(&bytes[..7], "x.binary").unwrap_err();
        assert!(e.problem.contains("header"), "{e}");
        let mut big = Vec::new();
        for d in [i32::MAX, i32::MAX, i32::MAX] {
            big.extend_from_slice(&d.to_le_bytes());
        }
        let e = MerlTable::from_bytes(&big, "x.binary").unwrap_err();
        assert!(e.problem.contains("overflow"), "{e}");
    }
}
