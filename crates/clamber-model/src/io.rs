//! Reading and writing clamber's files: one serde schema, RON or JSON chosen by the file's extension, read
//! with a size limit and written atomically.
//!
//! Every file clamber reads whole (problems, robots, terrains, plans, models) goes through [`read_text`]:
//!
//! - only regular files are read: a FIFO, a device (`/dev/zero`), a socket or a directory is refused before
//!   anything is read, so a reader can neither block forever nor fill memory;
//! - at most [`MAX_FILE_BYTES`] are read; a larger file is refused with its size;
//! - the text must be UTF-8.
//!
//! Every file clamber writes goes through [`write_atomic`]: the bytes go to a temporary file in the same
//! directory, which is flushed to disk and then renamed over the target, so a reader (or a killed writer)
//! never sees a half-written file where a complete one was.

use crate::ModelError;
use serde::de::DeserializeOwned;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The largest file any whole-file reader accepts: 256 MiB. A 1,000,000-hold terrain is about 70 MB of JSON;
/// a plan of a hundred motions about 10 MB.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// The two file syntaxes clamber reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Rusty Object Notation (`.ron`).
    Ron,
    /// JSON (`.json`).
    Json,
}

impl Format {
    /// The format named by `path`'s extension.
    pub fn of_path(path: &Path) -> Result<Format, ModelError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("ron") => Ok(Format::Ron),
            Some("json") => Ok(Format::Json),
            _ => Err(ModelError::UnknownFormat { path: path.to_path_buf() }),
        }
    }
}

/// Parses `text` as a `T` in `format`; errors name `path`, the field where parsing failed (`robot.
/// hip_angles_deg`, `terrain.holds[3].x`) and the parser's line and column. A text that starts with a UTF-8
/// byte-order mark is refused, naming it (neither JSON nor RON allows one).
pub fn parse_str<T: DeserializeOwned>(text: &str, format: Format, path: &Path) -> Result<T, ModelError> {
    let fail = |message: String| ModelError::Parse { path: path.to_path_buf(), message: elide(message) };
    if text.starts_with('\u{feff}') {
        return Err(fail(
            "the file starts with a UTF-8 byte-order mark (BOM), which JSON and RON do not allow; save it as \
             UTF-8 without BOM"
                .into(),
        ));
    }
    // Where in the schema the error is: serde_path_to_error tracks the fields and indices passed through.
    let at = |p: &serde_path_to_error::Path| {
        let p = p.to_string();
        if p.is_empty() || p == "." { String::new() } else { format!("field `{p}`: ") }
    };
    match format {
        Format::Ron => {
            // `implicit_some` lets RON files write `torque_limits: (8.0, 8.0)` rather than `Some((8.0, 8.0))`.
            let options = ron::Options::default()
                .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
                // Deeply nested input must end in an error, not a stack overflow.
                .with_recursion_limit(64);
            let mut de = ron::Deserializer::from_str_with_options(text, &options).map_err(|e| fail(e.to_string()))?;
            let value = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| fail(format!("{}{}", at(e.path()), de.span_error(e.into_inner()))))?;
            de.end().map_err(|e| fail(de.span_error(e).to_string()))?;
            Ok(value)
        }
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            let value = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| fail(format!("{}{}", at(e.path()), e.into_inner())))?;
            de.end().map_err(|e| fail(e.to_string()))?;
            Ok(value)
        }
    }
}

/// A parser's message of at most about 600 characters: a message that quotes a long value (a string of 100,000
/// characters where a number belongs) keeps its start, where the field and the kind of error are, and its end,
/// where the line and column are.
fn elide(message: String) -> String {
    const HEAD: usize = 360;
    const TAIL: usize = 200;
    let chars = message.chars().count();
    if chars <= HEAD + TAIL + 40 {
        return message;
    }
    let head: String = message.chars().take(HEAD).collect();
    let tail: String = message.chars().skip(chars - TAIL).collect();
    format!("{head} [... {} characters left out ...] {tail}", chars - HEAD - TAIL)
}

/// Serialises `value` in `format` (JSON compact, RON pretty-printed).
pub fn to_string<T: serde::Serialize>(value: &T, format: Format, path: &Path) -> Result<String, ModelError> {
    let r = match format {
        Format::Json => serde_json::to_string(value).map_err(|e| e.to_string()),
        Format::Ron => ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default()).map_err(|e| e.to_string()),
    };
    r.map_err(|message| ModelError::Parse { path: path.to_path_buf(), message: format!("cannot serialise: {message}") })
}

