//! Files in and out, the same way for every reader and writer of brdfkit.
//!
//! - Reads are bounded: [`read_capped`] reads at most a stated number of bytes from any kind of
//!   file (a regular file is refused from its size, before any allocation; a pipe or a device
//!   such as `/dev/zero` is read as a stream and refused as soon as it passes the cap).
//! - Outputs go through a [`Temporary`] beside the destination, renamed into place: a reader
//!   sees the old file or the whole new one, a failure leaves nothing behind, and a file that is
//!   replaced keeps its permissions. Every temporary of the process is registered, so that a
//!   signal handler ([`remove_temporaries`]) can delete them before the process ends.
//! - [`check_output`] is what a command asks before it starts working: the destination is not a
//!   folder, its folder exists and is writable, and it is not the same file as an input.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The largest material description (JSON or TOML) any reader accepts: 16 MiB.
pub const DESCRIPTION_BYTES: u64 = 16 << 20;

/// `n` bytes as a short size ("16 MiB", "1 GiB", "512 bytes").
pub fn size(n: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    for (u, name) in UNITS {
        if n >= u && n.is_multiple_of(u) {
            return format!("{} {name}", n / u);
        }
    }
    if n >= 1 << 20 { format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64) } else { format!("{n} bytes") }
}

/// The reason of an I/O error without Rust's "(os error N)" suffix.
pub fn reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// Why a bounded read failed.
#[derive(Debug)]
pub enum ReadError {
    Io(std::io::Error),
    Folder,
    /// More than this many bytes.
    TooLarge(u64),
    /// Not UTF-8 at this line and byte (from 1).
    NotUtf8 {
        line: usize,
        byte: usize,
    },
}

impl ReadError {
    /// The problem alone, for messages that name the file first ("FILE: problem").
    pub fn problem(&self, what: &str) -> String {
        match self {
            ReadError::Io(e) => format!("cannot read: {}", reason(e)),
            ReadError::Folder => "is a folder, not a file".to_string(),
            ReadError::TooLarge(limit) => format!("is larger than {} (the most a {what} may hold)", size(*limit)),
            ReadError::NotUtf8 { line, byte } => format!("is not UTF-8 text (line {line}, byte {byte})"),
        }
    }

    /// The whole message: "cannot read material file 'x.json': ..." or "material file 'x.json'
    /// is larger than ...".
    pub fn describe(&self, what: &str, path: &Path) -> String {
        match self {
            ReadError::Io(e) => format!("cannot read {what} '{}': {}", path.display(), reason(e)),
            _ => format!("{what} '{}' {}", path.display(), self.problem(what)),
        }
    }
}

/// The whole content of `path`, at most `limit` bytes. A regular file over the limit is refused
/// from its size; a stream is refused once it passes the limit.
pub fn read_capped(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(ReadError::Io)?;
    let meta = f.metadata().map_err(ReadError::Io)?;
    if meta.is_dir() {
        return Err(ReadError::Folder);
    }
    if meta.is_file() && meta.len() > limit {
        return Err(ReadError::TooLarge(limit));
    }
    // A regular file is read in one allocation of its size; a stream grows to the cap at most.
    let mut bytes = Vec::with_capacity(if meta.is_file() { meta.len() as usize } else { 1 << 16 });
    f.take(limit + 1).read_to_end(&mut bytes).map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge(limit));
    }
    Ok(bytes)
}

/// [`read_capped`] for text: UTF-8, with a leading byte-order mark skipped.
pub fn read_text_capped(path: &Path, limit: u64) -> Result<String, ReadError> {
    let mut bytes = read_capped(path, limit)?;
    if bytes.starts_with(b"\xef\xbb\xbf") {
        bytes.drain(..3);
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        ReadError::NotUtf8 { line, byte: at + 1 }
    })
}

