//! Path-safe access to the data folder (`--data`): a relative path given by a client is
//! accepted only if it names a regular file that, after every symbolic link is resolved, lies
//! under the folder. Absolute paths and `..` components are refused before the file system is
//! consulted (403); a path that does not exist is 404; a path whose resolution leaves the
//! folder (a symbolic link pointing outside) is 403.

use crate::error::ApiError;
use std::path::{Component, Path, PathBuf};

/// The data folder, canonicalised once at start-up.
#[derive(Clone, Debug)]
pub struct DataRoot {
    root: PathBuf,
}

impl DataRoot {
    /// Open a data folder; an error line if it is missing or not a folder.
    pub fn open(dir: &Path) -> Result<DataRoot, String> {
        let root = dir
            .canonicalize()
            .map_err(|e| format!("--data '{}': {}", dir.display(), brdfkit::material::io_reason(&e)))?;
        if !root.is_dir() {
            return Err(format!("--data '{}' is not a folder", dir.display()));
        }
        Ok(DataRoot { root })
    }

    /// The canonical folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// Whether a canonical path lies under the folder.
    pub fn contains(&self, canonical: &Path) -> bool {
        canonical.starts_with(&self.root)
    }

    /// The path of a canonical file under the folder, relative to it, with `/` separators.
    pub fn relative(&self, canonical: &Path) -> Option<String> {
        let rel = canonical.strip_prefix(&self.root).ok()?;
        let parts: Vec<&str> = rel.components().filter_map(|c| c.as_os_str().to_str()).collect();
        if parts.is_empty() { None } else { Some(parts.join("/")) }
    }

    /// Resolve a client's relative path to a canonical file under the folder.
    pub fn resolve(&self, rel: &str) -> Result<PathBuf, ApiError> {
        check_relative(rel)?;
        let joined = self.root.join(rel);
        let canonical =
            joined.canonicalize().map_err(|_| ApiError::not_found(format!("no file '{rel}' under --data")))?;
        if !self.contains(&canonical) {
            return Err(ApiError::forbidden(format!("'{rel}' resolves outside the --data folder")));
        }
        if !canonical.is_file() {
            return Err(ApiError::not_found(format!("'{rel}' under --data is not a file")));
        }
        Ok(canonical)
    }
}

/// Refuse what is not a plain relative path (before touching the file system).
pub fn check_relative(rel: &str) -> Result<(), ApiError> {
    if rel.is_empty() {
        return Err(ApiError::bad_request("empty file path"));
    }
    if rel.contains('\0') {
        return Err(ApiError::bad_request("file path contains a NUL character"));
    }
    if rel.len() > 4096 {
        return Err(ApiError::bad_request("file path is longer than 4096 bytes"));
    }
    // A leading separator or drive letter is absolute on some system; refuse either spelling.
    let looks_absolute = rel.starts_with('/')
        || rel.starts_with('\\')
        || rel.as_bytes().get(1) == Some(&b':')
        || Path::new(rel).is_absolute();
    if looks_absolute {
        return Err(ApiError::forbidden(format!(
            "absolute path '{rel}' refused: files are served only from under --data"
        )));
    }
    for c in Path::new(rel).components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => {
                return Err(ApiError::forbidden(format!("path '{rel}' refused: '..' is not allowed")));
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(ApiError::forbidden(format!("absolute path '{rel}' refused")));
            }
        }
    }
    // `..` hidden behind backslashes (a Windows separator) is refused too.
    if rel.split(['/', '\\']).any(|p| p == "..") {
        return Err(ApiError::forbidden(format!("path '{rel}' refused: '..' is not allowed")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_are_checked_before_the_file_system() {
        assert!(check_relative("a/b.binary").is_ok());
        assert!(check_relative("./a.csv").is_ok());
        for bad in ["../x", "a/../../x", "/etc/passwd", "\\x", "C:\\x", "a\\..\\b", "a/.."] {
            let e = check_relative(bad).unwrap_err();
            assert_eq!(e.status, axum::http::StatusCode::FORBIDDEN, "{bad}");
        }
        assert_eq!(check_relative("").unwrap_err().status, axum::http::StatusCode::BAD_REQUEST);
        assert_eq!(check_relative("a\0b").unwrap_err().status, axum::http::StatusCode::BAD_REQUEST);
    }
}
