//! Reading, writing, resuming and merging labels files (docs/formats.md, "Labelled transitions").

use super::records::*;
use crate::encoding::{Encoder, FEATURE_DIM};
use clamber_model::Robot;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Read, Write};
use std::path::Path;

/// Writes a labels file: the header line, then one record per line (atomically: into a temporary file
/// that is renamed over `path`).
pub fn write_labels(path: impl AsRef<Path>, header: &LabelsHeader, records: &[LabelRecord]) -> Result<(), DataError> {
    let path = path.as_ref();
    write_labels_to(path, header, records, clamber_model::io::OnExisting::Replace)
}

/// [`write_labels`], doing `on_existing` when `path` exists ([`clamber_model::io::publish`]).
pub fn write_labels_to(
    path: &Path,
    header: &LabelsHeader,
    records: &[LabelRecord],
    on_existing: clamber_model::io::OnExisting,
) -> Result<(), DataError> {
    let mut w = LabelsWriter::create(clamber_model::io::temporary_path(path), header)?;
    w.append(records)?;
    w.finish_to(path, on_existing)
}

/// A labels file being written block by block: after each [`append`](Self::append) the file on disk ends
/// with complete lines, so an interrupted run leaves a file that [`LabelsWriter::resume`] can continue.
///
/// Beside the file, `FILE.digests` ([`digests_path`]) records a digest of the header line and then one line
/// per block appended, `{"records":N,"digest":"HEX"}`: 64-bit FNV-1a of the block's lines exactly as written.
/// A resume checks every block it keeps against its digest, so a block that was repeated, cut, reordered or
/// edited (one label flipped) is refused instead of joining the finished file. The digest guards against
/// accidents (a copy gone wrong, an editor, a second writer), not an adversary, who could rewrite both files.
pub struct LabelsWriter {
    path: std::path::PathBuf,
    w: std::io::BufWriter<std::fs::File>,
    digests: std::io::BufWriter<std::fs::File>,
    written: u64,
}

/// One JSON line parsed as a `T`; the error names the field where parsing failed (`field \`holds[2]\`: ...`).
fn json_line<T: serde::de::DeserializeOwned>(line: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(line);
    let v = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let at = e.path().to_string();
        let e = e.into_inner();
        if at.is_empty() || at == "." { e.to_string() } else { format!("field `{at}`: {e}") }
    })?;
    de.end().map_err(|e| e.to_string())?;
    Ok(v)
}

fn line_of<T: Serialize>(v: &T) -> Result<String, DataError> {
    serde_json::to_string(v).map_err(|e| DataError::Invalid(format!("cannot serialise a record: {e}")))
}

/// The file of block digests beside the partial labels file `path`: `PATH.digests`.
pub fn digests_path(path: &Path) -> std::path::PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".digests");
    std::path::PathBuf::from(name)
}

fn remove_digests(path: &Path) {
    let _ = std::fs::remove_file(digests_path(path));
}

/// 64-bit FNV-1a, continued from `h` over `bytes`.
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

const FNV_OFFSET: u64 = 0xCBF2_9CE4_8422_2325;

/// One line of the digests file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DigestLine {
    /// Records of the block (absent on the header's line).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    records: Option<u64>,
    /// 16 hexadecimal digits.
    digest: String,
}

fn digest_line(records: Option<u64>, digest: u64) -> Result<String, DataError> {
    line_of(&DigestLine { records, digest: format!("{digest:016x}") })
}

impl LabelsWriter {
    /// Creates (or replaces) `path` and writes the header line, and its digests file.
    pub fn create(path: impl AsRef<Path>, header: &LabelsHeader) -> Result<LabelsWriter, DataError> {
        let path = path.as_ref();
        let io = |error| DataError::Io { path: path.display().to_string(), error };
        let header_line = format!("{}\n", line_of(&HeaderLine { header: header.clone() })?);
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        w.write_all(header_line.as_bytes()).map_err(io)?;
        w.flush().map_err(io)?;
        let dpath = digests_path(path);
        let dio = |error| DataError::Io { path: dpath.display().to_string(), error };
        let mut digests = std::io::BufWriter::new(std::fs::File::create(&dpath).map_err(dio)?);
        writeln!(digests, "{}", digest_line(None, fnv1a(FNV_OFFSET, header_line.as_bytes()))?).map_err(dio)?;
        digests.flush().map_err(dio)?;
        Ok(LabelsWriter { path: path.to_path_buf(), w, digests, written: 0 })
    }