fn io_err(path: &Path, source: std::io::Error) -> ModelError {
    ModelError::Io { path: path.to_path_buf(), error: source }
}

/// Opens `path` for reading if it is a regular file (following symbolic links); refuses FIFOs, devices,
/// sockets and directories with [`ModelError::NotAFile`].
pub fn open_regular(path: impl AsRef<Path>) -> Result<std::fs::File, ModelError> {
    let path = path.as_ref();
    let meta = std::fs::metadata(path).map_err(|e| io_err(path, e))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "not a regular file (a FIFO, device or socket)" };
        return Err(ModelError::NotAFile { path: path.to_path_buf(), kind });
    }
    std::fs::File::open(path).map_err(|e| io_err(path, e))
}

/// Reads the whole of a regular file as UTF-8 text, refusing special files and files larger than
/// [`MAX_FILE_BYTES`].
pub fn read_text(path: impl AsRef<Path>) -> Result<String, ModelError> {
    let path = path.as_ref();
    read_text_limited(path, MAX_FILE_BYTES)
}

/// [`read_text`] with another size limit.
pub fn read_text_limited(path: impl AsRef<Path>, limit: u64) -> Result<String, ModelError> {
    let path = path.as_ref();
    let file = open_regular(path)?;
    // The size from metadata can be stale (or 0 for some virtual files): read at most limit + 1 bytes and
    // decide on what was actually read.
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| io_err(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(ModelError::TooLarge { path: path.to_path_buf(), limit });
    }
    String::from_utf8(bytes).map_err(|e| ModelError::Parse {
        path: path.to_path_buf(),
        message: format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
    })
}

/// Reads and parses the file at `path` (format chosen by extension), through [`read_text`].
pub fn read_file<T: DeserializeOwned>(path: impl AsRef<Path>) -> Result<T, ModelError> {
    let path = path.as_ref();
    let format = Format::of_path(path)?;
    let text = read_text(path)?;
    parse_str(&text, format, path)
}

/// The temporary file [`write_atomic`] writes before renaming: `.NAME.PID.tmp` beside `path`.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// What a write does when its target exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnExisting {
    /// Replace the file (atomically: readers see the old file or the new one, never a mix).
    Replace,
    /// Leave the file alone, keep the new bytes under a free name beside it, and fail with
    /// [`ModelError::Exists`], which names both. This holds even for a file created after the caller
    /// checked the path: the last step is a hard link, which the file system refuses to make over an
    /// existing file.
    Keep,
}

/// Writes `bytes` to `path` atomically, replacing a file there: into a temporary file beside it, flushed to
/// disk, then renamed over `path`. On failure the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), ModelError> {
    let path = path.as_ref();
    write_atomic_to(path, bytes, OnExisting::Replace)
}

/// [`write_atomic`], doing `on_existing` when `path` exists by the time the bytes are on disk.
pub fn write_atomic_to(path: impl AsRef<Path>, bytes: &[u8], on_existing: OnExisting) -> Result<(), ModelError> {
    let path = path.as_ref();
    let tmp = temporary_path(path);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(ModelError::Write { path: path.to_path_buf(), error: e });
    }
    let published = publish(&tmp, path, on_existing);
    if matches!(published, Err(ModelError::Write { .. })) {
        let _ = std::fs::remove_file(&tmp);
    }
    published
}

/// Moves the finished file `from` (beside `to`, on the same file system) to `to`, doing `on_existing` when
/// `to` exists. With [`OnExisting::Keep`] and a file at `to`, `from` is moved to a free name beside `to`
/// (`NAME-PID.EXT`, then `NAME-PID-2.EXT`, ...) and the error names it. On any other error `from` stays where
/// it is. On a file system without hard links
/// the check and the rename are two steps, as they were before.
pub fn publish(from: &Path, to: &Path, on_existing: OnExisting) -> Result<(), ModelError> {
    let write_err = |error| ModelError::Write { path: to.to_path_buf(), error };
    if on_existing == OnExisting::Replace {
        return std::fs::rename(from, to).map_err(write_err);
    }
    match std::fs::hard_link(from, to) {
        Ok(()) => std::fs::remove_file(from).map_err(write_err),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let kept = keep_beside(from, to).map_err(write_err)?;
            Err(ModelError::Exists { path: to.to_path_buf(), kept })
        }
        // No hard links here (some network and FAT file systems): check, then rename.
        Err(_) if to.symlink_metadata().is_ok() => {
            let kept = keep_beside(from, to).map_err(write_err)?;
            Err(ModelError::Exists { path: to.to_path_buf(), kept })
        }
        Err(_) => std::fs::rename(from, to).map_err(write_err),
    }
}