/// Read into `buf` until it is full or the input ends (a pipe gives a few bytes a call),
/// retrying on EINTR; the number of bytes read, less than `buf.len()` only at the end.
pub fn read_full(r: &mut dyn Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// Text with a leading byte-order mark skipped.
pub fn skip_bom(s: &str) -> &str {
    s.strip_prefix('\u{feff}').unwrap_or(s)
}

// ---------------------------------------------------------------------------------------------
// Temporaries

/// Every temporary of this process that exists (or is about to), for [`remove_temporaries`].
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registry() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARIES.lock().unwrap_or_else(|p| p.into_inner())
}

/// Remove every registered temporary file and folder: what a handler of SIGINT or SIGTERM calls
/// before the process ends. Returns how many were removed.
pub fn remove_temporaries() -> usize {
    let mut reg = registry();
    let mut removed = 0;
    for p in reg.drain(..) {
        let gone = if p.is_dir() {
            // Renamed first: threads still writing into the folder by its path then fail to
            // create files in it, instead of adding one after `remove_dir_all` listed it (which
            // left the folder behind).
            let doomed = p.with_extension("removing");
            let p = if std::fs::rename(&p, &doomed).is_ok() { doomed } else { p };
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        removed += gone.is_ok() as usize;
    }
    removed
}

/// A hidden file or folder beside a destination, unique to this process, registered from before
/// it is created until it is renamed into place ([`Temporary::persist`]) or dropped (removed).
#[derive(Debug)]
pub struct Temporary {
    path: PathBuf,
    kept: bool,
}

impl Temporary {
    /// A name beside `dest` (`.NAME.PID.K.TAG`); nothing is created yet.
    pub fn beside(dest: &Path, tag: &str) -> Temporary {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let path = folder_of(dest).join(format!(".{name}.{}.{k}.{tag}", std::process::id()));
        registry().push(path.clone());
        Temporary { path, kept: false }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rename into place over `dest` (which must be in the same folder).
    pub fn persist(mut self, dest: &Path) -> std::io::Result<()> {
        std::fs::rename(&self.path, dest)?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.kept {
            let _ =
                if self.path.is_dir() { std::fs::remove_dir_all(&self.path) } else { std::fs::remove_file(&self.path) };
        }
        registry().retain(|p| p != &self.path);
    }
}

/// The folder of a path ("." for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Write a file atomically: `write` fills a temporary beside `path` (buffered), which is then
/// renamed over it. A file that is replaced keeps its permissions. As every writer of brdfkit,
/// it does not sync to disk before the rename: the guard is against a failed, interrupted or
/// killed process, not against power loss (for a 35 MB MERL table the `fsync` was 50 to 75 ms,
/// a seventh of `brdfkit db reconstruct`).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a folder"));
    }
    let tmp = Temporary::beside(path, "tmp");
    let f = std::fs::File::create(tmp.path())?;
    keep_permissions(path, &f);
    let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
    write(&mut w)?;
    drop(w.into_inner().map_err(|e| e.into_error())?);
    tmp.persist(path)
}

/// Give `new` the permissions of the file at `old`, if there is one (best effort: a file that
/// cannot take them keeps the default).
pub fn keep_permissions(old: &Path, new: &std::fs::File) {
    if let Ok(meta) = std::fs::metadata(old)
        && meta.is_file()
    {
        let _ = new.set_permissions(meta.permissions());
    }
}