    /// Opens the partial file `path` of an interrupted run to continue it. Its header must be `header`
    /// exactly (the same robot, physics, seed, settings, count and shard). Keeps the whole blocks of
    /// `blocks` that the file holds and whose digests its digests file records, cuts off anything after them
    /// (a block cut short or without its digest, a torn last line), and returns the writer and the first
    /// block still to generate. A kept block that does not match its digest, a digests file that is missing
    /// or belongs to another file, is an error: the partial file was changed after it was written.
    pub fn resume(
        path: &Path,
        header: &LabelsHeader,
        count: u64,
        block_size: u64,
        blocks: std::ops::Range<u64>,
    ) -> Result<(LabelsWriter, u64), DataError> {
        let p = path.display().to_string();
        let io = |error| DataError::Io { path: p.clone(), error };
        let text = clamber_model::io::read_text(path).map_err(|e| DataError::Invalid(e.to_string()))?;
        let mut lines = text.split_inclusive('\n');
        let first = lines.next().unwrap_or("");
        let found: HeaderLine = serde_json::from_str(first.trim_end()).map_err(|e| DataError::Parse {
            path: p.clone(),
            line: 1,
            message: format!("not a labels header: {e}"),
        })?;
        if !found.header.same_run(header) {
            return Err(DataError::Invalid(format!(
                "{p}: this partial file belongs to another run (its header differs from this command's: seed, \
                 count, shard, robot or settings); remove it or run the command that made it"
            )));
        }
        let dpath = digests_path(path);
        let dp = dpath.display().to_string();
        let start_over = format!("remove {p} and {dp} to label the run from the start");
        let dtext = match clamber_model::io::read_text(&dpath) {
            Ok(t) => t,
            Err(e) => {
                return Err(DataError::Invalid(format!(
                    "{p}: its block digests cannot be read ({e}), so its blocks cannot be checked; {start_over}"
                )));
            }
        };
        // Whole digest lines; a torn last one is dropped.
        let mut dlines = dtext.split_inclusive('\n').filter(|l| l.ends_with('\n'));
        let parse = |n: usize, l: &str| -> Result<(Option<u64>, u64), DataError> {
            let d: DigestLine = serde_json::from_str(l.trim_end()).map_err(|e| DataError::Parse {
                path: dp.clone(),
                line: n,
                message: format!("not a block digest: {e}; {start_over}"),
            })?;
            let v = u64::from_str_radix(&d.digest, 16).ok().filter(|_| d.digest.len() == 16).ok_or_else(|| {
                DataError::Parse {
                    path: dp.clone(),
                    line: n,
                    message: format!("not a 16-digit hex digest; {start_over}"),
                }
            })?;
            Ok((d.records, v))
        };
        let header_digest = dlines.next().map(|l| parse(1, l)).transpose()?;
        if header_digest != Some((None, fnv1a(FNV_OFFSET, first.as_bytes()))) {
            return Err(DataError::Invalid(format!(
                "{dp}: these digests are not those of {p} (its header's digest differs); {start_over}"
            )));
        }
        // Whole blocks, each checked against its digest; the first block without its lines or its digest ends
        // what is kept.
        let rest = &text[first.len()..];
        let mut record_lines = rest.split_inclusive('\n').filter(|l| l.ends_with('\n'));
        let (mut kept, mut next, mut keep_bytes, mut digest_bytes) =
            (0u64, blocks.start, first.len(), dtext.split_inclusive('\n').next().map_or(0, str::len));
        let mut line_no = 2usize;
        while next < blocks.end {
            let len = block_len(count, block_size, next);
            let Some(dl) = dlines.next() else { break };
            let (records, want) = parse(next as usize - blocks.start as usize + 2, dl)?;
            let block: Vec<&str> = record_lines.by_ref().take(len as usize).collect();
            if (block.len() as u64) < len {
                break;
            }
            let bytes: usize = block.iter().map(|l| l.len()).sum();
            let got = block.iter().fold(FNV_OFFSET, |h, l| fnv1a(h, l.as_bytes()));
            if records != Some(len) || got != want {
                return Err(DataError::Invalid(format!(
                    "{p}: block {next} (lines {line_no}-{}) does not match the digest written with it: the file \
                     was changed after it was written (a block repeated, cut, reordered or edited); {start_over}",
                    line_no + len as usize - 1
                )));
            }
            line_no += len as usize;
            keep_bytes += bytes;
            digest_bytes += dl.len();
            kept += len;
            next += 1;
        }
        let file = std::fs::OpenOptions::new().write(true).open(path).map_err(io)?;
        file.set_len(keep_bytes as u64).map_err(io)?;
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(io)?;
        let dio = |error| DataError::Io { path: dp.clone(), error };
        let dfile = std::fs::OpenOptions::new().write(true).open(&dpath).map_err(dio)?;
        dfile.set_len(digest_bytes as u64).map_err(dio)?;
        let dfile = std::fs::OpenOptions::new().append(true).open(&dpath).map_err(dio)?;
        let writer = LabelsWriter {
            path: path.to_path_buf(),
            w: std::io::BufWriter::new(file),
            digests: std::io::BufWriter::new(dfile),
            written: kept,
        };
        Ok((writer, next))
    }