/// Moves `from` to the first free name `STEM-PID[-K].EXT` beside `to`, and returns it.
fn keep_beside(from: &Path, to: &Path) -> std::io::Result<PathBuf> {
    let stem = to.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let ext = to.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    let pid = std::process::id();
    for k in 1..1000 {
        let name = if k == 1 { format!("{stem}-{pid}{ext}") } else { format!("{stem}-{pid}-{k}{ext}") };
        let kept = to.with_file_name(name);
        match std::fs::hard_link(from, &kept) {
            Ok(()) => {
                std::fs::remove_file(from)?;
                return Ok(kept);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            // No hard links: a plain rename to a name that was free a moment ago.
            Err(_) if kept.symlink_metadata().is_err() => {
                std::fs::rename(from, &kept)?;
                return Ok(kept);
            }
            Err(_) => continue,
        }
    }
    // Nothing free: the output stays where it was written.
    Ok(from.to_path_buf())
}

/// Serialises `value` in the format of `path`'s extension and writes it with [`write_atomic`].
pub fn write_file<T: serde::Serialize>(path: impl AsRef<Path>, value: &T) -> Result<(), ModelError> {
    let path = path.as_ref();
    write_file_to(path, value, OnExisting::Replace)
}

/// [`write_file`], doing `on_existing` when `path` exists ([`write_atomic_to`]).
pub fn write_file_to<T: serde::Serialize>(
    path: impl AsRef<Path>,
    value: &T,
    on_existing: OnExisting,
) -> Result<(), ModelError> {
    let path = path.as_ref();
    let format = Format::of_path(path)?;
    let text = to_string(value, format, path)?;
    write_atomic_to(path, text.as_bytes(), on_existing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_files_and_directories_are_refused() {
        let e = read_text(Path::new("/dev/zero")).unwrap_err();
        assert!(matches!(e, ModelError::NotAFile { .. }), "{e}");
        let e = read_text(Path::new("/")).unwrap_err();
        assert!(e.to_string().contains("a directory"), "{e}");
    }

    #[test]
    fn size_limit_and_atomic_write() {
        let dir = std::env::temp_dir().join(format!("clamber-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.json");
        write_atomic(&p, b"0123456789").unwrap();
        assert_eq!(read_text_limited(&p, 10).unwrap(), "0123456789");
        let e = read_text_limited(&p, 9).unwrap_err();
        assert!(matches!(e, ModelError::TooLarge { limit: 9, .. }), "{e}");
        assert!(!temporary_path(&p).exists());
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_text(&p).unwrap_err().to_string().contains("not UTF-8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_long_quoted_value_is_elided_in_the_message() {
        let text = format!("{{\"x\": \"{}\"}}", "y".repeat(100_000));
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct S {
            x: f64,
        }
        let e = parse_str::<S>(&text, Format::Json, Path::new("f.json")).unwrap_err().to_string();
        assert!(e.len() < 700, "{} characters", e.len());
        assert!(e.contains("field `x`") && e.contains("characters left out") && e.contains("column"), "{e}");
    }

    #[test]
    fn a_write_that_keeps_existing_files_never_replaces_one() {
        let dir = std::env::temp_dir().join(format!("clamber-io-keep-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("plan.json");
        write_atomic_to(&p, b"first", OnExisting::Keep).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"first");
        // A file that appeared after the caller's check: left alone, the new bytes kept beside it.
        let e = write_atomic_to(&p, b"second", OnExisting::Keep).unwrap_err();
        let ModelError::Exists { kept, .. } = &e else { panic!("{e}") };
        assert_eq!(std::fs::read(&p).unwrap(), b"first");
        assert_eq!(std::fs::read(kept).unwrap(), b"second");
        assert_eq!(kept.extension().unwrap(), "json", "a reader still knows the format");
        assert!(e.to_string().contains(&kept.display().to_string()), "{e}");
        let e2 = write_atomic_to(&p, b"third", OnExisting::Keep).unwrap_err();
        let ModelError::Exists { kept: kept2, .. } = &e2 else { panic!("{e2}") };
        assert_ne!(kept, kept2);
        assert!(!temporary_path(&p).exists());
        write_atomic_to(&p, b"fourth", OnExisting::Replace).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"fourth");
        // A write error says "write", not "read".
        let e = write_atomic(dir.join("no-such-dir/x.json"), b"x").unwrap_err();
        assert!(e.to_string().contains("cannot write file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
