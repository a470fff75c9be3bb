//! The pairs text format of `brdfkit eval`: one direction pair a line, `wo_x wo_y wo_z wi_x wi_y
//! wi_z`, separated by spaces or commas, `#` starting a comment, blank lines ignored. Directions
//! are normalised. Read in bounded chunks: a line is at most [`MAX_LINE_BYTES`] long, so that
//! memory stays bounded whatever the input (`/dev/zero` included).

use crate::geometry::{Vec3, try_normalize};
use std::io::{BufRead, Read};

/// The longest line of a pairs file, in bytes.
pub const MAX_LINE_BYTES: usize = 4096;

/// One line: the pair, `None` for a blank or comment line, or what is wrong with it.
pub fn parse_line(line: &str) -> Result<Option<(Vec3, Vec3)>, String> {
    let content = line.split('#').next().unwrap_or("");
    if content.trim().is_empty() {
        return Ok(None);
    }
    if content.contains(',') && content.split(',').any(|f| f.trim().is_empty()) {
        return Err("an empty field (two commas with nothing between them, or a comma at an end)".to_string());
    }
    let mut v = [0.0f64; 6];
    let mut n = 0;
    for f in content.split(|c: char| c == ',' || c.is_whitespace()).filter(|f| !f.is_empty()) {
        if n == 6 {
            return Err(format!(
                "more than 6 numbers (wo_x wo_y wo_z wi_x wi_y wi_z), found {}",
                content.split(|c: char| c == ',' || c.is_whitespace()).filter(|f| !f.is_empty()).count()
            ));
        }
        let x = f.parse::<f64>().map_err(|_| format!("'{}' is not a number", crate::text::excerpt(f)))?;
        if !x.is_finite() {
            return Err(format!("'{}' is not a finite number", crate::text::excerpt(f)));
        }
        v[n] = x;
        n += 1;
    }
    if n != 6 {
        return Err(format!("expected 6 numbers (wo_x wo_y wo_z wi_x wi_y wi_z), found {n}"));
    }
    let wo = try_normalize(Vec3::new(v[0], v[1], v[2])).ok_or("wo has zero length")?;
    let wi = try_normalize(Vec3::new(v[3], v[4], v[5])).ok_or("wi has zero length")?;
    Ok(Some((wo, wi)))
}

/// Reads the lines of a pairs input in chunks, each line at most [`MAX_LINE_BYTES`].
pub struct ChunkReader<R> {
    r: R,
    /// Number of lines read so far.
    line: u64,
    done: bool,
}

/// The lines of one chunk: the text of each, and the number (from 1) of the first.
#[derive(Default)]
pub struct Chunk {
    pub text: Vec<u8>,
    /// Line `k` of the chunk is `text[ends[k - 1]..ends[k]]` (from 0 for the first).
    pub ends: Vec<usize>,
    pub first_line: u64,
}

impl Chunk {
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Line `k` of the chunk, as bytes (its newline removed).
    pub fn line(&self, k: usize) -> &[u8] {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        let l = &self.text[start..self.ends[k]];
        let l = l.strip_suffix(b"\n").unwrap_or(l);
        l.strip_suffix(b"\r").unwrap_or(l)
    }

    /// Parse line `k`: an error names the line number.
    pub fn parse(&self, k: usize) -> Result<Option<(Vec3, Vec3)>, String> {
        let n = self.first_line + k as u64;
        let s = std::str::from_utf8(self.line(k)).map_err(|_| format!("line {n}: not UTF-8 text"))?;
        parse_line(s).map_err(|e| format!("line {n}: {e}"))
    }
}

impl<R: BufRead> ChunkReader<R> {
    pub fn new(r: R) -> ChunkReader<R> {
        ChunkReader { r, line: 0, done: false }
    }

    /// Read up to `max_lines` lines, or lines until the chunk holds `max_bytes`, into `chunk`
    /// (replacing what it held); `Ok(false)` at the end of the input. A line longer than
    /// [`MAX_LINE_BYTES`] is an error naming it.
    pub fn next_chunk(&mut self, chunk: &mut Chunk, max_lines: usize, max_bytes: usize) -> Result<bool, String> {
        chunk.text.clear();
        chunk.ends.clear();
        chunk.first_line = self.line + 1;
        while !self.done && chunk.ends.len() < max_lines && chunk.text.len() < max_bytes {
            let start = chunk.text.len();
            let got = (&mut self.r)
                .take(MAX_LINE_BYTES as u64 + 1)
                .read_until(b'\n', &mut chunk.text)
                .map_err(|e| format!("line {}: cannot read: {}", self.line + 1, crate::fileio::reason(&e)))?;
            if got == 0 {
                self.done = true;
                break;
            }
            self.line += 1;
            let ended = chunk.text.last() == Some(&b'\n');
            if got > MAX_LINE_BYTES && !(ended && got == MAX_LINE_BYTES + 1) {
                return Err(format!("line {} is longer than {MAX_LINE_BYTES} bytes", self.line));
            }
            if !ended {
                self.done = true;
            }
            chunk.ends.push(start + got);
        }
        Ok(!chunk.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_parse_and_fail_clearly() {
        let (wo, wi) = parse_line("0 0 2, 0,0,1 # comment").unwrap().unwrap();
        assert_eq!((wo.z, wi.z), (1.0, 1.0));
        assert_eq!(parse_line("  # only a comment").unwrap(), None);
        assert!(parse_line("0,,0,1,0,0,1").unwrap_err().contains("empty field"));
        assert!(parse_line("0,0,1,0,0,1,").unwrap_err().contains("empty field"));
        assert!(parse_line("0 0 1 0 0").unwrap_err().contains("found 5"));
        assert!(parse_line("0 0 1 0 0 1 1").unwrap_err().contains("found 7"));
        assert!(parse_line("0 0 1 0 0 nan").unwrap_err().contains("not a finite"));
        assert!(parse_line("0 0 0 0 0 1").unwrap_err().contains("wo has zero length"));
        assert!(parse_line("0 0 1 0 0 \u{1b}[31m").unwrap_err().contains("\\u{1b}"));
    }

    #[test]
    fn chunks_are_bounded() {
        let text = "0 0 1 0 0 1\n\n0 0 1 0 1 1\r\n0 0 1 1 0 1";
        let mut r = ChunkReader::new(text.as_bytes());
        let mut c = Chunk::default();
        assert!(r.next_chunk(&mut c, 2, 1 << 20).unwrap());
        assert_eq!((c.len(), c.first_line), (2, 1));
        assert!(c.parse(1).unwrap().is_none());
        assert!(r.next_chunk(&mut c, 2, 1 << 20).unwrap());
        assert_eq!((c.len(), c.first_line), (2, 3));
        assert_eq!(c.line(0), b"0 0 1 0 1 1");
        assert!(c.parse(1).unwrap().is_some());
        assert!(!r.next_chunk(&mut c, 2, 1 << 20).unwrap());
        let zeros = std::io::repeat(0).take(1 << 30);
        let mut r = ChunkReader::new(std::io::BufReader::new(zeros));
        let e = r.next_chunk(&mut c, 10, 1 << 20).err().unwrap();
        assert!(e.contains("line 1 is longer than"), "{e}");
        let exact = format!("{}\n", " ".repeat(MAX_LINE_BYTES));
        let mut r = ChunkReader::new(exact.as_bytes());
        assert!(r.next_chunk(&mut c, 10, 1 << 20).unwrap(), "a line of the longest length with its newline is fine");
    }
}