    /// Appends one block of records, flushes them to the file, then records the block's digest.
    pub fn append(&mut self, records: &[LabelRecord]) -> Result<(), DataError> {
        let io = |error| DataError::Io { path: self.path.display().to_string(), error };
        let mut digest = FNV_OFFSET;
        for r in records {
            let line = format!("{}\n", line_of(r)?);
            digest = fnv1a(digest, line.as_bytes());
            self.w.write_all(line.as_bytes()).map_err(io)?;
        }
        self.w.flush().map_err(io)?;
        let dio = |error| DataError::Io { path: digests_path(&self.path).display().to_string(), error };
        writeln!(self.digests, "{}", digest_line(Some(records.len() as u64), digest)?).map_err(dio)?;
        self.digests.flush().map_err(dio)?;
        self.written += records.len() as u64;
        Ok(())
    }

    /// Records written so far (including those kept by [`resume`](Self::resume)).
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Flushes the file to disk and renames it to `path` (replacing a file there).
    pub fn finish(self, path: impl AsRef<Path>) -> Result<(), DataError> {
        let path = path.as_ref();
        self.finish_to(path, clamber_model::io::OnExisting::Replace)
    }

    /// [`finish`](Self::finish), doing `on_existing` when `path` exists ([`clamber_model::io::publish`]).
    pub fn finish_to(
        self,
        path: impl AsRef<Path>,
        on_existing: clamber_model::io::OnExisting,
    ) -> Result<(), DataError> {
        let path = path.as_ref();
        let io = |error| DataError::Io { path: path.display().to_string(), error };
        let file = self.w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        let published = clamber_model::io::publish(&self.path, path, on_existing);
        // The labels are whole once published, here or beside it: their digests have done their job.
        if matches!(published, Ok(()) | Err(clamber_model::ModelError::Exists { .. })) {
            remove_digests(&self.path);
        }
        published.map_err(|e| DataError::Invalid(e.to_string()))
    }
}

