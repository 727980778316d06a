//! Reading model files: one serde schema, RON or JSON chosen by the file's extension.

use crate::ModelError;
use serde::de::DeserializeOwned;
use std::path::Path;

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

/// Parses `text` as a `T` in `format`; errors name `path` and the parser's line and column.
pub fn parse_str<T: DeserializeOwned>(text: &str, format: Format, path: &Path) -> Result<T, ModelError> {
    let result = match format {
        // `implicit_some` lets RON files write `torque_limits: (8.0, 8.0)` rather than `Some((8.0, 8.0))`.
        Format::Ron => ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| e.to_string()),
        Format::Json => serde_json::from_str(text).map_err(|e| e.to_string()),
    };
    result.map_err(|message| ModelError::Parse { path: path.to_path_buf(), message })
}

/// Reads and parses the file at `path` (format chosen by extension).
pub fn read_file<T: DeserializeOwned>(path: &Path) -> Result<T, ModelError> {
    let format = Format::of_path(path)?;
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io { path: path.to_path_buf(), source })?;
    parse_str(&text, format, path)
}
