//! Safe output: every file a command writes is checked before the work starts and written atomically.
//!
//! - `-` means standard output.
//! - An existing file is replaced only with `--force`; an input of the same command is never replaced.
//! - The directory must exist, and the name must have an extension the command writes.
//! - The bytes go to a temporary file beside the target, then are renamed over it
//!   ([`clamber::model::io::write_atomic_to`]), so a killed run never leaves a truncated file. Without
//!   `--force` the last step cannot replace a file that appeared after the check: the output is then kept
//!   beside it, and the error says where.

use crate::CliError;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

static FORCE: AtomicBool = AtomicBool::new(false);

/// Sets whether existing output files may be replaced (`--force`).
pub fn set_force(force: bool) {
    FORCE.store(force, Ordering::Relaxed);
}

/// Whether `path` means standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Checks, before any work, that `path` (for option `flag`) can be written: not one of `inputs`, not an
/// existing file unless `--force`, not a directory or special file, in an existing directory, with one of
/// the `extensions` (lowercase, without the dot; empty accepts any).
pub fn prepare(flag: &str, path: &Path, inputs: &[&Path], extensions: &[&str]) -> Result<(), CliError> {
    if is_stdout(path) {
        return Ok(());
    }
    let shown = path.display();
    if !extensions.is_empty() {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !ext.as_deref().is_some_and(|e| extensions.contains(&e)) {
            let list: Vec<String> = extensions.iter().map(|e| format!(".{e}")).collect();
            return Err(CliError::Usage(format!("{flag} {shown}: the file name must end in {}", list.join(" or "))));
        }
    }
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(CliError::Usage(format!(
            "{flag} {shown}: this is the input {}; refusing to overwrite it (choose another output file)",
            input.display()
        )));
    }
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => {
            return Err(CliError::Usage(format!("{flag} {shown}: exists and is not a regular file")));
        }
        Ok(_) if !FORCE.load(Ordering::Relaxed) => {
            return Err(CliError::Usage(format!("{flag} {shown}: file exists (pass --force to replace it)")));
        }
        _ => {}
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CliError::Usage(format!("{flag} {shown}: directory {} does not exist", dir.display())));
    }
    Ok(())
}

/// Writes `bytes` to `path` (atomically), or to standard output for `-`.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if is_stdout(path) {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        return match out.write_all(bytes).and_then(|()| out.flush()) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => crate::exit_broken_pipe(),
            Err(e) => Err(CliError::Usage(format!("standard output: {e}"))),
            Ok(()) => Ok(()),
        };
    }
    clamber::model::io::write_atomic_to(path, bytes, on_existing()).map_err(CliError::from)
}

/// What a final write does with a file that appeared at its path while the work went on: replace it only
/// with `--force`; otherwise keep it and put the output beside it (the error says where).
pub fn on_existing() -> clamber::model::io::OnExisting {
    if FORCE.load(Ordering::Relaxed) {
        clamber::model::io::OnExisting::Replace
    } else {
        clamber::model::io::OnExisting::Keep
    }
}

/// Messages about an output go to standard error when the output itself is standard output.
pub fn note(path: &Path, message: std::fmt::Arguments) {
    if is_stdout(path) {
        crate::tell!("{message}");
    } else {
        crate::say!("{message}");
    }
}