/// Reads a labels file. Repeated header lines (from concatenated shards) must agree with the first, apart
/// from the shard they name. Refuses special files and lines longer than 1 MiB, records with holds that
/// are not finite or farther than 1 km, a `free_limb` that is not a limb, a witness that is not finite, and
/// given `features` that disagree with the ones derived from `holds` (absent ones are derived). Where a
/// header says how many records follow it (`records`, written by `clamber data`), a section with more or
/// fewer is refused: the file was cut short or spliced.
pub fn read_labels(path: impl AsRef<Path>) -> Result<(LabelsHeader, Vec<LabelRecord>), DataError> {
    let path = path.as_ref();
    const MAX_LINE: usize = 1 << 20;
    let p = path.display().to_string();
    let file = clamber_model::io::open_regular(path).map_err(|e| DataError::Invalid(e.to_string()))?;
    let mut header: Option<LabelsHeader> = None;
    let mut encoder: Option<Encoder> = None;
    let mut records = Vec::new();
    // (line of the header, records it announces, records seen since).
    let mut section: Option<(usize, Option<u64>, u64)> = None;
    let close = |section: Option<(usize, Option<u64>, u64)>| -> Result<(), DataError> {
        if let Some((line, Some(want), got)) = section
            && want != got
        {
            let what = if got < want { "the file was cut short" } else { "lines were added" };
            return Err(DataError::Parse {
                path: p.clone(),
                line,
                message: format!("this header announces {want} records, {got} follow it: {what}"),
            });
        }
        Ok(())
    };
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    let mut i = 0;
    loop {
        line.clear();
        let n = (&mut reader)
            .take(MAX_LINE as u64 + 1)
            .read_line(&mut line)
            .map_err(|error| DataError::Io { path: p.clone(), error })?;
        if n == 0 {
            break;
        }
        i += 1;
        let perr = |message: String| DataError::Parse { path: p.clone(), line: i, message };
        if n > MAX_LINE {
            return Err(perr(format!("line longer than {MAX_LINE} bytes")));
        }
        if line.trim().is_empty() {
            continue;
        }
        if line.trim_start().starts_with("{\"header\"") {
            let h: HeaderLine = json_line(&line).map_err(perr)?;
            if h.header.format != LABELS_FORMAT {
                return Err(perr(format!("format `{}`, expected `{LABELS_FORMAT}`", h.header.format)));
            }
            let robot = Robot::from_spec(h.header.robot.clone()).map_err(|e| perr(format!("header: {e}")))?;
            if !(0.0..=90.0).contains(&h.header.incline_deg)
                || !(0.0..=clamber_model::terrain::MAX_FRICTION).contains(&h.header.friction)
            {
                return Err(perr(format!(
                    "header: incline must be in [0, 90] degrees and friction in [0, 10], got {} and {}",
                    h.header.incline_deg, h.header.friction
                )));
            }
            close(section.take())?;
            section = Some((i, h.header.records, 0));
            match &header {
                None => {
                    encoder = Encoder::new(&robot).ok();
                    header = Some(h.header);
                }
                Some(first)
                    if first.robot != h.header.robot
                        || first.incline_deg != h.header.incline_deg
                        || first.friction != h.header.friction =>
                {
                    return Err(perr(
                        "this header disagrees with the file's first header (robot, incline or friction)".into(),
                    ));
                }
                Some(_) => {}
            }
            continue;
        }
        if header.is_none() {
            return Err(perr("the first line must be the header".into()));
        }
        let mut r: LabelRecord = json_line(&line).map_err(perr)?;
        if r.free_limb >= 4 {
            return Err(perr(format!("free_limb {} is not a limb (0..3)", r.free_limb)));
        }
        if r.holds.iter().flatten().any(|v| !(v.is_finite() && v.abs() <= 1000.0)) {
            return Err(perr("holds must be finite numbers within +-1000".into()));
        }
        if let Some(w) = &r.witness
            && w.0.iter().any(|v| !v.is_finite())
        {
            return Err(perr("witness must be finite numbers".into()));
        }
        if let Some(enc) = &encoder {
            let derived = enc.encode(&r.transition());
            if r.features.is_empty() {
                r.features = derived.to_vec();
            } else if r.features.len() != FEATURE_DIM
                || r.features.iter().zip(&derived).enumerate().any(|(k, (a, b))| {
                    let d = if k % 3 == 2 { clamber_model::wrap_angle(a - b) } else { a - b };
                    !(d.abs() <= 1e-6)
                })
            {
                return Err(perr("features disagree with the ones derived from holds and free_limb".into()));
            }
        } else if r.features.len() != FEATURE_DIM {
            return Err(perr(format!("features: expected {FEATURE_DIM} numbers, got {}", r.features.len())));
        }
        if let Some(s) = section.as_mut() {
            s.2 += 1;
        }
        records.push(r);
    }
    close(section)?;
    let header =
        header.ok_or_else(|| DataError::Parse { path: p, line: 1, message: "empty file: no header".into() })?;
    Ok((header, records))
}

