//! Errors raised while loading and validating models.

use std::path::PathBuf;

/// What went wrong while reading or validating a robot, terrain, stance, configuration or problem.
///
/// Every variant names *where* (the file, when there is one) and *what* (the field path, e.g.
/// `link_lengths[0]` or `terrain.holds[3].id`) so that a user can fix the input without reading code.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{}: cannot read file: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error (in the message, so not also a [`source`](std::error::Error::source)).
        error: std::io::Error,
    },
    /// The file could not be written.
    #[error("{}: cannot write file: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating-system error (in the message, so not also a [`source`](std::error::Error::source)).
        error: std::io::Error,
    },
    /// A write that must not replace a file found one at its path: one created while the work went on
    /// (the path was checked when it started). The finished output was kept under another name.
    #[error(
        "{}: a file appeared there while the work went on, and it was not replaced (pass --force to replace \
         it); the finished output is in {}",
        path.display(),
        kept.display()
    )]
    Exists {
        /// The path that was to be written.
        path: PathBuf,
        /// Where the finished output is instead.
        kept: PathBuf,
    },
    /// The path names something other than a regular file (a directory, FIFO, device or socket), which clamber
    /// refuses to read so that it can neither block nor read without end.
    #[error("{}: {kind}; clamber reads only regular files", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        kind: &'static str,
    },
    /// The file is larger than the reader accepts.
    #[error("{}: file is larger than the limit of {limit} bytes", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit in bytes.
        limit: u64,
    },
    /// The file's extension is neither `.ron` nor `.json`.
    #[error("{}: unknown file format (expected a `.ron` or `.json` extension)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is not well-formed RON/JSON for the expected schema.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, including the line and column where it has one.
        message: String,
    },
    /// A field has a value the model cannot accept.
    #[error("{context}: field `{field}`: {reason}")]
    Invalid {
        /// The file, or the kind of object when it did not come from a file (`robot`, `terrain`, ...).
        context: String,
        /// Path of the offending field, e.g. `holds[2].normal_deg`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
}

impl ModelError {
    /// A validation error on `field` of the object described by `context`.
    pub fn invalid(context: impl Into<String>, field: impl Into<String>, reason: impl Into<String>) -> Self {
        ModelError::Invalid { context: context.into(), field: field.into(), reason: reason.into() }
    }

    /// Re-labels a validation error with the file it came from, and prefixes its field path.
    pub(crate) fn in_file(self, path: &std::path::Path, prefix: &str) -> Self {
        match self {
            ModelError::Invalid { field, reason, .. } => ModelError::Invalid {
                context: path.display().to_string(),
                field: if prefix.is_empty() { field } else { format!("{prefix}.{field}") },
                reason,
            },
            other => other,
        }
    }
}

/// A number for an error message: plain when it reads well, in scientific notation when it is very large
/// or very small (`1e308` rather than 309 digits).
pub fn show(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// Checks that `value` is finite.
pub(crate) fn finite(ctx: &str, field: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::invalid(ctx, field, format!("must be a finite number, got {value}")))
    }
}

/// Checks that `value` is finite and in `[-bound, bound]`.
pub(crate) fn bounded(ctx: &str, field: &str, value: f64, bound: f64, unit: &str) -> Result<f64, ModelError> {
    finite(ctx, field, value)?;
    if value.abs() <= bound {
        Ok(value)
    } else {
        Err(ModelError::invalid(ctx, field, format!("must be within +-{bound} {unit}, got {}", show(value))))
    }
}

/// Checks that `value` is finite, strictly positive and at most `max`.
pub(crate) fn positive_at_most(ctx: &str, field: &str, value: f64, max: f64, unit: &str) -> Result<f64, ModelError> {
    positive(ctx, field, value)?;
    if value <= max {
        Ok(value)
    } else {
        Err(ModelError::invalid(ctx, field, format!("must be at most {max} {unit}, got {}", show(value))))
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(ctx: &str, field: &str, value: f64) -> Result<f64, ModelError> {
    finite(ctx, field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::invalid(ctx, field, format!("must be positive, got {}", show(value))))
    }
}