/// Whether `a` and `b` name the same existing file (through links too).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// What a command checks before any work on an output file `out`: it is not a folder, its folder
/// exists and a file can be created there, and it is not the same file as one of `inputs`.
pub fn check_output(out: &Path, inputs: &[&Path]) -> Result<(), String> {
    let shown = out.display();
    if out.is_dir() {
        return Err(format!("cannot write '{shown}': it is a folder"));
    }
    let dir = folder_of(out);
    if !dir.is_dir() {
        return Err(format!("cannot write '{shown}': the folder '{}' does not exist", dir.display()));
    }
    if let Some(input) = inputs.iter().find(|i| same_file(out, i)) {
        return Err(format!(
            "cannot write '{shown}': it is the same file as the input '{}' (write to another path)",
            input.display()
        ));
    }
    // The only reliable test of writability (permissions, read-only mounts, ACLs, root): create a
    // file there.
    let probe = Temporary::beside(out, "probe");
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(probe.path())
        .map_err(|e| format!("cannot write '{shown}': cannot create a file in '{}': {}", dir.display(), reason(&e)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("brdfkit-fileio-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn reads_are_capped_for_files_and_streams() {
        let d = scratch("cap");
        let f = d.join("a.json");
        std::fs::write(&f, vec![b' '; 100]).unwrap();
        assert_eq!(read_capped(&f, 100).unwrap().len(), 100);
        let e = read_capped(&f, 99).unwrap_err().describe("material file", &f);
        assert!(e.contains("a.json' is larger than 99 bytes"), "{e}");
        #[cfg(unix)]
        {
            let e = read_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err().problem("material file");
            assert!(e.contains("larger than 1 MiB"), "{e}");
        }
        let e = read_capped(&d, 10).unwrap_err().problem("x");
        assert!(e.contains("is a folder"), "{e}");
        let e = read_capped(&d.join("none"), 10).unwrap_err().describe("material file", &d.join("none"));
        assert!(e.starts_with("cannot read material file '") && e.contains("none'"), "{e}");
        std::fs::write(&f, b"\xef\xbb\xbfok").unwrap();
        assert_eq!(read_text_capped(&f, 100).unwrap(), "ok");
        std::fs::write(&f, b"ok\n\xff").unwrap();
        let e = read_text_capped(&f, 100).unwrap_err().problem("x");
        assert!(e.contains("line 2, byte 4"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn atomic_writes_keep_permissions_and_leave_nothing() {
        let d = scratch("write");
        let f = d.join("t.bin");
        write_atomically(&f, |w| w.write_all(b"one")).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
            write_atomically(&f, |w| w.write_all(b"two")).unwrap();
            assert_eq!(std::fs::metadata(&f).unwrap().permissions().mode() & 0o777, 0o600);
        }
        let failed = write_atomically(&f, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("stopped"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "only the file itself is left");
        let kept: &[u8] = if cfg!(unix) { b"two" } else { b"one" };
        assert_eq!(std::fs::read(&f).unwrap(), kept, "a failed write leaves the old file");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn temporaries_are_registered_until_persisted_or_dropped() {
        let d = scratch("reg");
        let t = Temporary::beside(&d.join("x"), "tmp");
        std::fs::write(t.path(), b"x").unwrap();
        assert!(registry().contains(&t.path().to_path_buf()));
        let p = t.path().to_path_buf();
        drop(t);
        assert!(!p.exists() && !registry().contains(&p));
        let t = Temporary::beside(&d.join("y"), "tmp");
        std::fs::write(t.path(), b"y").unwrap();
        t.persist(&d.join("y")).unwrap();
        assert_eq!(std::fs::read(d.join("y")).unwrap(), b"y");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn outputs_are_checked_before_work() {
        let d = scratch("out");
        let input = d.join("in.exr");
        std::fs::write(&input, b"x").unwrap();
        assert!(check_output(&d.join("new.png"), &[&input]).is_ok());
        assert!(check_output(&input, &[&input]).unwrap_err().contains("same file as the input"));
        assert!(check_output(&d, &[]).unwrap_err().contains("it is a folder"));
        assert!(check_output(&d.join("no/such.png"), &[]).unwrap_err().contains("does not exist"));
        #[cfg(unix)]
        {
            let link = d.join("link.exr");
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(check_output(&link, &[&input]).is_err(), "a link to an input is the input");
        }
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), if cfg!(unix) { 2 } else { 1 }, "the probe is gone");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn sizes_read_well() {
        assert_eq!(size(16 << 20), "16 MiB");
        assert_eq!(size(1 << 30), "1 GiB");
        assert_eq!(size(99), "99 bytes");
    }
}