/// What [`merge_shards`] checked and wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Shards merged (`N` of `K/N`).
    pub shards: u64,
    /// Blocks of the whole run.
    pub blocks: u64,
    /// Records written.
    pub records: u64,
}

/// Merges the shard files of one `clamber data` run into one labels file, in shard order, after checking
/// that they belong together: every file has one header, all headers agree on robot, incline, friction,
/// seed, budget, settings and count, their shards are `0/N .. N-1/N` each exactly once (so no block is
/// missing or repeated), and each file holds exactly the records its shard's blocks have. The output is
/// written atomically, with one header for the whole run, replacing a file there.
pub fn merge_shards(inputs: &[&Path], out: &Path) -> Result<MergeReport, DataError> {
    merge_shards_to(inputs, out, clamber_model::io::OnExisting::Replace)
}

/// [`merge_shards`], doing `on_existing` when `out` exists ([`clamber_model::io::publish`]).
pub fn merge_shards_to(
    inputs: &[&Path],
    out: &Path,
    on_existing: clamber_model::io::OnExisting,
) -> Result<MergeReport, DataError> {
    let bad = |m: String| Err(DataError::Invalid(m));
    if inputs.is_empty() {
        return bad("no shard files to merge".into());
    }
    let mut parts: Vec<(Shard, LabelsHeader, Vec<LabelRecord>, String)> = Vec::new();
    for p in inputs {
        let name = p.display().to_string();
        let (h, records) = read_labels(p)?;
        let Some(shard) = h.shard.as_deref() else {
            return bad(format!("{name}: its header names no shard (was it made with --shard K/N?)"));
        };
        let shard: Shard = shard.parse().map_err(|e: DataError| DataError::Invalid(format!("{name}: {e}")))?;
        if h.count.is_none() || h.settings.is_none() {
            return bad(format!("{name}: its header lacks the run's count or settings (not made by clamber data)"));
        }
        parts.push((shard, h, records, name));
    }
    let (first, first_name) = (parts[0].1.clone(), parts[0].3.clone());
    let n = parts[0].0.count;
    for (shard, h, _, name) in &parts {
        let same = LabelsHeader { shard: first.shard.clone(), records: first.records, ..h.clone() };
        if same != first {
            return bad(format!(
                "{name}: its header differs from {first_name}'s (robot, physics, seed, budget, settings or count): \
                 the shards come from different runs"
            ));
        }
        if shard.count != n {
            return bad(format!("{name}: shard {shard}, but {first_name} is one of {n}"));
        }
    }
    parts.sort_by_key(|p| p.0.index);
    for k in 0..n {
        let with: Vec<&String> = parts.iter().filter(|p| p.0.index == k).map(|p| &p.3).collect();
        match with.len() {
            0 => return bad(format!("shard {k}/{n} is missing: its blocks would be missing from the run")),
            1 => {}
            _ => {
                return bad(format!("shard {k}/{n} is given more than once ({}): its blocks would repeat", with.len()));
            }
        }
    }
    let count = first.count.unwrap_or(0);
    let bs = first.settings.map(|s| s.block_size as u64).unwrap_or(1);
    let mut total = 0;
    for (shard, _, records, name) in &parts {
        let want: u64 = shard_blocks(count, bs, Some(*shard)).map(|b| block_len(count, bs, b)).sum();
        if records.len() as u64 != want {
            return bad(format!("{name}: shard {shard} holds {} records, its blocks have {want}", records.len()));
        }
        total += want;
    }
    let header = LabelsHeader { shard: None, records: Some(total), ..first };
    let all: Vec<LabelRecord> = parts.into_iter().flat_map(|p| p.2).collect();
    write_labels_to(out, &header, &all, on_existing)?;
    Ok(MergeReport { shards: n, blocks: count.div_ceil(bs), records: total })
}
