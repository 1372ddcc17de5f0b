//! Reading a scene file with a bound on what is read, whatever the path is (issue 14).

use std::fs::File;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

use crate::error::{Error, Result};

fn unreadable(path: &Path, message: String) -> Error {
    Error::SceneFile {
        path: path.to_path_buf(),
        message,
    }
}

fn too_big(path: &Path, message: String) -> Error {
    Error::Limit {
        path: path.to_path_buf(),
        loc: None,
        field: "file size".into(),
        message,
    }
}

/// What a non-regular file is, in words.
fn kind(t: std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// Reads at most `limit` bytes of the regular file at `path`. The file is opened without
/// blocking (a FIFO with no writer would block an ordinary open for ever) and refused when it
/// is not a regular file; the read stops one byte past `limit` whatever the file system says
/// the length is. Errors are [`Error::SceneFile`] (exit code 2) or, past the limit,
/// [`Error::Limit`].
pub fn read_capped(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let file = File::options()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| unreadable(path, e.to_string()))?;
    let meta = file
        .metadata()
        .map_err(|e| unreadable(path, e.to_string()))?;
    if !meta.file_type().is_file() {
        return Err(unreadable(
            path,
            format!("is {}, not a scene file", kind(meta.file_type())),
        ));
    }
    if meta.len() > limit {
        return Err(too_big(
            path,
            format!("{} bytes, at most {limit}", meta.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| unreadable(path, e.to_string()))?;
    if bytes.len() as u64 > limit {
        // The file grew after it was looked at, or its length was not its size.
        return Err(too_big(
            path,
            format!("more than {limit} bytes, at most {limit}"),
        ));
    }
    Ok(bytes)
}
